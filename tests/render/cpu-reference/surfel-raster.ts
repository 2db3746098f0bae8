/**
 * Per-pixel 2DGS ray–splat intersection and front-to-back blending (refgaussian.md §2.2), float64.
 *
 * For the pixel centre (x, y) (continuous coordinates, see camera-frame.ts) and a splat with homography rows
 * Tu, Tv, Tw: the planes k = x·Tw − Tu and l = y·Tw − Tv both contain the pixel ray, so the hit (u, v, 1) ∝ k × l;
 * s = (u, v) is in units of σ and rho3d = |s|². The low-pass term is rho2d = 2·|point_image − pix|²,
 * rho = min(rho3d, rho2d). The depth of the hit is s·Tw.xy + Tw.z (the camera z of the plane point), or Tw.z
 * (the centre's depth) when the low-pass term wins.
 *
 * Blending is the reference's front-to-back loop over splats sorted by the centre's view depth:
 *   alpha = min(0.99, opacity·exp(−rho/2)), skipped if < 1/255;
 *   if T·(1 − alpha) < 1e-4 the pixel stops and that splat is NOT added (earlyOut);
 *   w = alpha·T; C += w·base, F += w·feature, N += w·n_world, D += w·depth; T ·= (1 − alpha).
 * The GPU composites back-to-front ("over" with the same sort), which equals this loop without the early-out;
 * it cannot replicate the early-out, hence the `earlyOut` switch.
 */
import type { PreparedSplat } from './surfel-setup.ts';
import { FILTER_INV_SQUARE } from './surfel-setup.ts';

export const ALPHA_MAX = 0.99;
export const ALPHA_MIN = 1 / 255;
export const T_MIN = 1e-4;

/** Premultiplied, unnormalised sums per pixel. */
export interface GBuffer {
  readonly width: number;
  readonly height: number;
  /** Σ w·base (3 per pixel). */
  readonly color: Float64Array;
  /** Σ w·[refl, rough, albedo r, g, b] (5 per pixel). */
  readonly feature: Float64Array;
  /** Σ w·n_world (3 per pixel). */
  readonly normal: Float64Array;
  /** Σ w·depth (1 per pixel). */
  readonly depth: Float64Array;
  /** 1 − T (1 per pixel). */
  readonly alpha: Float64Array;
  blended: number;
  earlyOutPixels: number;
}

export interface RasterOptions {
  readonly near: number;
  readonly earlyOut: boolean;
}

/** `splats` must be sorted front to back. */
export function rasterizeSurfels(
  splats: readonly PreparedSplat[],
  width: number,
  height: number,
  options: RasterOptions,
): GBuffer {
  const n = width * height;
  const g: GBuffer = {
    width,
    height,
    color: new Float64Array(3 * n),
    feature: new Float64Array(5 * n),
    normal: new Float64Array(3 * n),
    depth: new Float64Array(n),
    alpha: new Float64Array(n),
    blended: 0,
    earlyOutPixels: 0,
  };
  // Per-pixel lists of splats, in depth order (splats are visited sorted, so each list stays sorted).
  const lists: number[][] = Array.from({ length: n }, () => []);
  splats.forEach((s, j) => {
    for (let row = s.row0; row <= s.row1; row++) {
      for (let col = s.col0; col <= s.col1; col++) lists[row * width + col].push(j);
    }
  });
  for (let row = 0; row < height; row++) {
    const y = row + 0.5;
    for (let col = 0; col < width; col++) {
      const x = col + 0.5;
      const pix = row * width + col;
      let T = 1;
      for (const j of lists[pix]) {
        const s = splats[j];
        const { tu, tv, tw } = s;
        const k0 = x * tw[0] - tu[0],
          k1 = x * tw[1] - tu[1],
          k2 = x * tw[2] - tu[2];
        const l0 = y * tw[0] - tv[0],
          l1 = y * tw[1] - tv[1],
          l2 = y * tw[2] - tv[2];
        const p0 = k1 * l2 - k2 * l1;
        const p1 = k2 * l0 - k0 * l2;
        const p2 = k0 * l1 - k1 * l0;
        if (p2 === 0) continue;
        const su = p0 / p2;
        const sv = p1 / p2;
        const rho3d = su * su + sv * sv;
        const dx = s.px - x;
        const dy = s.py - y;
        const rho2d = FILTER_INV_SQUARE * (dx * dx + dy * dy);
        const rho = Math.min(rho3d, rho2d);
        const depth = rho3d <= rho2d ? su * tw[0] + sv * tw[1] + tw[2] : tw[2];
        if (depth < options.near) continue;
        const alpha = Math.min(ALPHA_MAX, s.opacity * Math.exp(-0.5 * rho));
        if (alpha < ALPHA_MIN) continue;
        const testT = T * (1 - alpha);
        if (options.earlyOut && testT < T_MIN) {
          g.earlyOutPixels++;
          break;
        }
        const w = alpha * T;
        for (let c = 0; c < 3; c++) {
          g.color[3 * pix + c] += w * s.base[c];
          g.normal[3 * pix + c] += w * s.normal[c];
        }
        for (let c = 0; c < 5; c++) g.feature[5 * pix + c] += w * s.feature[c];
        g.depth[pix] += w * depth;
        g.blended++;
        T = testT;
      }
      g.alpha[pix] = 1 - T;
    }
  }
  return g;
}
