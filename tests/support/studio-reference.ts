// Float64 reference of the studio shading formula (shaders/render/shade-studio.wgsl's header), written from the
// formulas themselves and not from the GPU code or src/: the continuous split-sum GGX integral of the environment
// (α = r², n = v = R, over the bilinearly interpolated equirect, by GGX importance sampling), the exact sRGB EOTF
// on the un-premultiplied base and albedo, the LUT's (A, B), exposure, Khronos PBR Neutral or Narkowicz's ACES fit,
// and the sRGB OETF, composited over a solid background.
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';

export type V3 = readonly [number, number, number];

/** Bilinear read of an equirect (u = atan2(x, −z)/2π + ½, v = acos(y)/π; u wraps, v clamps; texel centres at +½). */
export function equirectBilinear(image: HdrImage, d: V3): [number, number, number] {
  const { width: w, height: h, data } = image;
  const len = Math.hypot(d[0], d[1], d[2]);
  const u = Math.atan2(d[0], -d[2]) / (2 * Math.PI) + 0.5;
  const v = Math.acos(Math.min(1, Math.max(-1, d[1] / len))) / Math.PI;
  const x = u * w - 0.5,
    y = v * h - 0.5;
  const x0 = Math.floor(x),
    y0 = Math.floor(y);
  const fx = x - x0,
    fy = y - y0;
  const out: [number, number, number] = [0, 0, 0];
  for (const [dx, dy, wt] of [
    [0, 0, (1 - fx) * (1 - fy)],
    [1, 0, fx * (1 - fy)],
    [0, 1, (1 - fx) * fy],
    [1, 1, fx * fy],
  ] as const) {
    const c = (((x0 + dx) % w) + w) % w;
    const r = Math.min(h - 1, Math.max(0, y0 + dy));
    for (let k = 0; k < 3; k++) out[k] += wt * data[3 * (r * w + c) + k];
  }
  return out;
}

/** Van der Corput radical inverse in base 2. */
function vanDerCorput(i: number): number {
  let bits = i >>> 0,
    x = 0,
    f = 0.5;
  while (bits) {
    if (bits & 1) x += f;
    bits >>>= 1;
    f *= 0.5;
  }
  return x;
}

/**
 * ∫ L(l) D(h) (n·l)⁺ dl / ∫ D(h) (n·l)⁺ dl with n = v = R: `samples` half vectors drawn from GGX's D(h)(n·h)
 * (a Hammersley set), l = reflect(−n, h), whose pdf is D/4, so the estimate is Σ L(l)(n·l) / Σ (n·l).
 * Roughness 0 is the mirror: the bilinear value along R.
 */
export function ggxPrefiltered(image: HdrImage, r: V3, roughness: number, samples: number): [number, number, number] {
  const len = Math.hypot(r[0], r[1], r[2]);
  const n: V3 = [r[0] / len, r[1] / len, r[2] / len];
  if (roughness <= 0) return equirectBilinear(image, n);
  const a2 = roughness ** 4;
  const up: V3 = Math.abs(n[1]) < 0.99 ? [0, 1, 0] : [1, 0, 0];
  const t0 = [up[1] * n[2] - up[2] * n[1], up[2] * n[0] - up[0] * n[2], up[0] * n[1] - up[1] * n[0]];
  const tl = Math.hypot(t0[0], t0[1], t0[2]);
  const t = [t0[0] / tl, t0[1] / tl, t0[2] / tl];
  const b = [n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]];
  const sum = [0, 0, 0];
  let weight = 0;
  for (let i = 0; i < samples; i++) {
    const u = (i + 0.5) / samples,
      phi = 2 * Math.PI * vanDerCorput(i);
    const cos2 = (1 - u) / (1 + (a2 - 1) * u);
    const cosH = Math.sqrt(cos2),
      sinH = Math.sqrt(1 - cos2);
    const nol = 2 * cos2 - 1;
    if (nol <= 0) continue;
    const hx = sinH * Math.cos(phi),
      hy = sinH * Math.sin(phi);
    const h = [0, 1, 2].map((k) => t[k] * hx + b[k] * hy + n[k] * cosH);
    const l: V3 = [2 * cosH * h[0] - n[0], 2 * cosH * h[1] - n[1], 2 * cosH * h[2] - n[2]];
    const c = equirectBilinear(image, l);
    for (let k = 0; k < 3; k++) sum[k] += c[k] * nol;
    weight += nol;
  }
  return [sum[0] / weight, sum[1] / weight, sum[2] / weight];
}

/** IEC 61966-2-1 sRGB transfer functions. */
export const eotf = (x: number): number => (x <= 0.04045 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4);
export const oetf = (x: number): number => (x <= 0.0031308 ? 12.92 * x : 1.055 * x ** (1 / 2.4) - 0.055);

/** Khronos PBR Neutral (KHR_materials… "PBR Neutral" tone mapper, 2024), on x ≥ 0. */
export function pbrNeutral(c: V3): [number, number, number] {
  const f90 = 0.04,
    start = 0.8 - f90,
    desat = 0.15;
  const x = Math.min(c[0], c[1], c[2]);
  const offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
  const v = c.map((y) => y - offset) as [number, number, number];
  const peak = Math.max(v[0], v[1], v[2]);
  if (peak < start) return v;
  const d = 1 - start;
  const newPeak = 1 - (d * d) / (peak + d - start);
  const g = 1 - 1 / (desat * (peak - newPeak) + 1);
  return v.map((y) => ((y * newPeak) / peak) * (1 - g) + newPeak * g) as [number, number, number];
}

/** Narkowicz's 2015 ACES filmic fit, x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), clamped to [0, 1]. */
export function acesFit(c: V3): [number, number, number] {
  return c.map((x) => Math.min(1, Math.max(0, (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)))) as [
    number,
    number,
    number,
  ];
}

export interface StudioPixel {
  /** Premultiplied sums of the G-buffer (sRGB-encoded base and albedo), α = Σw. */
  readonly alpha: number;
  readonly base: V3;
  readonly albedo: V3;
  readonly refl: number;
  readonly rough: number;
  /** Prefiltered radiance along R at `rough` (× intensity), and the LUT's (A, B) at (n·v, rough). */
  readonly light: V3;
  readonly fg: readonly [number, number];
}

export interface StudioDisplay {
  readonly exposureEv: number;
  readonly toneMap: 'neutral' | 'aces';
  /** Solid background in display sRGB. */
  readonly background: V3;
}

/**
 * One pixel of the studio formula: c = (1 − refl)·α·EOTF(base/α) + light·α·((0.04(1 − refl) + α·EOTF(albedo/α)·refl)·A
 * + B), shown as α·D(c/α) + bg·(1 − α) with D(x) = clamp(OETF(tonemap(2^EV·max(x, 0)))).
 */
export function studioPixel(p: StudioPixel, d: StudioDisplay): [number, number, number] {
  const a = p.alpha;
  if (!(a > 0)) return [d.background[0], d.background[1], d.background[2]];
  const c = [0, 1, 2].map((k) => {
    const baseLin = a * eotf(Math.max(p.base[k], 0) / a);
    const albedoLin = a * eotf(Math.max(p.albedo[k], 0) / a);
    const spec = (0.04 * (1 - p.refl) + albedoLin * p.refl) * p.fg[0] + p.fg[1];
    return ((1 - p.refl) * baseLin + p.light[k] * a * spec) / a;
  });
  const exposed = c.map((x) => Math.max(0, x * 2 ** d.exposureEv)) as unknown as V3;
  const mapped = d.toneMap === 'aces' ? acesFit(exposed) : pbrNeutral(exposed);
  return mapped.map((y, k) => a * Math.min(1, Math.max(0, oetf(Math.max(0, y)))) + d.background[k] * (1 - a)) as [
    number,
    number,
    number,
  ];
}
