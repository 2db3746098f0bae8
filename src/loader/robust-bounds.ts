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
  const finite = (i: number) =>
    Number.isFinite(centers[i * 3]) && Number.isFinite(centers[i * 3 + 1]) && Number.isFinite(centers[i * 3 + 2]);
  const stride = Math.max(1, Math.floor(count / QUANTILE_SAMPLES));
  const samples: number[][] = [[], [], []];
  for (let i = 0; i < count; i += stride) {
    if (!finite(i)) continue;
    for (let a = 0; a < 3; a++) samples[a].push(centers[i * 3 + a]);
  }
  const m = samples[0].length;
  if (m === 0) return { min: [0, 0, 0], max: [0, 0, 0] };
  const lo: number[] = [],
    hi: number[] = [];
  for (let a = 0; a < 3; a++) {
    const s = Float64Array.from(samples[a]).sort();
    lo.push(s[Math.floor(CORE_QUANTILE * (m - 1))]);
    hi.push(s[Math.ceil((1 - CORE_QUANTILE) * (m - 1))]);
  }
  // One margin for all axes, so a thin part (a flat base, a handle) of a larger object is never cut off its box.
  const margin = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const min: Vec3Tuple = [Infinity, Infinity, Infinity];
  const max: Vec3Tuple = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < count; i++) {
    if (!finite(i)) continue;
    const x = centers[i * 3],
      y = centers[i * 3 + 1],
      z = centers[i * 3 + 2];
    if (x < lo[0] - margin || x > hi[0] + margin) continue;
    if (y < lo[1] - margin || y > hi[1] + margin) continue;
    if (z < lo[2] - margin || z > hi[2] + margin) continue;
    if (x < min[0]) min[0] = x;
    if (x > max[0]) max[0] = x;
    if (y < min[1]) min[1] = y;
    if (y > max[1]) max[1] = y;
    if (z < min[2]) min[2] = z;
    if (z > max[2]) max[2] = z;
  }
  return { min, max };
}
