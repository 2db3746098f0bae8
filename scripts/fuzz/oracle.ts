import type { SourceDecodeResult } from '../../src/loader/formats/read-source.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';

/**
 * What a decoded result must satisfy for the fuzzer to accept it. A violation is a failure as much as an untyped
 * exception: it is garbage the renderer would be given.
 */

/** How far from 1 a decoded quaternion's length may be: float32 rounding of a normalised vector is ~1e-7. */
export const QUATERNION_TOLERANCE = 1e-5;

const allFinite = (a: Float32Array): number => {
  for (let i = 0; i < a.length; i++) if (!Number.isFinite(a[i])) return i;
  return -1;
};
const allInUnit = (a: Float32Array): number => {
  for (let i = 0; i < a.length; i++) if (!(a[i] >= 0 && a[i] <= 1)) return i;
  return -1;
};

/** The bytes of a decoded scene's arrays: what the memory bound is measured against. */
export function cloudBytes(cloud: SplatCloud): number {
  const m = cloud.material;
  return (
    cloud.positions.byteLength +
    cloud.scales.byteLength +
    cloud.rotations.byteLength +
    cloud.opacities.byteLength +
    cloud.colors.byteLength +
    (cloud.shRest?.byteLength ?? 0) +
    (m ? m.reflectance.byteLength + m.roughness.byteLength + m.albedo.byteLength : 0)
  );
}

/** The first invariant a decoded scene breaks, or null. */
export function checkScene(result: SourceDecodeResult<SplatCloud>, maxSplats: number): string | null {
  const c = result.cloud;
  const n = c.count;
  if (!(Number.isInteger(n) && n >= 1)) return `scene has ${n} splats (a reader must refuse an empty scene)`;
  if (n > maxSplats) return `scene has ${n} splats, over maxSplats ${maxSplats}`;
  // Every declared splat is either kept or counted as dropped (non-finite, zero quaternion): none go missing.
  const accounted = n + c.dropped.nan + c.dropped.zeroQuaternion;
  if (!(Number.isInteger(result.declaredCount) && result.declaredCount === accounted))
    return `scene keeps ${n} and drops ${accounted - n} of ${result.declaredCount} splats declared`;
  if (!(Number.isInteger(c.shDegree) && c.shDegree >= 0 && c.shDegree <= 3)) return `SH degree ${c.shDegree}`;
  const rest = ((c.shDegree + 1) ** 2 - 1) * 3;
  const lengths: [string, Float32Array | null, number][] = [
    ['positions', c.positions, 3 * n],
    ['scales', c.scales, c.scaleComponents * n],
    ['rotations', c.rotations, 4 * n],
    ['opacities', c.opacities, n],
    ['colors', c.colors, 3 * n],
    ['shRest', c.shRest, rest * n],
  ];
  if (c.material)
    lengths.push(
      ['reflectance', c.material.reflectance, n],
      ['roughness', c.material.roughness, n],
      ['albedo', c.material.albedo, 3 * n],
    );
  for (const [name, a, expected] of lengths) {
    if (a === null) {
      if (expected !== 0) return `${name} is missing for SH degree ${c.shDegree}`;
      continue;
    }
    if (a.length !== expected) return `${name} has ${a.length} values, ${expected} expected for ${n} splats`;
    const bad = allFinite(a);
    if (bad >= 0) return `${name}[${bad}] = ${a[bad]} is not finite`;
  }
  // Zero is allowed: a log-scale below float32's range underflows to it, a degenerate but harmless splat.
  for (let i = 0; i < c.scales.length; i++) if (!(c.scales[i] >= 0)) return `scales[${i}] = ${c.scales[i]} is negative`;
  const bad = allInUnit(c.opacities);
  if (bad >= 0) return `opacities[${bad}] = ${c.opacities[bad]} is outside [0, 1]`;
  if (c.material) {
    for (const [name, a] of Object.entries(c.material)) {
      const i = allInUnit(a as Float32Array);
      if (i >= 0) return `material ${name}[${i}] = ${(a as Float32Array)[i]} is outside [0, 1]`;
    }
  }
  const q = c.rotations;
  for (let i = 0; i < n; i++) {
    const len = Math.hypot(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
    if (!(Math.abs(len - 1) <= QUATERNION_TOLERANCE)) return `rotation ${i} has length ${len}`;
  }
  return null;
}

/** The first invariant a decoded environment breaks, or null. Its values may be NaN or negative by contract (the
 * upload sanitises them, src/ibl/rgbe/rgbe-sanitize.ts); its shape must match what it says. */
export function checkImage(image: HdrImage, maxPixels: number): string | null {
  const { width, height, data } = image;
  if (!(Number.isInteger(width) && Number.isInteger(height) && width >= 1 && height >= 1))
    return `image is ${width} × ${height}`;
  if (width * height > maxPixels) return `image is ${width} × ${height}, over maxPixels ${maxPixels}`;
  if (!(data instanceof Float32Array)) return 'image data is not a Float32Array';
  if (data.length !== width * height * 3) return `image has ${data.length} values for ${width} × ${height} RGB`;
  return null;
}
