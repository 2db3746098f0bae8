import { RelightError, isRelightError } from '../../errors.ts';
import { maxSplatsOf, noUsableSplats, throwIfAborted } from './decode-guards.ts';
import { type PlyElement, type PlyHeader, findHeaderEnd, parsePlyHeader, MAX_HEADER_BYTES } from '../ply-header.ts';
import { SCALAR_SIZE, type PlyScalarType } from '../ply-types.ts';
import type { SplatKind } from '../../format/splat-kind.ts';
import { canonicalRowLayout, dcFromColor, logit } from './canonical-row.ts';
import type { SplatFormatReader } from './splat-format.ts';

/**
 * PlayCanvas compressed PLY (written by SuperSplat and splat-transform): a binary little-endian PLY with
 * - `element chunk N`: per 256 splats, float bounds of position, log-scale and (newer files) degree-0 colour;
 * - `element vertex M`: four uints per splat, each quantised within its chunk's bounds;
 * - optional `element sh M`: uchar f_rest_* in PLY's channel-major order.
 * Reference: playcanvas/splat-transform's decompress-ply.ts (reader) and compressed-chunk.ts (writer).
 */

const NAME = 'compressed PLY';
const SPLATS_PER_CHUNK = 256;

const CHUNK_BOUNDS = [
  'min_x',
  'min_y',
  'min_z',
  'max_x',
  'max_y',
  'max_z',
  'min_scale_x',
  'min_scale_y',
  'min_scale_z',
  'max_scale_x',
  'max_scale_y',
  'max_scale_z',
] as const;
/** Colour bounds; files written before SuperSplat added them store the colour itself in [0, 1]. */
const CHUNK_COLOR = ['min_r', 'min_g', 'min_b', 'max_r', 'max_g', 'max_b'] as const;
const PACKED = ['packed_position', 'packed_rotation', 'packed_scale', 'packed_color'] as const;
/** f_rest per splat → SH degree. */
const SH_DEGREE_OF_REST: Readonly<Record<number, number>> = { 9: 1, 24: 2, 45: 3 };

/**
 * True when a PLY header is a compressed PLY, from the header alone: a `chunk` element beside a `vertex` element
 * that has a `packed_*` property or no `x`. A file missing some packed properties is still recognised, so that
 * reading it names what is missing instead of failing as a plain PLY without positions.
 */
export function isCompressedPlyHeader(header: PlyHeader): boolean {
  const vertex = header.elements.find((e) => e.name === 'vertex');
  if (!vertex || !header.elements.some((e) => e.name === 'chunk')) return false;
  return vertex.properties.some((p) => p.name.startsWith('packed_')) || !vertex.properties.some((p) => p.name === 'x');
}

/** Byte offset of each named scalar property within an element's record, checked for the expected type. */
function propertyOffsets(element: PlyElement, names: readonly string[], type: PlyScalarType): number[] {
  const offsets = new Map<string, { offset: number; type: PlyScalarType }>();
  let offset = 0;
  for (const p of element.properties) {
    if (p.kind === 'list') {
      const what = `the ${element.name} element has a list property "${p.name}"`;
      throw new RelightError('format-malformed', `${NAME}: ${what}`);
    }
    offsets.set(p.name, { offset, type: p.type });
    offset += SCALAR_SIZE[p.type];
  }
  return names.map((name) => {
    const found = offsets.get(name);
    if (!found) {
      throw new RelightError('format-malformed', `${NAME}: the ${element.name} element lacks the property "${name}"`);
    }
    if (found.type !== type) {
      throw new RelightError(
        'format-malformed',
        `${NAME}: ${element.name} property "${name}" is ${found.type}, expected ${type}`,
      );
    }
    return found.offset;
  });
}

/** The header, with the PLY parser's errors re-typed as this format's. */
function readHeader(bytes: Uint8Array): PlyHeader {
  if (bytes.length === 0) throw new RelightError('format-malformed', `${NAME}: the file is empty`);
  const magic = bytes[0] === 0x70 && bytes[1] === 0x6c && bytes[2] === 0x79 && (bytes[3] === 0x0a || bytes[3] === 0x0d);
  if (!magic) throw new RelightError('format-malformed', `${NAME}: the file does not start with the line "ply"`);
  try {
    const end = findHeaderEnd(bytes);
    if (end < 0) {
      throw new RelightError('format-truncated', `${NAME}: the file ends (${bytes.length} bytes) inside its header`);
    }
    return parsePlyHeader(bytes.subarray(0, end));
  } catch (e) {
    if (isRelightError(e) && e.code.startsWith('ply-')) {
      const cut = e.code === 'ply-missing-end-header' && bytes.length < MAX_HEADER_BYTES;
      throw new RelightError(cut ? 'format-truncated' : 'format-malformed', `${NAME}: ${e.message}`);
    }
    throw e;
  }
}

/** Brush's `SplatRenderMode: 2dgs` comment (which splat-transform writes too): the last mode comment wins. */
function kindFromComments(comments: readonly string[]): SplatKind {
  let kind: SplatKind = '3dgs';
  for (const c of comments) {
    const m = /^splatrendermode:\s*(\S+)/i.exec(c.trim());
    if (m) kind = m[1].toLowerCase() === '2dgs' ? '2dgs' : '3dgs';
  }
  return kind;
}

interface Section {
  readonly element: PlyElement;
  readonly offset: number;
  readonly stride: number;
}

/** Where each element's records start, in header order; checks that the bytes of `needed` are all present. */
function locate(header: PlyHeader, bytes: Uint8Array, needed: readonly PlyElement[]): Map<PlyElement, Section> {
  const sections = new Map<PlyElement, Section>();
  let offset = header.byteLength;
  for (const element of header.elements) {
    if (needed.every((e) => sections.has(e))) break;
    const stride = element.binaryStride;
    if (stride === null) {
      const what = `element "${element.name}" has list properties before the splat data`;
      throw new RelightError('format-unsupported', `${NAME}: ${what}`);
    }
    const length = element.count * stride;
    if (needed.includes(element) && offset + length > bytes.length) {
      throw new RelightError(
        'format-truncated',
        `${NAME} is truncated: its ${element.name} element (${element.count} × ${stride} bytes) needs ` +
          `${offset + length} bytes in all, the file has ${bytes.length}`,
      );
    }
    sections.set(element, { element, offset, stride });
    offset += length;
  }
  return sections;
}

const lerp = (a: number, b: number, t: number): number => a * (1 - t) + b * t;

/** Reads a whole compressed PLY into the sink: rows in the file's order (the writer's Morton order). */
export const readCompressedPly: SplatFormatReader = async (bytes, makeSink, options) => {
  const max = maxSplatsOf(options);
  throwIfAborted(options.signal);

  const header = readHeader(bytes);
  if (header.format !== 'binary_little_endian') {
    throw new RelightError('format-unsupported', `${NAME} must be binary_little_endian, this one is ${header.format}`);
  }
  const find = (name: string): PlyElement | undefined => header.elements.find((e) => e.name === name);
  const chunk = find('chunk');
  const vertex = find('vertex');
  if (!chunk || !vertex) {
    throw new RelightError('format-malformed', `${NAME}: the header lacks the "${chunk ? 'vertex' : 'chunk'}" element`);
  }
  const sh = find('sh');

  const bounds = propertyOffsets(chunk, CHUNK_BOUNDS, 'float');
  const hasColor = CHUNK_COLOR.some((n) => chunk.properties.some((p) => p.name === n));
  const colorBounds = hasColor ? propertyOffsets(chunk, CHUNK_COLOR, 'float') : null;
  const packed = propertyOffsets(vertex, PACKED, 'uint');
  let shDegree = 0;
  let restOffsets: number[] = [];
  if (sh) {
    const restCount = sh.properties.length;
    shDegree = SH_DEGREE_OF_REST[restCount] ?? -1;
    if (shDegree < 0) {
      const what = `the sh element has ${restCount} properties; expected 9, 24 or 45`;
      throw new RelightError('format-malformed', `${NAME}: ${what}`);
    }
    restOffsets = propertyOffsets(
      sh,
      Array.from({ length: restCount }, (_, i) => `f_rest_${i}`),
      'uchar',
    );
    if (sh.count !== vertex.count) {
      throw new RelightError('format-malformed', `${NAME}: ${sh.count} sh records for ${vertex.count} splats`);
    }
  }

  const count = vertex.count;
  const chunks = Math.ceil(count / SPLATS_PER_CHUNK);
  if (chunk.count !== chunks) {
    throw new RelightError(
      'format-malformed',
      `${NAME}: ${count} splats need ${chunks} chunks of ${SPLATS_PER_CHUNK}, the header declares ${chunk.count}`,
    );
  }
  if (count === 0) throw new RelightError('format-malformed', `${NAME}: the file declares no splats`);
  if (count > max) {
    throw new RelightError('format-too-many-splats', `${NAME} declares ${count} splats; the limit is ${max}`);
  }
  const sections = locate(header, bytes, sh ? [chunk, vertex, sh] : [chunk, vertex]);
  const chunkAt = sections.get(chunk)!;
  const vertexAt = sections.get(vertex)!;
  const shAt = sh ? sections.get(sh)! : null;

  const kind = kindFromComments(header.comments);
  const layout = canonicalRowLayout(kind, shDegree);
  const sink = makeSink(layout.map, count);
  const row = new Float64Array(layout.width);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const f32 = (offset: number): number => view.getFloat32(offset, true);
  const u32 = (offset: number): number => view.getUint32(offset, true);
  const { dc, opacity, scale: sc, rotation: rot, shRest: rest } = layout;
  const scaleN = kind === '3dgs' ? 3 : 2;
  const chunkBounds = new Float64Array(18);

  for (let c = 0; c < chunks; c++) {
    throwIfAborted(options.signal);
    const base = chunkAt.offset + c * chunkAt.stride;
    for (let k = 0; k < 12; k++) chunkBounds[k] = f32(base + bounds[k]);
    for (let k = 0; k < 6; k++) chunkBounds[12 + k] = colorBounds ? f32(base + colorBounds[k]) : k < 3 ? 0 : 1;
    const end = Math.min(count, (c + 1) * SPLATS_PER_CHUNK);
    for (let i = c * SPLATS_PER_CHUNK; i < end; i++) {
      const v = vertexAt.offset + i * vertexAt.stride;
      const position = u32(v + packed[0]);
      const rotation = u32(v + packed[1]);
      const scale = u32(v + packed[2]);
      const color = u32(v + packed[3]);
      // Position and log-scale: 11/10/11 bits (x high), each a fraction of its chunk's range.
      row[0] = lerp(chunkBounds[0], chunkBounds[3], (position >>> 21) / 2047);
      row[1] = lerp(chunkBounds[1], chunkBounds[4], ((position >>> 11) & 1023) / 1023);
      row[2] = lerp(chunkBounds[2], chunkBounds[5], (position & 2047) / 2047);
      // Colour: RGB 8 bits each within the chunk's colour range (0.5 + C0·f_dc), then opacity after sigmoid.
      row[dc] = dcFromColor(lerp(chunkBounds[12], chunkBounds[15], (color >>> 24) / 255));
      row[dc + 1] = dcFromColor(lerp(chunkBounds[13], chunkBounds[16], ((color >>> 16) & 255) / 255));
      row[dc + 2] = dcFromColor(lerp(chunkBounds[14], chunkBounds[17], ((color >>> 8) & 255) / 255));
      row[opacity] = logit((color & 255) / 255);
      row[sc] = lerp(chunkBounds[6], chunkBounds[9], (scale >>> 21) / 2047);
      row[sc + 1] = lerp(chunkBounds[7], chunkBounds[10], ((scale >>> 11) & 1023) / 1023);
      // 2DGS (a mode comment): the layout is fixed, so the writer kept a third scale, which is not a surfel's.
      if (scaleN === 3) row[sc + 2] = lerp(chunkBounds[8], chunkBounds[11], (scale & 2047) / 2047);
      unpackRotation(rotation, row, rot);
      if (shAt) {
        const s = shAt.offset + i * shAt.stride;
        for (let k = 0; k < restOffsets.length; k++) row[rest + k] = dequantiseSh(bytes[s + restOffsets[k]]);
      }
      sink.add(row);
    }
  }
  if (sink.size === 0) throw noUsableSplats(NAME, sink.dropped);
  return { format: 'compressed-ply', cloud: sink.build(), kind, declaredCount: count, shDegree, upAxis: null };
};

/** √2: the three smallest components of a unit quaternion lie in [−1/√2, 1/√2] and are stored as (q·√2/2 + 0.5). */
const ROTATION_RANGE = Math.SQRT2;

/**
 * Smallest three: bits 30–31 name the largest component (0 = w, i.e. rot_0, … 3 = z), the other three follow in
 * order, 10 bits each from bit 20 down; the largest is rebuilt as the positive root of the unit length.
 */
function unpackRotation(packed: number, row: Float64Array, at: number): void {
  const a = ((packed >>> 20) & 1023) / 1023 - 0.5;
  const b = ((packed >>> 10) & 1023) / 1023 - 0.5;
  const c = (packed & 1023) / 1023 - 0.5;
  const qa = a * ROTATION_RANGE,
    qb = b * ROTATION_RANGE,
    qc = c * ROTATION_RANGE;
  const largest = Math.sqrt(Math.max(0, 1 - (qa * qa + qb * qb + qc * qc)));
  const which = packed >>> 30;
  row[at] = which === 0 ? largest : qa;
  row[at + 1] = which === 1 ? largest : which === 0 ? qa : qb;
  row[at + 2] = which === 2 ? largest : which < 2 ? qb : qc;
  row[at + 3] = which === 3 ? largest : qc;
}

/** Bytes are trunc((v/8 + 0.5)·256) clamped: the bin's midpoint, except the end bins, which are exactly ±4. */
function dequantiseSh(byte: number): number {
  const n = byte === 0 ? 0 : byte === 255 ? 1 : (byte + 0.5) / 256;
  return (n - 0.5) * 8;
}
