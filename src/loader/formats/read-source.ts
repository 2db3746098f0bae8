import { RelightError } from '../../errors.ts';
import { findHeaderEnd, parsePlyHeader, MAX_HEADER_BYTES, type PlyHeader } from '../ply-header.ts';
import { DEFAULT_MAX_SPLATS, PlyStreamParser, type SplatSinkFactory } from '../ply-parser.ts';
import type { UpAxis } from '../../format/up-axis.ts';
import { concatChunks } from '../../util/bytes.ts';
import { GrowableBytes, lastLineStart } from '../../util/growable-bytes.ts';
import type { ByteSource } from '../../util/byte-source.ts';
import { throwIfAborted } from './decode-guards.ts';
import { jsonFormat, sniffContainer, SNIFF_BYTES, unknownFormatError } from './detect.ts';
import type { FormatDecodeOptions, ResourceResolver, SplatFormat, SplatFormatReader } from './splat-format.ts';
// .splat has no magic number: its reader is the detection itself, and small, so it loads with this module.
import {
  looksLikeAntimatterSplat,
  plausibleSplatRows,
  readAntimatterSplat,
  SPLAT_ROW_BYTES,
  SPLAT_SNIFF_BYTES,
  SplatRowStream,
} from './antimatter-splat.ts';

export interface SourceProgress {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  readonly splats: number;
}

export interface ReadSourceOptions {
  readonly maxSplats?: number;
  /** Sibling files of a multi-file asset (an unzipped SOG, a .gltf with external buffers). */
  readonly resolve?: ResourceResolver;
  readonly signal?: AbortSignal;
  readonly onProgress?: (p: SourceProgress) => void;
  /**
   * Called after each chunk a streaming reader (PLY, .splat) has taken, with whole rows only in the sink: the
   * moment a preview of the rows so far may be taken. Never called for the formats read whole.
   */
  readonly onRowsChunk?: (p: SourceProgress) => void;
  /** Called with a whole-file format once it is recognised, before its reader makes the sink. */
  readonly onFormat?: (format: Exclude<SplatFormat, 'ply'>) => void;
}

export interface SourceDecodeResult<R> {
  readonly format: SplatFormat;
  readonly cloud: R;
  /** Splats the file declares, kept or not (PLY: the vertex count). */
  readonly declaredCount: number;
  /** The up axis the format defines (glTF, SPZ), or null where the loader must guess. */
  readonly upAxis: UpAxis | null;
  /** Where upAxis is null: the axis the format's convention names, for the guess to lean to (SPZ: +Y). */
  readonly upAxisLean: 'y' | '-y' | null;
  /** The PLY header, for PLY files. */
  readonly header: PlyHeader | null;
  readonly sourceBytes: number;
}

/** Files are held whole only for the formats that need it; no browser allocates one ArrayBuffer past this. */
const MAX_WHOLE_FILE_BYTES = 2 ** 31 - 1;

/** A macrotask turn, so that messages queued for the worker (a cancel, a newer load) are handled. */
export const yieldToTasks = (): Promise<void> => new Promise((resolve) => setTimeout(resolve, 0));

/** Readers load on first use, so a page that only shows PLY never downloads the SOG decoder's WebAssembly. */
const READERS: Readonly<Record<Exclude<SplatFormat, 'ply'>, () => Promise<SplatFormatReader>>> = {
  'compressed-ply': async () => (await import('./compressed-ply.ts')).readCompressedPly,
  spz: async () => (await import('./spz.ts')).readSpz,
  splat: async () => readAntimatterSplat,
  sog: async () => (await import('./sog.ts')).readSog,
  gltf: async () => (await import('./gltf.ts')).readGltf,
};

/**
 * Any supported splat file → the sink's scene. The container is recognised from its first bytes; PLY streams row by
 * row into the sink as chunks arrive, the other formats (attribute-major or compressed, so no row is complete before
 * the end) are read whole and then decoded into the same sink; `.splat`, row-major too, streams like PLY. One packer, one render path, whatever the format.
 */
export async function readSplatSource<R>(
  source: ByteSource,
  makeSink: SplatSinkFactory<R>,
  options: ReadSourceOptions = {},
): Promise<SourceDecodeResult<R>> {
  const { signal, onProgress } = options;
  const iterator = source.chunks[Symbol.asyncIterator]();
  let loaded = 0;
  const pending: Uint8Array[] = [];
  const sniffed = new GrowableBytes();
  let prefix: Uint8Array = new Uint8Array(0);
  let headerScannedTo = 0;
  let headerLooked = 0;
  let ended = false;
  const pull = async (): Promise<Uint8Array | null> => {
    throwIfAborted(signal);
    const { done, value } = await iterator.next();
    throwIfAborted(signal);
    if (done) {
      ended = true;
      return null;
    }
    loaded += value.length;
    return value;
  };
  try {
    // Enough bytes to recognise the container (a PLY's whole header, to tell compressed PLY from plain).
    for (;;) {
      // A PLY's whole header; for bytes without a magic number, the rows the .splat check reads.
      const container = sniffContainer(prefix).container;
      let enough: boolean;
      if (container === 'ply') {
        // Only bytes with a line end can finish the header: a long line in small chunks is scanned once.
        const fresh = prefix.subarray(headerLooked);
        enough =
          prefix.length >= MAX_HEADER_BYTES || (fresh.includes(0x0a) && findHeaderEnd(prefix, headerScannedTo) >= 0);
        headerScannedTo = lastLineStart(prefix, headerLooked, headerScannedTo);
        headerLooked = prefix.length;
      } else enough = prefix.length >= (container === 'other' && prefix.length > 0 ? SPLAT_SNIFF_BYTES : SNIFF_BYTES);
      if (enough) break;
      const chunk = await pull();
      if (!chunk) break;
      if (chunk.length === 0) continue;
      pending.push(chunk);
      // No progress yet: the reader that takes these chunks reports them (bytes only ever grow between reports).
      sniffed.append(chunk.subarray(0, Math.max(0, MAX_HEADER_BYTES - sniffed.length)));
      prefix = sniffed.view();
    }
    const container = sniffContainer(prefix).container;
    if (container === 'ply') {
      const end = findHeaderEnd(prefix);
      const header = end >= 0 ? parsePlyHeader(prefix.subarray(0, end)) : null;
      const { isCompressedPlyHeader } =
        header && header.elements.some((e) => e.name === 'chunk')
          ? await import('./compressed-ply.ts')
          : { isCompressedPlyHeader: () => false };
      if (!header || !isCompressedPlyHeader(header))
        return await streamPly(source, makeSink, options, pending, pull, () => loaded);
    }
    if (container === 'other') {
      // Row-major with no header: a file whose first rows look like .splat streams like a PLY. A file that ended
      // within the prefix keeps the whole-file check (a length that is not whole rows is then not .splat at all).
      const size = source.totalBytes ?? (ended ? loaded : null);
      if (plausibleSplatRows(prefix) && (size === null || (size > 0 && size % SPLAT_ROW_BYTES === 0))) {
        return await streamSplat(source, makeSink, options, pending, pull, () => loaded);
      }
    }
    // Whole-file formats: gather the bytes, then decode.
    const bytes = await gather(source.totalBytes, pending, pull, () => loaded, onProgress);
    const format = await wholeFileFormat(container, bytes);
    options.onFormat?.(format);
    const reader = await READERS[format]();
    // Decoding never yields: let a cancel or a newer load that arrived meanwhile be seen first.
    await yieldToTasks();
    throwIfAborted(signal);
    const decodeOptions: FormatDecodeOptions = {
      maxSplats: options.maxSplats ?? DEFAULT_MAX_SPLATS,
      ...(options.resolve ? { resolve: options.resolve } : {}),
      ...(signal ? { signal } : {}),
    };
    const result = await reader(bytes, makeSink, decodeOptions);
    throwIfAborted(signal);
    onProgress?.({ loadedBytes: loaded, totalBytes: source.totalBytes, splats: result.declaredCount });
    return {
      format: result.format,
      cloud: result.cloud,
      declaredCount: result.declaredCount,
      upAxis: result.upAxis,
      upAxisLean: result.upAxisLean ?? null,
      header: null,
      sourceBytes: bytes.length,
    };
  } finally {
    // The PLY parser may stop early (data after the vertex element): stop the download too.
    if (!ended) await iterator.return?.();
  }
}

/** The format of a file read whole, from its container (and, for JSON and bare data, its content). */
async function wholeFileFormat(
  container: ReturnType<typeof sniffContainer>['container'],
  bytes: Uint8Array,
): Promise<Exclude<SplatFormat, 'ply'>> {
  switch (container) {
    case 'ply':
      return 'compressed-ply';
    case 'gzip':
    case 'spz-raw':
      return 'spz';
    case 'zip':
      return 'sog';
    case 'glb':
      return 'gltf';
    case 'zstd':
      throw unknownFormatError(
        bytes,
        'a bare zstd stream; SPZ 4 keeps its "NGSP" header outside zstd, so this is not SPZ',
      );
    case 'json': {
      let document: unknown;
      try {
        document = JSON.parse(new TextDecoder('utf-8', { fatal: false }).decode(bytes));
      } catch (e) {
        throw new RelightError(
          'format-malformed',
          `the file is JSON that does not parse: ${e instanceof Error ? e.message : String(e)}`,
        );
      }
      const format = jsonFormat(document);
      if (format === 'gltf' || format === 'sog') return format;
      throw unknownFormatError(bytes, 'JSON that is neither a glTF asset nor a SOG meta.json');
    }
    case 'other': {
      if (looksLikeAntimatterSplat(bytes)) return 'splat';
      throw unknownFormatError(bytes);
    }
  }
}

/** The chunks already read plus the rest of the stream, as one array (filled in place when the size is known). */
async function gather(
  totalBytes: number | null,
  pending: Uint8Array[],
  pull: () => Promise<Uint8Array | null>,
  loaded: () => number,
  onProgress?: (p: SourceProgress) => void,
): Promise<Uint8Array> {
  const tooLarge = () =>
    new RelightError(
      'format-too-many-splats',
      `the file is over ${MAX_WHOLE_FILE_BYTES} bytes, more than can be decoded in one piece`,
    );
  if (totalBytes !== null && totalBytes > MAX_WHOLE_FILE_BYTES) throw tooLarge();
  // A known size: one array filled in place, no second copy. A stream that runs past it falls back to collecting.
  const out = totalBytes !== null ? new Uint8Array(totalBytes) : null;
  const chunks: Uint8Array[] = [];
  let size = 0;
  let collecting = out === null;
  const take = (chunk: Uint8Array) => {
    if (!collecting && size + chunk.length <= out!.length) out!.set(chunk, size);
    else {
      if (!collecting) chunks.push(out!.subarray(0, size));
      collecting = true;
      chunks.push(chunk);
    }
    size += chunk.length;
    if (size > MAX_WHOLE_FILE_BYTES) throw tooLarge();
  };
  for (const chunk of pending) take(chunk);
  // Copied: the chunks read to recognise the file are not held for the rest of the load.
  pending.length = 0;
  for (;;) {
    const chunk = await pull();
    if (!chunk) break;
    take(chunk);
    onProgress?.({ loadedBytes: loaded(), totalBytes, splats: 0 });
  }
  // A stream shorter than its declared size gives what arrived: the reader reports the truncation.
  return collecting ? concatChunks(chunks) : out!.subarray(0, size);
}

/** A reader that takes a file chunk by chunk, whole rows in the sink after each (PlyStreamParser, SplatRowStream). */
interface RowStream {
  push(chunk: Uint8Array): void;
  /** Rows read so far. */
  readonly splatCount: number;
  /** Whether the rest of the file is not needed (PLY: data after the vertex element). */
  readonly done: boolean;
}

/** Feeds the chunks already read and then the rest as they arrive, reporting after each; ends with the stream. */
async function feedRows(
  stream: RowStream,
  totalBytes: number | null,
  options: ReadSourceOptions,
  pending: Uint8Array[],
  pull: () => Promise<Uint8Array | null>,
  loaded: () => number,
): Promise<void> {
  const report = () => {
    const p = { loadedBytes: loaded(), totalBytes, splats: stream.splatCount };
    options.onProgress?.(p);
    if (!stream.done) options.onRowsChunk?.(p);
  };
  for (const chunk of pending) {
    stream.push(chunk);
    if (stream.done) break;
  }
  // Parsed: the chunks read to recognise the file are not held for the rest of the load.
  pending.length = 0;
  report();
  while (!stream.done) {
    const chunk = await pull();
    if (!chunk) break;
    stream.push(chunk);
    report();
  }
}

/** A `.splat`: whole rows into the sink as each chunk arrives. */
async function streamSplat<R>(
  source: ByteSource,
  makeSink: SplatSinkFactory<R>,
  options: ReadSourceOptions,
  pending: Uint8Array[],
  pull: () => Promise<Uint8Array | null>,
  loaded: () => number,
): Promise<SourceDecodeResult<R>> {
  const stream = new SplatRowStream<R>(makeSink, {
    totalBytes: source.totalBytes,
    ...(options.maxSplats !== undefined ? { maxSplats: options.maxSplats } : {}),
    ...(options.signal ? { signal: options.signal } : {}),
  });
  await feedRows(stream, source.totalBytes, options, pending, pull, loaded);
  const { cloud, declaredCount } = stream.finish();
  return {
    format: 'splat',
    cloud,
    declaredCount,
    upAxis: null,
    upAxisLean: null,
    header: null,
    sourceBytes: loaded(),
  };
}

/** A plain PLY: the incremental parser, fed the chunks already read and then the rest as they arrive. */
async function streamPly<R>(
  source: ByteSource,
  makeSink: SplatSinkFactory<R>,
  options: ReadSourceOptions,
  pending: Uint8Array[],
  pull: () => Promise<Uint8Array | null>,
  loaded: () => number,
): Promise<SourceDecodeResult<R>> {
  const parser = new PlyStreamParser<R>(
    {
      ...(source.totalBytes !== null ? { totalBytes: source.totalBytes } : {}),
      ...(options.maxSplats !== undefined ? { maxSplats: options.maxSplats } : {}),
    },
    makeSink,
  );
  await feedRows(parser, source.totalBytes, options, pending, pull, loaded);
  const { header, cloud } = parser.finish();
  return {
    format: 'ply',
    cloud,
    declaredCount: header.elements.find((e) => e.name === 'vertex')?.count ?? 0,
    upAxis: null,
    upAxisLean: null,
    header,
    sourceBytes: loaded(),
  };
}
