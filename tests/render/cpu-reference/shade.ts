/**
 * Deferred per-pixel shading of `render_surfel` (refgaussian.md §2.3, §2.5), float64. All *_p values are the
 * premultiplied sums of the G-buffer, used as-is:
 *
 *   normal_map = N_world / max(alpha, 1e-6)            (not renormalised)
 *   w_o        = −normalize(pixel ray)
 *   NdotV      = dot(w_o, normal_map)
 *   R          = normalize(2·normal_map·NdotV − w_o)   (safe_normalize: / sqrt(max(|·|², 1e-20)))
 *   fg         = lut(clamp(NdotV, 0, 1), clamp(rough_p, 0, 1))
 *   light      = light(R, rough_p)
 *   spec_w     = (0.04·(1 − refl_p) + albedo_p·refl_p)·fg.A + fg.B
 *   final      = (1 − refl_p)·base_p + light·alpha·spec_w + bg·(1 − alpha), clamped to [0, 1]
 *
 * Without a material (kind '2dgs'): final = base_p + bg·(1 − alpha), clamped; no IBL.
 */
import { type ColmapCamera, pixelRayWorld } from './camera-frame.ts';
import type { GBuffer } from './surfel-raster.ts';
import type { CpuLighting } from './types.ts';

export interface ShadeOutput {
  readonly shaded: Float64Array;
  readonly normal: Float64Array;
  readonly envAtR: Float64Array;
  readonly specular: Float64Array;
  readonly reflDir: Float64Array;
  readonly nDotV: Float64Array;
}

const clamp01 = (v: number): number => Math.min(1, Math.max(0, v));

export function shadePixels(
  g: GBuffer,
  cam: ColmapCamera,
  lighting: CpuLighting,
  hasMaterial: boolean,
  rayOffset: number,
): ShadeOutput {
  const n = g.width * g.height;
  const out: ShadeOutput = {
    shaded: new Float64Array(3 * n),
    normal: new Float64Array(3 * n),
    envAtR: new Float64Array(3 * n),
    specular: new Float64Array(3 * n),
    reflDir: new Float64Array(3 * n),
    nDotV: new Float64Array(n),
  };
  const bg = lighting.background;
  for (let row = 0; row < g.height; row++) {
    for (let col = 0; col < g.width; col++) {
      const pix = row * g.width + col;
      const alpha = g.alpha[pix];
      const inv = 1 / Math.max(alpha, 1e-6);
      const nm = [g.normal[3 * pix] * inv, g.normal[3 * pix + 1] * inv, g.normal[3 * pix + 2] * inv];
      const ray = pixelRayWorld(cam, col, row, rayOffset);
      const wo = [-ray[0], -ray[1], -ray[2]];
      const nDotV = wo[0] * nm[0] + wo[1] * nm[1] + wo[2] * nm[2];
      const r = [2 * nm[0] * nDotV - wo[0], 2 * nm[1] * nDotV - wo[1], 2 * nm[2] * nDotV - wo[2]];
      const rInv = 1 / Math.sqrt(Math.max(r[0] * r[0] + r[1] * r[1] + r[2] * r[2], 1e-20));
      const refl: [number, number, number] = [r[0] * rInv, r[1] * rInv, r[2] * rInv];
      for (let c = 0; c < 3; c++) {
        out.normal[3 * pix + c] = nm[c];
        out.reflDir[3 * pix + c] = refl[c];
      }
      out.nDotV[pix] = nDotV;
      const f = 5 * pix;
      const reflP = g.feature[f];
      const roughP = g.feature[f + 1];
      if (!hasMaterial) {
        for (let c = 0; c < 3; c++) out.shaded[3 * pix + c] = clamp01(g.color[3 * pix + c] + bg[c] * (1 - alpha));
        continue;
      }
      const [fgA, fgB] = lighting.lut(clamp01(nDotV), clamp01(roughP));
      const light = lighting.light(refl, roughP);
      for (let c = 0; c < 3; c++) {
        const albedoP = g.feature[f + 2 + c];
        const specW = (0.04 * (1 - reflP) + albedoP * reflP) * fgA + fgB;
        const specular = light[c] * alpha * specW;
        out.envAtR[3 * pix + c] = light[c];
        out.specular[3 * pix + c] = specular;
        out.shaded[3 * pix + c] = clamp01((1 - reflP) * g.color[3 * pix + c] + specular + bg[c] * (1 - alpha));
      }
    }
  }
  return out;
}
