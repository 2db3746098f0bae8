import type { Vec3 } from './cube-faces.ts';

/**
 * Ref-Gaussian's equirect (lat-long) convention, float64 (light_utils.py `latlong_to_cubemap`, gaussian_model.py
 * `get_env_direction1`; refgaussian.md §3). Used by the precompute, the skybox and the tests; the WGSL twin is
 * shaders/common/equirect.wgsl.
 *
 *   u = atan2(d.x, −d.z)/(2π) + 0.5,  v = acos(d.y)/π
 *
 * Row 0 (v = 0) is +Y; the centre column (u = 0.5) is −Z; u = 0.75 is +X, u = 0.25 is −X; u = 0 ≡ 1 is +Z.
 */
export function equirectUv(d: Vec3): [u: number, v: number] {
  // acos(d.y) as atan2(|d.xz|, d.y): equal for unit d, accurate at the poles, and d need not be unit.
  return [Math.atan2(d[0], -d[2]) / (2 * Math.PI) + 0.5, Math.atan2(Math.hypot(d[0], d[2]), d[1]) / Math.PI];
}

/** Inverse of `equirectUv`: θ = πv (from +Y), φ = π(2u − 1); d = (sinθ sinφ, cosθ, −sinθ cosφ). */
export function equirectDirection(u: number, v: number): Vec3 {
  const theta = Math.PI * v;
  const phi = Math.PI * (2 * u - 1);
  const s = Math.sin(theta);
  return [s * Math.sin(phi), Math.cos(theta), -s * Math.cos(phi)];
}

/** Direction through the centre of pixel (row, col) of a width×height equirect image (row 0 = top). */
export function equirectPixelDirection(row: number, col: number, width: number, height: number): Vec3 {
  return equirectDirection((col + 0.5) / width, (row + 0.5) / height);
}

/** The pixel (row, col) whose area contains direction d (u and v wrapped/clamped into the image). */
export function equirectPixelOf(d: Vec3, width: number, height: number): { row: number; col: number } {
  const [u, v] = equirectUv(d);
  const col = ((Math.floor(u * width) % width) + width) % width;
  const row = Math.min(height - 1, Math.max(0, Math.floor(v * height)));
  return { row, col };
}
