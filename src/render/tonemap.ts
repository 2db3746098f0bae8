/**
 * The display transforms of `studio` mode, float64 twins of shaders/common/tonemap.wgsl (the GPU tests compare the
 * two; the shading tests build their expected pixels from these). Colours are linear Rec. 709 / sRGB primaries.
 *
 *   - sRGB EOTF and OETF: the exact piecewise curves of IEC 61966-2-1 (break points 0.04045 and 0.0031308, slope
 *     12.92, exponent 2.4, offset 0.055), extended past 1 along the same power curve (SH base colours may exceed 1).
 *   - Khronos PBR Neutral (KhronosGroup/ToneMapping, PBR_Neutral/README.md "PBR Neutral Specification" and
 *     pbrNeutral.glsl): F90 = 0.04, start of compression Ks = 0.8 − 0.04, desaturation Kd = 0.15, with the toe
 *     offset f = x − x²/(4·F90) = x − 6.25x² for x = min(R, G, B) < 0.08. Below the compression start it is
 *     c − 0.04 (not the identity: the offset cancels a dielectric's 4 % normal-incidence reflection, so a base
 *     colour in [0.08, 0.8] under unit white light is reproduced exactly).
 *   - ACES: Krzysztof Narkowicz's fit ("ACES Filmic Tone Mapping Curve", 2016; the curve the Metal viewer uses,
 *     refgaussian.md §4.5): saturate(x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)) per channel, as published, i.e.
 *     pre-exposed (1 → 0.80; multiply by 0.6 first for the original ACES exposure, which this does not do).
 */
export type Rgb = readonly [number, number, number];

export const TONE_MAPS = ['neutral', 'aces'] as const;
export type ToneMap = (typeof TONE_MAPS)[number];
export const DEFAULT_TONE_MAP: ToneMap = 'neutral';

/** sRGB EOTF (display-encoded → linear): x/12.92 up to 0.04045, else ((x + 0.055)/1.055)^2.4. */
export function srgbToLinear(x: number): number {
  return x <= 0.04045 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4;
}

/** sRGB OETF (linear → display-encoded): 12.92x up to 0.0031308, else 1.055·x^(1/2.4) − 0.055. */
export function linearToSrgb(x: number): number {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * x ** (1 / 2.4) - 0.055;
}

export const PBR_NEUTRAL_F90 = 0.04;
export const PBR_NEUTRAL_START_COMPRESSION = 0.8 - PBR_NEUTRAL_F90;
export const PBR_NEUTRAL_DESATURATION = 0.15;

/** Khronos PBR Neutral, as pbrNeutral.glsl (input non-negative linear, output linear in [0, 1]). */
export function toneMapPbrNeutral(c: Rgb): [number, number, number] {
  const x = Math.min(c[0], c[1], c[2]);
  const offset = x < 2 * PBR_NEUTRAL_F90 ? x - (x * x) / (4 * PBR_NEUTRAL_F90) : PBR_NEUTRAL_F90;
  const v = [c[0] - offset, c[1] - offset, c[2] - offset];
  const peak = Math.max(v[0], v[1], v[2]);
  if (peak < PBR_NEUTRAL_START_COMPRESSION) return v as [number, number, number];
  const d = 1 - PBR_NEUTRAL_START_COMPRESSION;
  const newPeak = 1 - (d * d) / (peak + d - PBR_NEUTRAL_START_COMPRESSION);
  const g = 1 - 1 / (PBR_NEUTRAL_DESATURATION * (peak - newPeak) + 1);
  return v.map((y) => ((y * newPeak) / peak) * (1 - g) + newPeak * g) as [number, number, number];
}

/** Narkowicz's ACES fit, one channel. */
export function acesNarkowicz(x: number): number {
  return Math.min(1, Math.max(0, (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)));
}

export function toneMapAces(c: Rgb): [number, number, number] {
  return [acesNarkowicz(c[0]), acesNarkowicz(c[1]), acesNarkowicz(c[2])];
}

/** The tone map the shader applies: negative input is clamped to 0 first (both curves are defined for x ≥ 0). */
export function toneMap(c: Rgb, which: ToneMap): [number, number, number] {
  const x: Rgb = [Math.max(0, c[0]), Math.max(0, c[1]), Math.max(0, c[2])];
  return which === 'aces' ? toneMapAces(x) : toneMapPbrNeutral(x);
}

/**
 * Linear HDR → display value in [0, 1], the studio pass's output transform: × 2^EV, tone map, sRGB OETF, clamp.
 */
export function displayFromLinear(c: Rgb, exposureEv: number, which: ToneMap): [number, number, number] {
  const k = 2 ** exposureEv;
  return toneMap([c[0] * k, c[1] * k, c[2] * k], which).map((y) => Math.min(1, Math.max(0, linearToSrgb(y)))) as [
    number,
    number,
    number,
  ];
}
