/**
 * Per-splat view-dependent colour (refgaussian.md §2.1, §6): the 3DGS SH evaluation in world space with
 * dir = normalize(p − campos), result max(SH + 0.5, 0), no upper clamp.
 *
 * SplatCloud.colors already holds 0.5 + C0·f_dc, so base = max(colors + Σ_{l≥1} Y_lm(dir)·f_lm, 0).
 * SplatCloud.shRest is per splat coefficient-major RGB triplets: value (k, c) at 3k + c, k = 0 is the
 * first degree-1 coefficient (SH index 1).
 */
import type { Vec3 } from './types.ts';

export const SH_C1 = 0.4886025119029199;
export const SH_C2 = [
  1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396,
] as const;
export const SH_C3 = [
  -0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154, -0.4570457994644658,
  1.445305721320277, -0.5900435899266435,
] as const;

/** Number of higher-order coefficients per channel for a degree: (d + 1)² − 1. */
export const shRestPerChannel = (degree: number): number => (degree + 1) * (degree + 1) - 1;

/**
 * Basis values Y_k(dir) for SH indices 1 .. (degree+1)²−1 (3DGS sign conventions), written to `out` from 0.
 * `dir` must be unit length.
 */
export function shBasis(dir: Vec3, degree: number, out: Float64Array): void {
  const [x, y, z] = dir;
  if (degree < 1) return;
  out[0] = -SH_C1 * y;
  out[1] = SH_C1 * z;
  out[2] = -SH_C1 * x;
  if (degree < 2) return;
  const xx = x * x,
    yy = y * y,
    zz = z * z;
  const xy = x * y,
    yz = y * z,
    xz = x * z;
  out[3] = SH_C2[0] * xy;
  out[4] = SH_C2[1] * yz;
  out[5] = SH_C2[2] * (2 * zz - xx - yy);
  out[6] = SH_C2[3] * xz;
  out[7] = SH_C2[4] * (xx - yy);
  if (degree < 3) return;
  out[8] = SH_C3[0] * y * (3 * xx - yy);
  out[9] = SH_C3[1] * xy * z;
  out[10] = SH_C3[2] * y * (4 * zz - xx - yy);
  out[11] = SH_C3[3] * z * (2 * zz - 3 * xx - 3 * yy);
  out[12] = SH_C3[4] * x * (4 * zz - xx - yy);
  out[13] = SH_C3[5] * z * (xx - yy);
  out[14] = SH_C3[6] * x * (xx - 3 * yy);
}

/**
 * base = max(colors + Σ_k Y_k(dir)·rest[k][c], 0) for splat `i`.
 * `rest` is the scene's shRest with `restStride` floats per splat (3·shRestPerChannel(sceneDegree));
 * `degree` ≤ the scene's degree selects how many bands are used.
 */
export function baseColor(
  colors: Float32Array,
  rest: Float32Array | null,
  restStride: number,
  i: number,
  dir: Vec3,
  degree: number,
  basis: Float64Array,
): [number, number, number] {
  const out: [number, number, number] = [colors[3 * i], colors[3 * i + 1], colors[3 * i + 2]];
  if (rest && degree > 0) {
    shBasis(dir, degree, basis);
    const k = shRestPerChannel(degree);
    const o = i * restStride;
    for (let j = 0; j < k; j++) {
      const y = basis[j];
      out[0] += y * rest[o + 3 * j];
      out[1] += y * rest[o + 3 * j + 1];
      out[2] += y * rest[o + 3 * j + 2];
    }
  }
  for (let c = 0; c < 3; c++) out[c] = Math.max(out[c], 0);
  return out;
}
