import { DEFAULT_MAX_SPLATS } from '../format/splat-limits.ts';
import { RelightError } from '../errors.ts';
import { type PlyElement, type PlyHeader, findHeaderEnd, parsePlyHeader, MAX_HEADER_BYTES } from './ply-header.ts';
import { SCALAR_SIZE, type PlyScalarType, readScalar } from './ply-types.ts';
import { mapSplatFields } from './splat-kind.ts';
import { SplatCloudBuilder, type SplatCloud, type SplatSink } from './splat-cloud.ts';
import type { SplatFieldMap } from './splat-kind.ts';
import { concatBytes } from '../util/bytes.ts';
import { GrowableBytes, lastLineStart } from '../util/growable-bytes.ts';

export interface PlyParseOptions {
  /**
   * Total file size when known (file length, Content-Length). Lets a header that promises more data than
   * the file holds fail as `ply-truncated` before anything is allocated for it.
   */
  readonly totalBytes?: number;
  /** Refuse files with more vertices than this (default 16 Mi). */
  readonly maxSplats?: number;
}

export interface PlyParseResult<R = SplatCloud> {
  readonly header: PlyHeader;
  /** The decoded splats, in the form the parser's sink builds (float arrays by default). */
  readonly cloud: R;
}

/** Makes the sink for a file's vertex layout; `exactCapacity` is the vertex count once the file size confirms it. */
export type SplatSinkFactory<R> = (map: SplatFieldMap, exactCapacity: number | null) => SplatSink<R>;

const cloudSink: SplatSinkFactory<SplatCloud> = (map, exactCapacity) => new SplatCloudBuilder(map, exactCapacity);

export { DEFAULT_MAX_SPLATS };

/**
 * The longest ASCII line carried between chunks: a Ref-Gaussian row with SH 3 is under 2 kB, and an unbounded line
 * arriving in small chunks would be re-copied and re-scanned with each one.
 */
const MAX_ASCII_LINE_BYTES = 16 * 1024;

type Phase = 'header' | 'body' | 'done';

/**
 * Incremental PLY parser: feed it the file in chunks as they arrive, so a large capture never has to be
 * held whole in memory. Only the vertex element is decoded; elements before it are skipped by their
 * declared size, anything after it is ignored.
 */
export class PlyStreamParser<R = SplatCloud> {
  private readonly options: PlyParseOptions;
  private readonly makeSink: SplatSinkFactory<R>;
  private phase: Phase = 'header';
  private readonly headerBytes = new GrowableBytes();
  /** The header's bytes before this line start hold no end_header (scanned already). */
  private headerScannedTo = 0;
  private header: PlyHeader | null = null;
  private builder: SplatSink<R> | null = null;
  private elementIndex = 0;
  private recordsLeft = 0;
  /** Bytes of an incomplete record (binary) or line (ASCII) carried to the next chunk. */
  private carry: Uint8Array = new Uint8Array(0);
  private bytesSeen = 0;
  private vertexElement: PlyElement | null = null;
  private vertexRead = 0;
  // Binary vertex decoding plan.
  private fieldOffsets = new Int32Array(0);
  private fieldTypes: PlyScalarType[] = [];
  private allFloat32 = false;
  private scratch = new Float64Array(0);
  private asciiFieldColumns = new Int32Array(0);

  /** Without `makeSink` the splats are collected as a SplatCloud (float arrays). */
  constructor(options: PlyParseOptions = {}, makeSink?: SplatSinkFactory<R>) {
    const { maxSplats } = options;
    if (maxSplats !== undefined && !(Number.isInteger(maxSplats) && maxSplats >= 1)) {
      throw new RelightError('bad-option', `maxSplats must be a positive integer, got ${maxSplats}`);
    }
    this.options = options;
    this.makeSink = makeSink ?? (cloudSink as unknown as SplatSinkFactory<R>);
  }

  /** Splats decoded so far (kept ones). */
  get splatCount(): number {
    return this.builder?.size ?? 0;
  }

  /** True once the vertex element has been read completely; later bytes are not needed. */
  get done(): boolean {
    return this.phase === 'done';
  }

  push(chunk: Uint8Array): void {
    this.bytesSeen += chunk.length;
    if (this.phase === 'done' || chunk.length === 0) return;
    if (this.phase === 'header') {
      const before = this.headerBytes.length;
      this.headerBytes.append(chunk.subarray(0, Math.max(0, MAX_HEADER_BYTES - before)));
      const joined = this.headerBytes.view();
      checkMagic(joined);
      // The header ends with a line end: bytes without one cannot finish it (unless they reach the limit).
      const fresh = joined.subarray(before);
      const end =
        fresh.includes(0x0a) || joined.length >= MAX_HEADER_BYTES ? findHeaderEnd(joined, this.headerScannedTo) : -1;
      if (end < 0) {
        this.headerScannedTo = lastLineStart(joined, before, this.headerScannedTo);
        return;
      }
      this.startBody(parsePlyHeader(joined.subarray(0, end)));
      this.headerBytes.clear();
      chunk = chunk.subarray(end - before);
    }
    this.consume(chunk);
  }

  finish(): PlyParseResult<R> {
    if (!this.header) {
      if (this.bytesSeen === 0) throw new RelightError('ply-not-ply', 'empty file: not a PLY file');
      findHeaderEnd(this.headerBytes.view()); // throws if the header is too long
      checkMagic(this.headerBytes.view(), true);
      throw new RelightError('ply-missing-end-header', 'PLY header ends before its end_header line');
    }
    const vertex = this.vertexElement!;
    if (this.phase === 'body' && this.header.format === 'ascii' && this.carry.length > 0) {
      // The last line may lack its newline.
      this.consume(Uint8Array.of(0x0a));
    }
    if (this.phase !== 'done') {
      const stride = vertex.binaryStride;
      if (this.header.format !== 'ascii' && stride !== null) {
        const expected = this.minimumBytesThroughVertex();
        throw new RelightError(
          'ply-truncated',
          `PLY is truncated: ${vertex.count} vertices need ${expected} bytes, the file has ${this.bytesSeen}`,
        );
      }
      throw new RelightError(
        'ply-truncated',
        `PLY is truncated: read ${this.vertexRead} of ${vertex.count} vertices before the file ended`,
      );
    }
    const sink = this.builder!;
    if (sink.size === 0) {
      const d = sink.dropped;
      throw new RelightError(
        'ply-empty',
        vertex.count === 0
          ? 'PLY has no vertices'
          : `PLY has no usable splats (${d.nan} non-finite, ${d.zeroQuaternion} zero quaternions dropped)`,
      );
    }
    return { header: this.header, cloud: sink.build() };
  }

  private startBody(header: PlyHeader): void {
    this.header = header;
    const vi = header.elements.findIndex((e) => e.name === 'vertex');
    if (vi < 0) throw new RelightError('ply-no-vertex-element', 'PLY has no "vertex" element');
    const vertex = header.elements[vi];
    const list = vertex.properties.find((p) => p.kind === 'list');
    if (list) throw new RelightError('ply-list-in-vertex', `PLY vertex element has a list property "${list.name}"`);
    const max = this.options.maxSplats ?? DEFAULT_MAX_SPLATS;
    if (vertex.count > max) {
      throw new RelightError('ply-too-many-splats', `PLY declares ${vertex.count} vertices; the limit is ${max}`);
    }
    this.vertexElement = vertex;
    const map = mapSplatFields(vertex);

    let exactCapacity: number | null = null;
    const total = this.options.totalBytes;
    if (total !== undefined) {
      const needed = this.minimumBytesThroughVertex();
      if (needed > total) {
        throw new RelightError(
          'ply-truncated',
          `PLY is truncated: its header promises ${vertex.count} vertices (at least ${needed} bytes), the file has ${total}`,
        );
      }
      exactCapacity = vertex.count;
    }
    this.builder = this.makeSink(map, exactCapacity === null ? null : Math.max(1, exactCapacity));
    const order = this.builder.propertyOrder;
    this.scratch = new Float64Array(order.length);

    const offsets: number[] = [];
    let off = 0;
    for (const p of vertex.properties) {
      offsets.push(off);
      if (p.kind === 'scalar') off += SCALAR_SIZE[p.type];
    }
    this.fieldOffsets = Int32Array.from(order, (pi) => offsets[pi]);
    this.fieldTypes = order.map((pi) => {
      const p = vertex.properties[pi];
      return p.kind === 'scalar' ? p.type : 'float';
    });
    this.allFloat32 = this.fieldTypes.every((t) => t === 'float');
    this.asciiFieldColumns = Int32Array.from(order);

    this.phase = 'body';
    this.elementIndex = 0;
    this.enterElement();
  }

  private enterElement(): void {
    const header = this.header!;
    while (this.elementIndex < header.elements.length) {
      const e = header.elements[this.elementIndex];
      if (e.count > 0) {
        this.recordsLeft = e.count;
        return;
      }
      if (e === this.vertexElement) {
        this.phase = 'done';
        return;
      }
      this.elementIndex++;
    }
    this.phase = 'done';
  }

  private nextElement(): void {
    if (this.header!.elements[this.elementIndex] === this.vertexElement) {
      this.phase = 'done';
      return;
    }
    this.elementIndex++;
    this.enterElement();
  }

  private consume(chunk: Uint8Array): void {
    let data = chunk;
    if (this.carry.length > 0) {
      const element = this.header!.elements[this.elementIndex];
      const stride = this.header!.format === 'ascii' ? null : element.binaryStride;
      if (stride !== null) {
        // Complete the one straddling record from the head of the chunk instead of copying the whole chunk.
        const need = stride - this.carry.length;
        if (chunk.length < need) {
          this.carry = concatBytes(this.carry, chunk);
          return;
        }
        const record = concatBytes(this.carry, chunk.subarray(0, need));
        this.carry = new Uint8Array(0);
        this.consume(record);
        if (this.carry.length > 0) throw new Error('PlyStreamParser: a complete record was not consumed');
        data = chunk.subarray(need);
      } else {
        data = concatBytes(this.carry, chunk);
        this.carry = new Uint8Array(0);
      }
    }
    let pos = 0;
    while (this.phase === 'body' && pos < data.length) {
      const element = this.header!.elements[this.elementIndex];
      const used =
        this.header!.format === 'ascii'
          ? this.consumeAscii(element, data, pos)
          : this.consumeBinary(element, data, pos);
      if (used < 0) {
        // Incomplete record or line: keep the tail for the next chunk.
        this.carry = data.slice(pos);
        if (this.header!.format === 'ascii' && this.carry.length > MAX_ASCII_LINE_BYTES) {
          throw new RelightError(
            'ply-malformed-body',
            `PLY has a line of over ${MAX_ASCII_LINE_BYTES} bytes in element "${element.name}" (row ${element.count - this.recordsLeft}); a splat's row is a few hundred`,
          );
        }
        return;
      }
      pos += used;
      if (this.recordsLeft === 0) this.nextElement();
    }
  }

  /** Returns bytes consumed, or -1 when the data ends inside a record. */
  private consumeBinary(element: PlyElement, data: Uint8Array, pos: number): number {
    const le = this.header!.format === 'binary_little_endian';
    const stride = element.binaryStride;
    if (element !== this.vertexElement) {
      if (stride !== null) {
        const skip = Math.min(this.recordsLeft, Math.floor((data.length - pos) / stride));
        if (skip === 0) return -1;
        this.recordsLeft -= skip;
        return skip * stride;
      }
      const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
      let p = pos;
      while (this.recordsLeft > 0) {
        const len = variableRecordLength(element, view, p, le);
        if (len < 0) break;
        p += len;
        this.recordsLeft--;
      }
      return p === pos && this.recordsLeft > 0 ? -1 : p - pos;
    }
    const vstride = stride!;
    const records = Math.min(this.recordsLeft, Math.floor((data.length - pos) / vstride));
    if (records === 0) return -1;
    const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
    const builder = this.builder!;
    const v = this.scratch;
    const offsets = this.fieldOffsets;
    const n = offsets.length;
    let base = pos;
    if (this.allFloat32) {
      for (let r = 0; r < records; r++, base += vstride) {
        for (let j = 0; j < n; j++) v[j] = view.getFloat32(base + offsets[j], le);
        builder.add(v);
      }
    } else {
      const types = this.fieldTypes;
      for (let r = 0; r < records; r++, base += vstride) {
        for (let j = 0; j < n; j++) v[j] = readScalar(view, base + offsets[j], types[j], le);
        builder.add(v);
      }
    }
    this.recordsLeft -= records;
    this.vertexRead += records;
    return records * vstride;
  }

  private consumeAscii(element: PlyElement, data: Uint8Array, pos: number): number {
    let p = pos;
    const decoder = new TextDecoder('latin1');
    while (this.recordsLeft > 0) {
      const nl = data.indexOf(0x0a, p);
      if (nl < 0) break;
      const line = decoder.decode(data.subarray(p, nl)).trim();
      p = nl + 1;
      if (line === '') continue;
      this.recordsLeft--;
      if (element !== this.vertexElement) continue;
      const tokens = line.split(/\s+/);
      if (tokens.length !== element.properties.length) {
        throw new RelightError(
          'ply-malformed-body',
          `PLY vertex ${this.vertexRead} has ${tokens.length} values, the header declares ${element.properties.length}`,
        );
      }
      const v = this.scratch;
      const cols = this.asciiFieldColumns;
      for (let j = 0; j < cols.length; j++) {
        const t = tokens[cols[j]];
        const x = Number(t);
        if (Number.isNaN(x) && !/^[+-]?(nan|inf(inity)?)$/i.test(t)) {
          throw new RelightError('ply-malformed-body', `PLY vertex ${this.vertexRead}: "${t}" is not a number`);
        }
        v[j] = /^[+-]?inf/i.test(t) ? (t.startsWith('-') ? -Infinity : Infinity) : x;
      }
      this.builder!.add(v);
      this.vertexRead++;
    }
    return p === pos && this.recordsLeft > 0 ? -1 : p - pos;
  }

  /** Smallest file size that could hold everything up to the end of the vertex element (exact for fixed-size binary). */
  private minimumBytesThroughVertex(): number {
    const header = this.header!;
    const isAscii = header.format === 'ascii';
    let bytes = header.byteLength;
    for (const e of header.elements) {
      if (isAscii) {
        // Each value needs at least one character and one separator.
        bytes += e.count * Math.max(1, e.properties.length) * 2;
      } else if (e.binaryStride !== null) {
        bytes += e.count * e.binaryStride;
      } else {
        bytes += e.count * e.properties.reduce((s, p) => s + SCALAR_SIZE[p.kind === 'list' ? p.countType : p.type], 0);
      }
      if (e === this.vertexElement) break;
    }
    return bytes;
  }
}

function variableRecordLength(element: PlyElement, view: DataView, pos: number, le: boolean): number {
  let p = pos;
  for (const prop of element.properties) {
    if (prop.kind === 'scalar') {
      p += SCALAR_SIZE[prop.type];
      continue;
    }
    const cs = SCALAR_SIZE[prop.countType];
    if (p + cs > view.byteLength) return -1;
    const n = readScalar(view, p, prop.countType, le);
    if (!Number.isInteger(n) || n < 0) {
      throw new RelightError('ply-malformed-body', `PLY element "${element.name}" has a negative list length`);
    }
    p += cs + n * SCALAR_SIZE[prop.itemType];
  }
  return p <= view.byteLength ? p - pos : -1;
}

/** Fails as soon as the first bytes show the file is not a PLY, instead of waiting for 64 KiB of header. */
function checkMagic(bytes: Uint8Array, complete = false): void {
  const magic = [0x70, 0x6c, 0x79]; // "ply", then \n or \r\n
  const n = Math.min(bytes.length, 4);
  for (let i = 0; i < n; i++) {
    const ok = i < 3 ? bytes[i] === magic[i] : bytes[i] === 0x0a || bytes[i] === 0x0d;
    if (!ok) throw new RelightError('ply-not-ply', 'not a PLY file: the first line is not "ply"');
  }
  if (complete && n < 4) throw new RelightError('ply-not-ply', 'not a PLY file: the first line is not "ply"');
}

/** Parses a whole PLY held in memory. */
export function parsePly(bytes: Uint8Array | ArrayBuffer, options: PlyParseOptions = {}): PlyParseResult {
  const data = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const parser = new PlyStreamParser({ totalBytes: data.length, ...options });
  parser.push(data);
  return parser.finish();
}
