import type { Vec3Tuple } from './packed-splats.ts';

/** Splats sampled for the core's quantiles: enough for a stable 1 % tail, cheap on a multi-million-splat scene. */
const QUANTILE_SAMPLES = 65536;
/** The core box spans these quantiles of the centres per axis. */
const CORE_QUANTILE = 0.01;

/**
 * The box of a scene's splat centres that a few stray splats cannot blow up: the framing, the snapshot crop and
 * getDimensions() all read it (LoadedScene.bounds). A core box spans the 1st to 99th percentile of the centres on each
 * axis; a centre counts when it lies within the core's largest side of the core on every axis, and the box is the
 * exact min/max of the centres that count. A capture without strays (any cloud whose tails fall off, a uniform box)
 * keeps its full box; floaters far out (training leftovers) are left out. Non-finite centres never count.
 */
export function robustBounds(
  centers: Float32Array,
  count = Math.floor(centers.length / 3),
): {
  min: Vec3Tuple;
  max: Vec3Tuple;
} {
  const stride = Math.max(1, Math.floor(count / QUANTILE_SAMPLES));
  // One axis at a time through one array: the samples are up to 131,071 splats, 1 MB per axis in float64.
  const samples = new Float64Array(Math.ceil(count / stride));
  const lo: number[] = [],
    hi: number[] = [];
  for (let a = 0; a < 3; a++) {
    let m = 0;
    for (let i = 0; i < count; i += stride) {
      const x = centers[i * 3],
        y = centers[i * 3 + 1],
        z = centers[i * 3 + 2];
      // x − x is NaN for ±Infinity and NaN: one test for all three coordinates being finite.
      if (Number.isNaN(x - x + (y - y) + (z - z))) continue;
      samples[m++] = a === 0 ? x : a === 1 ? y : z;
    }
    if (m === 0) return { min: [0, 0, 0], max: [0, 0, 0] };
    const s = samples.subarray(0, m).sort();
    lo.push(s[Math.floor(CORE_QUANTILE * (m - 1))]);
    hi.push(s[Math.ceil((1 - CORE_QUANTILE) * (m - 1))]);
  }
  // One margin for all axes, so a thin part (a flat base, a handle) of a larger object is never cut off its box.
  const margin = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const x0 = lo[0] - margin,
    x1 = hi[0] + margin,
    y0 = lo[1] - margin,
    y1 = hi[1] + margin,
    z0 = lo[2] - margin,
    z1 = hi[2] + margin;
  let minX = Infinity,
    minY = Infinity,
    minZ = Infinity,
    maxX = -Infinity,
    maxY = -Infinity,
    maxZ = -Infinity;
  for (let i = 0; i < count; i++) {
    const x = centers[i * 3],
      y = centers[i * 3 + 1],
      z = centers[i * 3 + 2];
    // NaN fails every comparison, so `!(inside)` also leaves non-finite centres out.
    if (!(x >= x0 && x <= x1 && y >= y0 && y <= y1 && z >= z0 && z <= z1)) continue;
    if (x < minX) minX = x;
    if (x > maxX) maxX = x;
    if (y < minY) minY = y;
    if (y > maxY) maxY = y;
    if (z < minZ) minZ = z;
    if (z > maxZ) maxZ = z;
  }
  const min: Vec3Tuple = [minX, minY, minZ];
  const max: Vec3Tuple = [maxX, maxY, maxZ];
  return { min, max };
}
