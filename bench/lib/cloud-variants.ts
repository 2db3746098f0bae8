// Storage variants of a splat cloud for the packing bench: each returns the cloud as a renderer would see it after
// that storage, decoded back to floats. `ours` is the GPU record exactly as the WGSL decoder reads it; the others
// are common cheaper encodings, applied to the float32 values, to show where the default sits on the curve.
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { packSplats, unpackSplat } from '../../src/loader/splat-packing.ts';
import { fromHalf, halfFromFloatBits } from '../../src/util/half.ts';
import { bytesPerSplat } from '../../src/format/splat-layout.ts';

export interface CloudVariant {
  readonly name: string;
  /** GPU bytes per splat of the encoding (record + SH stream). */
  readonly bytesPerSplat: number;
  readonly decode: (cloud: SplatCloud) => SplatCloud;
}

const f32 = new Float32Array(1);
const u32 = new Uint32Array(f32.buffer);
const toHalf = (x: number): number => {
  f32[0] = x;
  return fromHalf(halfFromFloatBits(u32[0]));
};

/** Uniform quantisation of `values` to `bits` over their own range per component (stride `k`). */
function quantise(values: Float32Array, k: number, bits: number): Float32Array {
  const out = new Float32Array(values.length),
    levels = 2 ** bits - 1;
  for (let c = 0; c < k; c++) {
    let lo = Infinity,
      hi = -Infinity;
    for (let i = c; i < values.length; i += k) {
      lo = Math.min(lo, values[i]);
      hi = Math.max(hi, values[i]);
    }
    const span = hi - lo || 1;
    for (let i = c; i < values.length; i += k)
      out[i] = lo + (Math.round(((values[i] - lo) / span) * levels) / levels) * span;
  }
  return out;
}

/** The cloud decoded from our packed GPU record, splat by splat. */
export function decodeOurs(cloud: SplatCloud): SplatCloud {
  const packed = packSplats(cloud);
  const n = cloud.count,
    s = cloud.scaleComponents;
  const positions = new Float32Array(3 * n),
    scales = new Float32Array(s * n),
    rotations = new Float32Array(4 * n);
  const opacities = new Float32Array(n),
    colors = new Float32Array(3 * n);
  const per = cloud.shRest ? cloud.shRest.length / n : 0;
  const shRest = cloud.shRest ? new Float32Array(cloud.shRest.length) : null;
  const material = cloud.material
    ? { reflectance: new Float32Array(n), roughness: new Float32Array(n), albedo: new Float32Array(3 * n) }
    : null;
  for (let i = 0; i < n; i++) {
    // Packing keeps the loader's order (the Morton reorder is a separate step), so index i is splat i.
    const d = unpackSplat(packed, i);
    positions.set(d.position, 3 * i);
    scales.set(d.scale, s * i);
    rotations.set(d.rotation, 4 * i);
    opacities[i] = d.opacity;
    colors.set(d.color, 3 * i);
    if (shRest) for (let j = 0; j < per; j++) shRest[per * i + j] = d.shRest[j] ?? 0;
    if (material && d.material) {
      material.reflectance[i] = d.material.reflectance;
      material.roughness[i] = d.material.roughness;
      material.albedo.set(d.material.albedo, 3 * i);
    }
  }
  return { ...cloud, positions, scales, rotations, opacities, colors, shRest, material };
}

export function cloudVariants(cloud: SplatCloud): CloudVariant[] {
  const ours = bytesPerSplat(cloud.kind, cloud.shDegree);
  const shFloats = cloud.shRest ? cloud.shRest.length / cloud.count : 0;
  const floats = 3 + cloud.scaleComponents + 4 + 1 + 3 + shFloats + (cloud.material ? 5 : 0);
  return [
    { name: 'ours: the GPU record', bytesPerSplat: ours, decode: decodeOurs },
    {
      // Ours, with colour and SH stored as 8-bit over their range (what 8-bit compressed formats do).
      name: 'ours + 8-bit colour and SH',
      bytesPerSplat: ours - 3 - Math.ceil(shFloats / 2) * 4 + shFloats,
      decode: (c) => {
        const d = decodeOurs(c);
        return { ...d, colors: quantise(c.colors, 3, 8), shRest: c.shRest ? quantise(c.shRest, 1, 8) : null };
      },
    },
    {
      // Ours, with f16 world positions instead of fixed point in the bounds (what half-precision viewers store).
      name: 'ours + f16 positions',
      bytesPerSplat: ours - 2,
      decode: (c) => ({ ...decodeOurs(c), positions: c.positions.map(toHalf) }),
    },
    {
      // Ours, with 11/11/10-bit positions in the bounds (a 32-bit centre).
      name: 'ours + 11/11/10-bit positions',
      bytesPerSplat: ours - 4,
      decode: (c) => {
        const d = decodeOurs(c);
        const p = new Float32Array(c.positions);
        const q = [quantise(p, 3, 11), quantise(p, 3, 10)];
        for (let i = 0; i < p.length; i++) p[i] = q[i % 3 === 2 ? 1 : 0][i];
        return { ...d, positions: p };
      },
    },
    { name: 'float32 (every attribute)', bytesPerSplat: 4 * floats, decode: (c) => c },
  ];
}
