import type { HdrImage } from './rgbe-image.ts';
import type { Vec3 } from './cube-faces.ts';
import { equirectUv } from './equirect.ts';

/**
 * Float64 reference of the split-sum prefiltered radiance: what every specular mip approximates.
 *
 *   L̃(R, r) = ∫ L(l) · D(h) · max(n·l, 0) dl  /  ∫ D(h) · max(n·l, 0) dl,    n = v = R, h = normalize(n + l)
 *
 * with D = GGX, α = r² (so α² = r⁴). This is the kernel of Karis' NdotL-weighted importance sampling and of
 * Ref-Gaussian's brute-force cone filter in expectation. No random sampling: a deterministic product quadrature
 * in the half vector, θh at the midpoints of equal-probability strata of the GGX distribution of h (pdf D·n·h)
 * and φ uniform, so the narrow core of a glossy lobe and its long tail both get their share of the points.
 * With that pdf, l = reflect(−n, h) has pdf D/4, so the estimator is Σ L(l)·(n·l) / Σ (n·l). The source is read
 * with bilinear reconstruction (u wraps; v clamps at the poles, or wraps as nvdiffrast's 'wrap' does).
 */
export interface PrefilterReferenceOptions {
  /** Quadrature steps in θ (from R) and φ (about R). */
  readonly thetaSteps?: number;
  readonly phiSteps?: number;
  /** How v outside [0, 1] is read: 'clamp' (studio) or 'wrap' (Ref-Gaussian's EnvLight). */
  readonly vBoundary?: 'clamp' | 'wrap';
}

/** Bilinear read of the equirect at direction d (texel centres at (i + 0.5)/size). */
export function sampleEquirectBilinear(image: HdrImage, d: Vec3, vBoundary: 'clamp' | 'wrap' = 'clamp'): [number, number, number] {
  const { width: w, height: h, data } = image;
  const [u, v] = equirectUv(d);
  const x = u * w - 0.5, y = v * h - 0.5;
  const x0 = Math.floor(x), y0 = Math.floor(y);
  const fx = x - x0, fy = y - y0;
  const col = (c: number) => ((c % w) + w) % w;
  const row = (r: number) => (vBoundary === 'wrap' ? ((r % h) + h) % h : Math.min(h - 1, Math.max(0, r)));
  const out: [number, number, number] = [0, 0, 0];
  const taps: [number, number, number][] = [[x0, y0, (1 - fx) * (1 - fy)], [x0 + 1, y0, fx * (1 - fy)], [x0, y0 + 1, (1 - fx) * fy], [x0 + 1, y0 + 1, fx * fy]];
  for (const [c, r, wt] of taps) {
    const o = (row(r) * w + col(c)) * 3;
    out[0] += wt * data[o];
    out[1] += wt * data[o + 1];
    out[2] += wt * data[o + 2];
  }
  return out;
}

/** L̃(R, roughness) in float64. Roughness 0 is the mirror: the bilinear source value along R. */
export function prefilteredRadiance(image: HdrImage, direction: Vec3, roughness: number, options: PrefilterReferenceOptions = {}): [number, number, number] {
  const vb = options.vBoundary ?? 'clamp';
  const len = Math.hypot(direction[0], direction[1], direction[2]);
  const n: Vec3 = [direction[0] / len, direction[1] / len, direction[2] / len];
  if (roughness <= 0) return sampleEquirectBilinear(image, n, vb);
  const alphaSq = roughness ** 4;
  // Orthonormal frame (t, b, n).
  const up: Vec3 = Math.abs(n[1]) < 0.999 ? [0, 1, 0] : [1, 0, 0];
  const t0: Vec3 = [up[1] * n[2] - up[2] * n[1], up[2] * n[0] - up[0] * n[2], up[0] * n[1] - up[1] * n[0]];
  const tl = Math.hypot(...t0);
  const t: Vec3 = [t0[0] / tl, t0[1] / tl, t0[2] / tl];
  const b: Vec3 = [n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]];
  const nt = options.thetaSteps ?? 256, np = options.phiSteps ?? 512;
  let sr = 0, sg = 0, sb = 0, sw = 0;
  for (let i = 0; i < nt; i++) {
    const xi = (i + 0.5) / nt;
    // Inverse CDF of the GGX half-vector distribution; (α²−1) written as-is, fine in float64.
    const cosH = Math.sqrt((1 - xi) / (1 + (alphaSq - 1) * xi));
    const sinH = Math.sqrt(Math.max(0, 1 - cosH * cosH));
    const nol = 2 * cosH * cosH - 1;
    if (nol <= 0) continue;
    for (let j = 0; j < np; j++) {
      const phi = ((j + 0.5) / np) * 2 * Math.PI;
      const hx = Math.cos(phi) * sinH, hy = Math.sin(phi) * sinH;
      const h: Vec3 = [t[0] * hx + b[0] * hy + n[0] * cosH, t[1] * hx + b[1] * hy + n[1] * cosH, t[2] * hx + b[2] * hy + n[2] * cosH];
      const l: Vec3 = [2 * cosH * h[0] - n[0], 2 * cosH * h[1] - n[1], 2 * cosH * h[2] - n[2]];
      const c = sampleEquirectBilinear(image, l, vb);
      sr += nol * c[0];
      sg += nol * c[1];
      sb += nol * c[2];
      sw += nol;
    }
  }
  return [sr / sw, sg / sw, sb / sw];
}
