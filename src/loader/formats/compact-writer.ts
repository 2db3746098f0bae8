import { MeshoptEncoder } from 'meshoptimizer/encoder';
import { shBandRotation } from './sh-rotation.ts';
import { RelightError } from '../../errors.ts';
import { mortonCodes } from '../morton-reorder.ts';
import { RadixSorter } from '../radix-sort.ts';
import { SH_C0, type SplatCloud } from '../splat-cloud.ts';
import type { UpAxis } from '../../format/up-axis.ts';
import { COMPONENT } from './gltf-accessors.ts';
import {
  RELIGHT_MATERIAL_ATTRIBUTES,
  RELIGHT_MATERIAL_EXTENSION,
  RELIGHT_MATERIAL_MODEL,
} from './gltf-relight-material.ts';

/**
 * The compact relightable splat file (docs/COMPACT-FORMAT.md): glTF 2.0 binary with KHR_gaussian_splatting, our
 * RELIGHT_gaussian_splatting_material for the Ref-Gaussian material, and every buffer view compressed with
 * EXT_meshopt_compression
 * (https://github.com/KhronosGroup/glTF/tree/main/extensions/2.0/Vendor/EXT_meshopt_compression).
 * Splats are written in Morton order, so neighbours in the file are neighbours in space and the codec's byte deltas
 * stay small. Float attributes go through the codec's exponential filter with exponents the writer picks: one fixed
 * exponent per attribute makes a uniform grid (positions, SH), one per value a relative one (scales); the decoded
 * accessors are plain floats, as KHR_gaussian_splatting requires of POSITION and the SH.
 */

export type CompactQuality = 'high' | 'medium' | 'low';

export const COMPACT_QUALITIES: readonly CompactQuality[] = ['high', 'medium', 'low'];

/** How finely each attribute is kept; docs/COMPACT-FORMAT.md gives the error bound each one implies. */
export interface CompactPreset {
  /** Position grid: step 2^⌊log2(extent · 2^−bits)⌋, extent the bounding box's largest side. */
  readonly positionBits: number;
  /** K of the meshopt quaternion filter: the three smallest components as K-bit signed integers (4–16). */
  readonly rotationBits: number;
  /** Mantissa bits of each linear scale, with its own exponent (relative error ≤ 2^−bits). */
  readonly scaleBits: number;
  /** Opacity as unsigned byte (8) or short (16) normalized. */
  readonly opacityBits: 8 | 16;
  /** log2 of the SH_DEGREE_0_COEF_0 grid step (f_dc units; the colour step is C0 times it). */
  readonly dcStepLog2: number;
  /** log2 of the grid step of the higher SH bands. */
  readonly restStepLog2: number;
  /** Reflectance and roughness as unsigned byte (8) or short (16) normalized; albedo is always a byte. */
  readonly materialBits: 8 | 16;
}

export const COMPACT_PRESETS: Readonly<Record<CompactQuality, CompactPreset>> = {
  high: {
    positionBits: 18,
    rotationBits: 14,
    scaleBits: 10,
    opacityBits: 16,
    dcStepLog2: -10,
    restStepLog2: -8,
    materialBits: 16,
  },
  medium: {
    positionBits: 16,
    rotationBits: 12,
    scaleBits: 8,
    opacityBits: 8,
    dcStepLog2: -8,
    restStepLog2: -5,
    materialBits: 8,
  },
  low: {
    positionBits: 14,
    rotationBits: 10,
    scaleBits: 6,
    opacityBits: 8,
    dcStepLog2: -7,
    restStepLog2: -4,
    materialBits: 8,
  },
};

export interface CompactWriteOptions {
  /** A preset's name, or the precisions themselves. */
  readonly quality: CompactQuality | CompactPreset;
  /** The scene's up axis; the writer turns the scene to put it on glTF's +Y (default 'y': as it is). */
  readonly upAxis?: UpAxis;
  /** Drop SH bands above this degree (default: keep the scene's; bands that are all zero are always dropped). */
  readonly maxShDegree?: number;
}

export interface CompactEncoding {
  readonly bytes: Uint8Array;
  /** order[k] is the input index of the file's splat k (the Morton order). */
  readonly order: Uint32Array;
  readonly shDegree: number;
  /** Compressed bytes per attribute semantic (the SH rest bands summed under "SH_REST"). */
  readonly attributeBytes: Readonly<Record<string, number>>;
  /** The GLB's JSON chunk, header included. */
  readonly jsonBytes: number;
}

const KHR = 'KHR_gaussian_splatting';
const MESHOPT = 'EXT_meshopt_compression';
/** meshopt encoder effort (0–3); the decoder's speed does not depend on it. */
const ENCODE_LEVEL = 3;
/** EXT_meshopt_compression knows only the version 0 bitstream (KHR_meshopt_compression adds version 1). */
const BITSTREAM_VERSION = 0;
const MAX_MANTISSA = 2 ** 23 - 1;
const ARRAY_BUFFER = 34962;

let encoderReady = false;
const ready = MeshoptEncoder.ready.then(() => {
  encoderReady = true;
});

/** Resolves once the meshopt encoder (WebAssembly) is instantiated; writeCompactGltf needs it. */
export function prepareCompactWriter(): Promise<void> {
  return ready;
}

/**
 * The rotation that takes the scene's up axis to glTF's +Y, as a quaternion (w, x, y, z) and the signed axis
 * permutation it is: −90° about X for Z-up, (x, y, z) → (x, z, −y); 180° about X for −Y up,
 * (x, y, z) → (x, −y, −z), which also takes COLMAP's forward +Z to glTF's −Z.
 */
interface Frame {
  readonly quaternion: readonly [number, number, number, number];
  /** Output axis a is sign[a] · input axis from[a]. */
  readonly from: readonly [number, number, number];
  readonly sign: readonly [number, number, number];
}

const FRAMES: Readonly<Record<UpAxis, Frame | null>> = {
  y: null,
  z: { quaternion: [Math.SQRT1_2, -Math.SQRT1_2, 0, 0], from: [0, 2, 1], sign: [1, 1, -1] },
  '-y': { quaternion: [0, 1, 0, 0], from: [0, 1, 2], sign: [1, -1, -1] },
};

/**
 * The rotation (x, y, z, w) the writer applies to a scene whose up axis is `up` (null for none): a camera of the
 * input sees the same image of the file when turned by it.
 */
export function compactFrameRotation(up: UpAxis): readonly number[] | null {
  const f = FRAMES[up];
  return f ? [f.quaternion[1], f.quaternion[2], f.quaternion[3], f.quaternion[0]] : null;
}

/** The frame's signed permutation as a column-major 3 × 3 rotation (output axis a = sign[a] · input axis from[a]). */
function frameMatrix(frame: Frame): Float64Array {
  const r = new Float64Array(9);
  for (let a = 0; a < 3; a++) r[frame.from[a] * 3 + a] = frame.sign[a];
  return r;
}

/**
 * The scene in glTF's frame (+Y up): positions permuted, quaternions turned (q_R ⊗ q), SH bands rotated. Done
 * before quantisation, so it costs no precision, and every reader gets the data as it renders it (a node rotation
 * would leave other viewers to rotate the SH themselves, which the spec only recommends).
 */
function toGltfFrame(cloud: SplatCloud, up: UpAxis): SplatCloud {
  const frame = FRAMES[up];
  if (!frame) return cloud;
  const n = cloud.count;
  const positions = new Float32Array(n * 3);
  const rotations = new Float32Array(n * 4);
  const [w1, x1, y1, z1] = frame.quaternion;
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) positions[i * 3 + a] = frame.sign[a] * cloud.positions[i * 3 + frame.from[a]];
    const [w2, x2, y2, z2] = cloud.rotations.subarray(i * 4, i * 4 + 4);
    rotations[i * 4] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2;
    rotations[i * 4 + 1] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2;
    rotations[i * 4 + 2] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2;
    rotations[i * 4 + 3] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2;
  }
  let shRest = cloud.shRest;
  if (shRest) {
    const rest = shRest;
    const perSplat = rest.length / n / 3;
    const out = new Float32Array(rest.length);
    const scratch = new Float64Array(7);
    for (let l = 1; (l + 1) * (l + 1) - 1 <= perSplat; l++) {
      const g = shBandRotation(l, frameMatrix(frame)),
        m = 2 * l + 1,
        first = l * l - 1;
      for (let i = 0; i < n; i++) {
        for (let c = 0; c < 3; c++) {
          for (let j = 0; j < m; j++) scratch[j] = rest[(i * perSplat + first + j) * 3 + c];
          for (let k = 0; k < m; k++) {
            let v = 0;
            for (let j = 0; j < m; j++) v += g[k * m + j] * scratch[j];
            out[(i * perSplat + first + k) * 3 + c] = v;
          }
        }
      }
    }
    shRest = out;
  }
  return { ...cloud, positions, rotations, shRest };
}

/** The highest SH band with a non-zero coefficient: bands that are all zero (generated scenes) cost nothing to drop. */
function usedShDegree(cloud: SplatCloud): number {
  const rest = cloud.shRest;
  if (!rest) return 0;
  const perSplat = rest.length / Math.max(1, cloud.count);
  for (let degree = cloud.shDegree; degree > 0; degree--) {
    const from = 3 * (degree * degree - 1),
      to = 3 * ((degree + 1) * (degree + 1) - 1);
    for (let i = 0; i < cloud.count; i++) {
      for (let j = from; j < to; j++) if (rest[i * perSplat + j] !== 0) return degree;
    }
  }
  return 0;
}

/** Morton order of the splat centres (order[k] = input index). */
export function compactOrder(cloud: SplatCloud): Uint32Array {
  const n = cloud.count;
  return new RadixSorter(n).sort(mortonCodes(cloud.positions, n), n, 30).slice();
}

/** An exponential-filter word: value m · 2^e, e in the top byte, m a signed 24-bit integer below it. */
const expWord = (e: number, m: number): number => (e << 24) | (m & 0xffffff) | 0;

/**
 * The exponent of a uniform grid of step 2^stepLog2 for values up to `maxAbs`, coarsened where the mantissa would
 * not hold the largest value; clamped to the filter's [−100, 100].
 */
function gridExponent(stepLog2: number, maxAbs: number): number {
  let e = Math.max(-100, Math.min(100, stepLog2));
  while (e < 100 && maxAbs / 2 ** e > MAX_MANTISSA) e++;
  return e;
}

/** `values` (in file order) as exponential-filter words on the grid of step 2^e. */
function gridWords(values: ArrayLike<number>, e: number): Int32Array {
  const step = 2 ** e;
  const out = new Int32Array(values.length);
  for (let i = 0; i < values.length; i++) {
    out[i] = expWord(e, Math.max(-MAX_MANTISSA, Math.min(MAX_MANTISSA, Math.round(values[i] / step))));
  }
  return out;
}

/** A positive value with `bits` of mantissa and its own exponent (0 for zero), as one filter word. */
function relativeWord(v: number, bits: number): number {
  if (!(v > 0)) return 0;
  let e = Math.floor(Math.log2(v)) - (bits - 1);
  let m = Math.round(v / 2 ** e);
  // log2 may land one off near a power of two: bring m back into [2^(bits−1), 2^bits].
  if (m > 2 ** bits) m = Math.round(v / 2 ** ++e);
  else if (m < 2 ** (bits - 1)) m = Math.round(v / 2 ** --e);
  if (e < -100 || e > 100) {
    e = Math.max(-100, Math.min(100, e));
    m = Math.min(MAX_MANTISSA, Math.round(v / 2 ** e));
  }
  return expWord(e, m);
}

/** The value an exponential-filter word decodes to. */
export function decodeExpWord(word: number): number {
  return 2 ** (word >> 24) * ((word << 8) >> 8);
}

interface EncodedView {
  readonly semantic: string;
  readonly count: number;
  readonly stride: number;
  readonly filter: 'NONE' | 'EXPONENTIAL' | 'QUATERNION';
  readonly compressed: Uint8Array;
  readonly accessor: { componentType: number; type: string; normalized?: true; min?: number[]; max?: number[] };
}

function encodeView(
  semantic: string,
  raw: Uint8Array,
  count: number,
  stride: number,
  filter: EncodedView['filter'],
  accessor: EncodedView['accessor'],
): EncodedView {
  const compressed = MeshoptEncoder.encodeVertexBufferLevel(raw, count, stride, ENCODE_LEVEL, BITSTREAM_VERSION);
  return { semantic, count, stride, filter, compressed, accessor };
}

const bytesOf = (a: Int32Array | Uint16Array): Uint8Array => new Uint8Array(a.buffer, a.byteOffset, a.byteLength);

/** Unsigned normalized integers of `bits` for [0, 1] values, `components` per splat, in a stride-4 layout. */
function unorm(values: ArrayLike<number>, order: Uint32Array, components: number, bits: 8 | 16): Uint8Array {
  const n = order.length;
  const out = new Uint8Array(n * 4);
  const max = bits === 8 ? 255 : 65535;
  const u16 = bits === 16 ? new Uint16Array(out.buffer) : null;
  for (let k = 0; k < n; k++) {
    for (let c = 0; c < components; c++) {
      const v = values[order[k] * components + c];
      const q = Math.round(Math.min(1, Math.max(0, v)) * max); // NaN never reaches here (the sinks drop it)
      if (u16) u16[k * 2 + c] = q;
      else out[k * 4 + c] = q;
    }
  }
  return out;
}

function positionView(cloud: SplatCloud, order: Uint32Array, p: CompactPreset): EncodedView {
  const n = order.length;
  const ordered = new Float64Array(n * 3);
  const lo = [Infinity, Infinity, Infinity],
    hi = [-Infinity, -Infinity, -Infinity];
  let maxAbs = 0;
  for (let k = 0; k < n; k++) {
    for (let a = 0; a < 3; a++) {
      const v = cloud.positions[order[k] * 3 + a];
      ordered[k * 3 + a] = v;
      if (v < lo[a]) lo[a] = v;
      if (v > hi[a]) hi[a] = v;
      maxAbs = Math.max(maxAbs, Math.abs(v));
    }
  }
  const extent = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  // A scene of one point (no extent) keeps 2^−20 of its distance from the origin.
  const target = extent > 0 ? extent * 2 ** -p.positionBits : Math.max(maxAbs, 1) * 2 ** -20;
  const e = gridExponent(Math.floor(Math.log2(target)), maxAbs);
  const words = gridWords(ordered, e);
  // POSITION's min and max are required, and must be those of the decoded values.
  const min = [Infinity, Infinity, Infinity],
    max = [-Infinity, -Infinity, -Infinity];
  for (let k = 0; k < n; k++) {
    for (let a = 0; a < 3; a++) {
      const v = decodeExpWord(words[k * 3 + a]);
      if (v < min[a]) min[a] = v;
      if (v > max[a]) max[a] = v;
    }
  }
  return encodeView('POSITION', bytesOf(words), n, 12, 'EXPONENTIAL', {
    componentType: COMPONENT.FLOAT,
    type: 'VEC3',
    min,
    max,
  });
}

function rotationView(cloud: SplatCloud, order: Uint32Array, p: CompactPreset): EncodedView {
  const n = order.length;
  const xyzw = new Float32Array(n * 4);
  for (let k = 0; k < n; k++) {
    const i = order[k] * 4;
    xyzw[k * 4] = cloud.rotations[i + 1];
    xyzw[k * 4 + 1] = cloud.rotations[i + 2];
    xyzw[k * 4 + 2] = cloud.rotations[i + 3];
    xyzw[k * 4 + 3] = cloud.rotations[i];
  }
  const raw = MeshoptEncoder.encodeFilterQuat(xyzw, n, 8, p.rotationBits);
  return encodeView(`${KHR}:ROTATION`, raw, n, 8, 'QUATERNION', {
    componentType: COMPONENT.SHORT,
    type: 'VEC4',
    normalized: true,
  });
}

function scaleView(cloud: SplatCloud, order: Uint32Array, p: CompactPreset): EncodedView {
  const n = order.length,
    s = cloud.scaleComponents;
  const words = new Int32Array(n * 3);
  for (let k = 0; k < n; k++) {
    for (let a = 0; a < s; a++) words[k * 3 + a] = relativeWord(cloud.scales[order[k] * s + a], p.scaleBits);
  }
  const accessor = { componentType: COMPONENT.FLOAT, type: 'VEC3' };
  return encodeView(`${KHR}:SCALE`, bytesOf(words), n, 12, 'EXPONENTIAL', accessor);
}

function opacityView(cloud: SplatCloud, order: Uint32Array, p: CompactPreset): EncodedView {
  const raw = unorm(cloud.opacities, order, 1, p.opacityBits);
  const componentType = p.opacityBits === 8 ? COMPONENT.UNSIGNED_BYTE : COMPONENT.UNSIGNED_SHORT;
  const accessor = { componentType, type: 'SCALAR', normalized: true } as const;
  return encodeView(`${KHR}:OPACITY`, raw, order.length, 4, 'NONE', accessor);
}

/** SH_DEGREE_0_COEF_0 (f_dc, from the activated colour) and, up to `degree`, the higher bands, one view each. */
function shViews(cloud: SplatCloud, order: Uint32Array, p: CompactPreset, degree: number): EncodedView[] {
  const n = order.length;
  const views: EncodedView[] = [];
  const vec3 = (semantic: string, values: Float64Array, stepLog2: number): EncodedView => {
    let maxAbs = 0;
    for (const v of values) maxAbs = Math.max(maxAbs, Math.abs(v));
    const words = gridWords(values, gridExponent(stepLog2, maxAbs));
    const accessor = { componentType: COMPONENT.FLOAT, type: 'VEC3' };
    return encodeView(semantic, bytesOf(words), n, 12, 'EXPONENTIAL', accessor);
  };
  const dc = new Float64Array(n * 3);
  for (let k = 0; k < n; k++) {
    for (let c = 0; c < 3; c++) dc[k * 3 + c] = (cloud.colors[order[k] * 3 + c] - 0.5) / SH_C0;
  }
  views.push(vec3(`${KHR}:SH_DEGREE_0_COEF_0`, dc, p.dcStepLog2));
  const perSplat = cloud.shRest ? cloud.shRest.length / Math.max(1, cloud.count) / 3 : 0;
  let coefficient = 0;
  for (let l = 1; l <= degree; l++) {
    for (let m = 0; m < 2 * l + 1; m++, coefficient++) {
      const values = new Float64Array(n * 3);
      for (let k = 0; k < n; k++) {
        for (let c = 0; c < 3; c++) values[k * 3 + c] = cloud.shRest![(order[k] * perSplat + coefficient) * 3 + c];
      }
      views.push(vec3(`${KHR}:SH_DEGREE_${l}_COEF_${m}`, values, p.restStepLog2));
    }
  }
  return views;
}

function materialViews(cloud: SplatCloud, order: Uint32Array, p: CompactPreset): EncodedView[] {
  const m = cloud.material!;
  const n = order.length;
  const unitType = p.materialBits === 8 ? COMPONENT.UNSIGNED_BYTE : COMPONENT.UNSIGNED_SHORT;
  const a = RELIGHT_MATERIAL_ATTRIBUTES;
  const unit = { componentType: unitType, type: 'SCALAR', normalized: true } as const;
  const albedo = { componentType: COMPONENT.UNSIGNED_BYTE, type: 'VEC3', normalized: true } as const;
  return [
    encodeView(a.albedo, unorm(m.albedo, order, 3, 8), n, 4, 'NONE', albedo),
    encodeView(a.reflectance, unorm(m.reflectance, order, 1, p.materialBits), n, 4, 'NONE', unit),
    encodeView(a.roughness, unorm(m.roughness, order, 1, p.materialBits), n, 4, 'NONE', unit),
  ];
}

function checkPreset(p: CompactPreset): void {
  const int = (v: number, lo: number, hi: number) => Number.isInteger(v) && v >= lo && v <= hi;
  const ok =
    int(p.positionBits, 1, 24) &&
    int(p.rotationBits, 4, 16) &&
    int(p.scaleBits, 1, 23) &&
    int(p.dcStepLog2, -100, 100) &&
    int(p.restStepLog2, -100, 100) &&
    [8, 16].includes(p.opacityBits) &&
    [8, 16].includes(p.materialBits);
  if (!ok) {
    throw new RelightError('bad-option', `compact preset out of range: ${JSON.stringify(p)}`);
  }
}

const align4 = (n: number): number => (n + 3) & ~3;

/** The GLB container (glTF 2.0 §4.4): header, JSON chunk padded with spaces, BIN chunk padded with zeros. */
function glb(json: string, bin: Uint8Array): { bytes: Uint8Array; jsonBytes: number } {
  const text = new TextEncoder().encode(json);
  const jsonLength = align4(text.length);
  const binLength = align4(bin.length);
  const total = 12 + 8 + jsonLength + 8 + binLength;
  const bytes = new Uint8Array(total);
  const view = new DataView(bytes.buffer);
  view.setUint32(0, 0x46546c67, true); // "glTF"
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonLength, true);
  view.setUint32(16, 0x4e4f534a, true); // "JSON"
  bytes.set(text, 20);
  bytes.fill(0x20, 20 + text.length, 20 + jsonLength);
  view.setUint32(20 + jsonLength, binLength, true);
  view.setUint32(24 + jsonLength, 0x004e4942, true); // "BIN\0"
  bytes.set(bin, 28 + jsonLength);
  return { bytes, jsonBytes: 20 + jsonLength };
}

/** The compact file for `cloud`, with the permutation it applied and its byte counts. */
export function encodeCompactGltf(source: SplatCloud, options: CompactWriteOptions): CompactEncoding {
  const preset = typeof options.quality === 'string' ? COMPACT_PRESETS[options.quality] : options.quality;
  if (!preset) {
    const names = COMPACT_QUALITIES.join(', ');
    throw new RelightError('bad-option', `quality must be one of ${names} (got ${String(options.quality)})`);
  }
  checkPreset(preset);
  if (!encoderReady) {
    throw new RelightError(
      'internal',
      'writeCompactGltf: await prepareCompactWriter() first (the meshopt encoder is WebAssembly)',
    );
  }
  if (source.count < 1) throw new RelightError('bad-option', 'the scene has no splats to write');
  const maxDegree = options.maxShDegree ?? source.shDegree;
  if (!(Number.isInteger(maxDegree) && maxDegree >= 0 && maxDegree <= 3)) {
    throw new RelightError('bad-option', `maxShDegree must be an integer from 0 to 3 (got ${String(maxDegree)})`);
  }
  const degree = Math.min(usedShDegree(source), maxDegree);
  const cloud = toGltfFrame(source, options.upAxis ?? 'y');
  const order = compactOrder(cloud);
  const views = [
    positionView(cloud, order, preset),
    rotationView(cloud, order, preset),
    scaleView(cloud, order, preset),
    opacityView(cloud, order, preset),
    ...shViews(cloud, order, preset, degree),
    ...(cloud.kind === 'ref-gaussian' && cloud.material ? materialViews(cloud, order, preset) : []),
  ];

  const binLength = views.reduce((s, v) => s + align4(v.compressed.length), 0);
  const bin = new Uint8Array(binLength);
  const bufferViews: object[] = [];
  const accessors: object[] = [];
  const attributes: Record<string, number> = {};
  const attributeBytes: Record<string, number> = {};
  let binOffset = 0,
    fallbackOffset = 0;
  for (const v of views) {
    bin.set(v.compressed, binOffset);
    const byteLength = v.count * v.stride;
    bufferViews.push({
      buffer: 1,
      byteOffset: fallbackOffset,
      byteLength,
      byteStride: v.stride,
      target: ARRAY_BUFFER,
      extensions: {
        [MESHOPT]: {
          buffer: 0,
          byteOffset: binOffset,
          byteLength: v.compressed.length,
          byteStride: v.stride,
          mode: 'ATTRIBUTES',
          count: v.count,
          ...(v.filter !== 'NONE' ? { filter: v.filter } : {}),
        },
      },
    });
    attributes[v.semantic] = accessors.length;
    accessors.push({ bufferView: bufferViews.length - 1, count: v.count, ...v.accessor });
    const key = /SH_DEGREE_[1-3]_/.test(v.semantic) ? 'SH_REST' : v.semantic;
    attributeBytes[key] = (attributeBytes[key] ?? 0) + v.compressed.length;
    binOffset += align4(v.compressed.length);
    fallbackOffset += byteLength;
  }

  const surfels = cloud.kind !== '3dgs';
  const model = cloud.kind === 'ref-gaussian' ? { model: RELIGHT_MATERIAL_MODEL } : {};
  const relight = surfels ? { surfels: true, ...model } : null;
  const doc = {
    asset: { version: '2.0', generator: 'relight-viewer compact writer' },
    extensionsUsed: [KHR, MESHOPT, ...(relight ? [RELIGHT_MATERIAL_EXTENSION] : [])],
    // The fallback buffer has no data, so a reader without meshopt has nothing to read.
    extensionsRequired: [MESHOPT],
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [{ mesh: 0 }],
    meshes: [
      {
        primitives: [
          {
            mode: 0,
            attributes,
            extensions: {
              [KHR]: {
                kernel: 'ellipse',
                colorSpace: 'srgb_rec709_display',
                projection: 'perspective',
                sortingMethod: 'cameraDistance',
                ...(relight ? { extensions: { [RELIGHT_MATERIAL_EXTENSION]: relight } } : {}),
              },
            },
          },
        ],
      },
    ],
    accessors,
    bufferViews,
    buffers: [{ byteLength: binLength }, { byteLength: fallbackOffset, extensions: { [MESHOPT]: { fallback: true } } }],
  };
  const { bytes, jsonBytes } = glb(JSON.stringify(doc), bin);
  return { bytes, order, shDegree: degree, attributeBytes, jsonBytes };
}

/** `cloud` as a compact .glb (see encodeCompactGltf); `await prepareCompactWriter()` once before the first call. */
export function writeCompactGltf(cloud: SplatCloud, options: CompactWriteOptions): Uint8Array {
  return encodeCompactGltf(cloud, options).bytes;
}
