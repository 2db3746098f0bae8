import { RelightError } from '../errors.ts';
import type { SplatCloud } from './splat-cloud.ts';
import type { PackedSplats, Vec3Tuple } from './packed-splats.ts';
import { POSITION_BITS, RECORD_WORDS, WORD, shRestPerChannel, shWords } from '../format/splat-layout.ts';
import { fromHalf, halfFromFloatBits, halvesFromFloats } from '../util/half.ts';
import { sceneFitProblem, shDegreeThatFits } from '../format/gpu-fit.ts';

export interface PackOptions {
  /** Drop SH bands above this degree, an integer from 0 to 3 (default: keep what the file has). */
  readonly maxShDegree?: number;
  /** The largest buffer one GPU stream may fill: fewer SH bands until they fit; records that cannot fit are refused. */
  readonly maxStreamBytes?: number;
}

/** A degree outside 0–3 fails here with a typed error, not as an SH degree of −1 or NaN in the packed scene. */
export function checkPackOptions(options: PackOptions): void {
  const { maxShDegree, maxStreamBytes } = options;
  if (maxShDegree !== undefined && !(Number.isInteger(maxShDegree) && maxShDegree >= 0 && maxShDegree <= 3)) {
    throw new RelightError('bad-option', `maxShDegree must be an integer from 0 to 3, got ${maxShDegree}`);
  }
  if (maxStreamBytes !== undefined && !(Number.isInteger(maxStreamBytes) && maxStreamBytes >= 4)) {
    throw new RelightError('bad-option', `maxStreamBytes must be an integer of at least 4, got ${maxStreamBytes}`);
  }
}

const SQRT2 = Math.SQRT2;
const ROT_MAX = 1023;

const clamp01 = (x: number): number => (x < 0 ? 0 : x > 1 ? 1 : x);
const unorm16 = (x: number): number => Math.round(clamp01(x) * 65535);
const unorm8 = (x: number): number => Math.round(clamp01(x) * 255);
const f32 = new Float32Array(1);
const u32 = new Uint32Array(f32.buffer);
/** f16 bits of a float32 value, saturating at ±HALF_MAX. */
const half = (x: number): number => {
  f32[0] = x;
  return halfFromFloatBits(u32[0]);
};

/** Highest SH band with any non-zero coefficient; bands of zeros are not worth uploading. */
export function usedShDegree(cloud: SplatCloud): number {
  const rest = cloud.shRest;
  if (!rest) return 0;
  const perSplat = rest.length / cloud.count;
  let highest = 0;
  for (let i = 0; i < cloud.count; i++) {
    const base = i * perSplat;
    for (let k = perSplat / 3 - 1; k >= 0; k--) {
      const j = base + k * 3;
      if (rest[j] !== 0 || rest[j + 1] !== 0 || rest[j + 2] !== 0) {
        const degree = Math.floor(Math.sqrt(k + 1)); // rest index k belongs to band ⌊√(k+1)⌋
        if (degree > highest) highest = degree;
        break;
      }
    }
    if (highest === cloud.shDegree) break;
  }
  return highest;
}

/** Smallest-three quaternion code: 2-bit index of the largest |component|, then three 10-bit components. */
export function packQuaternion(w: number, x: number, y: number, z: number): number {
  // Largest |component| is dropped; q and −q are the same rotation, so flip to make it positive.
  let big = 0,
    m = Math.abs(w);
  if (Math.abs(x) > m) {
    big = 1;
    m = Math.abs(x);
  }
  if (Math.abs(y) > m) {
    big = 2;
    m = Math.abs(y);
  }
  if (Math.abs(z) > m) big = 3;
  const sign = (big === 0 ? w : big === 1 ? x : big === 2 ? y : z) < 0 ? -1 : 1;
  const a = big === 0 ? x : w;
  const b = big <= 1 ? y : x;
  const c = big <= 2 ? z : y;
  return (
    (big |
      (quantizeRotation(sign * a) << 2) |
      (quantizeRotation(sign * b) << 12) |
      (quantizeRotation(sign * c) << 22)) >>>
    0
  );
}

/** A non-largest component, in [−1/√2, 1/√2], to 10 bits. */
function quantizeRotation(v: number): number {
  return Math.round(clamp01((v * SQRT2 + 1) / 2) * ROT_MAX);
}

export function unpackQuaternion(code: number): [number, number, number, number] {
  const big = code & 3;
  const q = [0, 0, 0, 0];
  let shift = 2;
  let sum = 0;
  for (let i = 0; i < 4; i++) {
    if (i === big) continue;
    const v = ((((code >>> shift) & ROT_MAX) / ROT_MAX) * 2 - 1) / SQRT2;
    q[i] = v;
    sum += v * v;
    shift += 10;
  }
  q[big] = Math.sqrt(Math.max(0, 1 - sum));
  return [q[0], q[1], q[2], q[3]];
}

/** The box the fixed-point positions are relative to: the centres' bounds, never of zero size. */
export function quantizationBox(
  positions: Float32Array,
  n: number,
): { min: Vec3Tuple; max: Vec3Tuple; extent: Vec3Tuple } {
  const min: Vec3Tuple = [Infinity, Infinity, Infinity];
  const max: Vec3Tuple = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) {
      const v = positions[i * 3 + a];
      if (v < min[a]) min[a] = v;
      if (v > max[a]) max[a] = v;
    }
  }
  // A flat or single-splat scene still needs a non-zero box to divide by.
  const extent: Vec3Tuple = [0, 1, 2].map((a) =>
    Math.max(max[a] - min[a], 1e-6 * Math.max(1, Math.abs(min[a]))),
  ) as Vec3Tuple;
  return { min, max, extent };
}

/** Writes words 0–1 (the fixed-point position) of the first `n` records. */
export function packPositions(
  positions: Float32Array,
  n: number,
  records: Uint32Array,
  stride: number,
  box: { min: Vec3Tuple; extent: Vec3Tuple },
): void {
  const { min, extent } = box;
  const qMax = POSITION_BITS.map((b) => 2 ** b - 1);
  for (let i = 0; i < n; i++) {
    const o = i * stride;
    const qx = Math.round(((positions[i * 3] - min[0]) / extent[0]) * qMax[0]);
    const qy = Math.round(((positions[i * 3 + 1] - min[1]) / extent[1]) * qMax[1]);
    const qz = Math.round(((positions[i * 3 + 2] - min[2]) / extent[2]) * qMax[2]);
    records[o + WORD.positionLo] = (qx | ((qy & 0x7ff) << 21)) >>> 0;
    records[o + WORD.positionHi] = ((qy >>> 11) | (qz << 10)) >>> 0;
  }
}

/** Writes every word but the position of `cloud`'s splats into records `first`, `first` + 1, … of `records`. */
export function packRecordBodies(cloud: SplatCloud, records: Uint32Array, first: number): void {
  const stride = RECORD_WORDS[cloud.kind];
  const s = cloud.scaleComponents;
  const mat = cloud.material;
  for (let i = 0; i < cloud.count; i++) {
    const o = (first + i) * stride;
    const r = i * 4;
    records[o + WORD.rotation] = packQuaternion(
      cloud.rotations[r],
      cloud.rotations[r + 1],
      cloud.rotations[r + 2],
      cloud.rotations[r + 3],
    );
    records[o + WORD.scale01] = (half(cloud.scales[i * s]) | (half(cloud.scales[i * s + 1]) << 16)) >>> 0;
    records[o + WORD.colorRg] = (half(cloud.colors[i * 3]) | (half(cloud.colors[i * 3 + 1]) << 16)) >>> 0;
    records[o + WORD.colorBOpacity] = (half(cloud.colors[i * 3 + 2]) | (unorm16(cloud.opacities[i]) << 16)) >>> 0;
    if (cloud.kind === '3dgs') records[o + WORD.scale2] = half(cloud.scales[i * 3 + 2]);
    if (mat) {
      records[o + WORD.material] = (unorm16(mat.reflectance[i]) | (unorm16(mat.roughness[i]) << 16)) >>> 0;
      records[o + WORD.albedo] =
        (unorm8(mat.albedo[i * 3]) | (unorm8(mat.albedo[i * 3 + 1]) << 8) | (unorm8(mat.albedo[i * 3 + 2]) << 16)) >>>
        0;
    }
  }
}

/**
 * Writes the SH bands up to `degree` (≥ 1) of `cloud`'s splats into SH rows `first`, `first` + 1, … of `sh`
 * (shWords(degree) words per splat). Halves go through a Uint16Array view: low half first within each word, as
 * WGSL's unpack2x16float reads it, on the little-endian byte order of every WebGPU platform.
 */
export function packShRows(cloud: SplatCloud, degree: number, sh: Uint32Array, first: number): void {
  const rest = cloud.shRest!;
  const words = shWords(degree);
  const bits = new Uint32Array(rest.buffer, rest.byteOffset, rest.length);
  const halves = new Uint16Array(sh.buffer, sh.byteOffset + first * words * 4, cloud.count * words * 2);
  halvesFromFloats(
    bits,
    3 * shRestPerChannel(degree),
    rest.length / Math.max(1, cloud.count),
    halves,
    words * 2,
    cloud.count,
  );
}

/** Packs activated splats into GPU records (layout: splat-layout.ts), in file order. */
export function packSplats(cloud: SplatCloud, options: PackOptions = {}): PackedSplats {
  checkPackOptions(options);
  const n = cloud.count;
  const { positions } = cloud;
  const box = quantizationBox(positions, n);
  const used = usedShDegree(cloud);
  const limit = options.maxStreamBytes;
  if (limit !== undefined) {
    const problem = sceneFitProblem(cloud.kind, n, 0, { maxBufferSize: limit, maxStorageBufferBindingSize: limit });
    if (problem) throw new RelightError('scene-too-large', problem);
  }
  const wanted = Math.min(options.maxShDegree ?? cloud.shDegree, used);
  const degree = limit === undefined ? wanted : shDegreeThatFits(n, wanted, limit);
  const stride = RECORD_WORDS[cloud.kind];
  const records = new Uint32Array(n * stride);
  packPositions(positions, n, records, stride, box);
  packRecordBodies(cloud, records, 0);
  const streams: PackedSplats['streams'] = {
    records: { data: records, stride },
    centers: { data: positions.slice(), stride: 3 },
    sourceIndex: { data: identity(n), stride: 1 },
  };
  if (degree > 0 && cloud.shRest) {
    const sh = new Uint32Array(n * shWords(degree));
    packShRows(cloud, degree, sh, 0);
    streams.shRest = { data: sh, stride: shWords(degree) };
  }
  const packed = packedScene(cloud, n, degree, box, streams);
  return degree < used ? { ...packed, fileShDegree: used } : packed;
}

/** The scene around its streams (counts from `source`), as packSplats and the streaming sink both return it. */
export function packedScene(
  source: Pick<SplatCloud, 'kind' | 'dropped' | 'saturatedLogits'>,
  count: number,
  shDegree: number,
  box: { min: Vec3Tuple; max: Vec3Tuple; extent: Vec3Tuple },
  streams: PackedSplats['streams'],
): PackedSplats {
  return {
    kind: source.kind,
    count,
    shDegree,
    quantization: { min: [...box.min], extent: box.extent },
    bounds: { min: box.min, max: box.max },
    dropped: { ...source.dropped },
    saturatedLogits: source.saturatedLogits,
    streams,
  };
}

/** 0, 1, …, n − 1: the source index of a scene in file order. */
export function identity(n: number): Uint32Array {
  const a = new Uint32Array(n);
  for (let i = 0; i < n; i++) a[i] = i;
  return a;
}

/** One splat decoded back to floats, the way the WGSL decoder reads it. */
export interface DecodedSplat {
  position: Vec3Tuple;
  /** w, x, y, z */
  rotation: [number, number, number, number];
  scale: number[];
  color: Vec3Tuple;
  opacity: number;
  shRest: number[];
  material: null | { reflectance: number; roughness: number; albedo: Vec3Tuple };
}

export function unpackSplat(packed: PackedSplats, i: number): DecodedSplat {
  const { records, shRest } = packed.streams;
  const o = i * records.stride;
  const w = records.data;
  const { min, extent } = packed.quantization;
  const qMax = POSITION_BITS.map((b) => 2 ** b - 1);
  const lo = w[o + WORD.positionLo],
    hi = w[o + WORD.positionHi];
  const qx = lo & 0x1fffff;
  const qy = (lo >>> 21) | ((hi & 0x3ff) << 11);
  const qz = hi >>> 10;
  const h = (word: number, upper: boolean): number => fromHalf(upper ? word >>> 16 : word & 0xffff);
  const scale = [h(w[o + WORD.scale01], false), h(w[o + WORD.scale01], true)];
  if (packed.kind === '3dgs') scale.push(h(w[o + WORD.scale2], false));
  const rest: number[] = [];
  if (shRest) {
    const k3 = 3 * shRestPerChannel(packed.shDegree);
    for (let j = 0; j < k3; j++) rest.push(h(shRest.data[i * shRest.stride + (j >> 1)], (j & 1) === 1));
  }
  return {
    position: [
      min[0] + (qx / qMax[0]) * extent[0],
      min[1] + (qy / qMax[1]) * extent[1],
      min[2] + (qz / qMax[2]) * extent[2],
    ],
    rotation: unpackQuaternion(w[o + WORD.rotation]),
    scale,
    color: [h(w[o + WORD.colorRg], false), h(w[o + WORD.colorRg], true), h(w[o + WORD.colorBOpacity], false)],
    opacity: (w[o + WORD.colorBOpacity] >>> 16) / 65535,
    shRest: rest,
    material:
      packed.kind === 'ref-gaussian'
        ? {
            reflectance: (w[o + WORD.material] & 0xffff) / 65535,
            roughness: (w[o + WORD.material] >>> 16) / 65535,
            albedo: [
              (w[o + WORD.albedo] & 0xff) / 255,
              ((w[o + WORD.albedo] >>> 8) & 0xff) / 255,
              ((w[o + WORD.albedo] >>> 16) & 0xff) / 255,
            ],
          }
        : null,
  };
}

/** Surfel normal: the rotation's local +Z axis (refgaussian.md §1.3). */
export function quaternionNormal(w: number, x: number, y: number, z: number): Vec3Tuple {
  return [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
}
