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
 *   - AgX: Troy Sobotka's AgX (Blender 4's default view transform) in the matrix + log2 + sigmoid form that Filament
 *     and three.js use, base contrast, no look: linear Rec. 709 → linear Rec. 2020 (ITU-R BT.2087), the AgX inset
 *     matrix, log2 encoding over [log2(0.18) − 10, log2(0.18) + 6.5] stops, clamped to [0, 1], the sigmoid as
 *     Benjamin Wrensch's 6th-order polynomial fit ("Minimal AgX Implementation", iolite-engine.com, 2023), the
 *     outset matrix (the inverse of Filament's AgXOutsetMatrixInv), the 2.2 power back to linear, Rec. 2020 → 709,
 *     clamp. The inset/outset values are Filament's (google/filament, ToneMapper.cpp).
 *   - Reinhard: the simple global operator c/(1 + c) per channel (Reinhard et al., "Photographic Tone Reproduction
 *     for Digital Images", 2002, eq. 3; three.js's ReinhardToneMapping).
 *   - Linear: no curve, a clamp to [0, 1] (three.js's LinearToneMapping).
 *
 * Names follow model-viewer 4's `tone-mapping` (features/environment.ts: 'auto' | 'aces' | 'agx' | 'commerce' |
 * 'neutral', where auto, commerce and neutral all select three.js's NeutralToneMapping, i.e. Khronos PBR Neutral;
 * commerce is the name of the curve before Khronos published it; later releases add 'reinhard' and 'linear',
 * three.js's curves of those names, and 'cineon' and 'none'). Ours: `neutral` is the curve's name, `commerce` and
 * `auto` are accepted as its aliases; 'cineon' and 'none' (three.js's NoToneMapping, which also skips the exposure)
 * are not offered.
 */
export type Rgb = readonly [number, number, number];

/** The curves the studio shader has, in the order of its TONE_MAP override constant. */
export const TONE_MAP_CURVES = ['neutral', 'aces', 'agx', 'reinhard', 'linear'] as const;
export type ToneMapCurve = (typeof TONE_MAP_CURVES)[number];

/** model-viewer's other names for PBR Neutral: `commerce` (its name before Khronos) and `auto` (model-viewer's default). */
export const TONE_MAP_ALIASES = { commerce: 'neutral', auto: 'neutral' } as const satisfies Record<
  string,
  ToneMapCurve
>;

/** Every name the tone-mapping option accepts: the curves, then the aliases. */
export const TONE_MAPS = [
  ...TONE_MAP_CURVES,
  ...(Object.keys(TONE_MAP_ALIASES) as (keyof typeof TONE_MAP_ALIASES)[]),
] as const;
export type ToneMap = ToneMapCurve | keyof typeof TONE_MAP_ALIASES;
export const DEFAULT_TONE_MAP: ToneMapCurve = 'neutral';

/** The curve a name selects (an alias resolves to its curve). */
export function toneMapCurve(name: ToneMap): ToneMapCurve {
  return name in TONE_MAP_ALIASES ? TONE_MAP_ALIASES[name as keyof typeof TONE_MAP_ALIASES] : (name as ToneMapCurve);
}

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

type Matrix3 = readonly [Rgb, Rgb, Rgb];

function apply(m: Matrix3, c: Rgb): [number, number, number] {
  return [0, 1, 2].map((i) => m[i][0] * c[0] + m[i][1] * c[1] + m[i][2] * c[2]) as [number, number, number];
}

/** Linear Rec. 709 → linear Rec. 2020 (rows; from the two sets of primaries and D65, ITU-R BT.2087). */
export const REC709_TO_REC2020: Matrix3 = [
  [0.627403895934699, 0.3292830383778838, 0.04331306568741722],
  [0.06909728935823199, 0.919540395075459, 0.011362315566309157],
  [0.016391438875150228, 0.08801330787722578, 0.895595253247624],
];
/** Linear Rec. 2020 → linear Rec. 709 (the inverse). */
export const REC2020_TO_REC709: Matrix3 = [
  [1.6604910021084347, -0.5876411387885495, -0.07284986331988486],
  [-0.12455047452159052, 1.1328998971259598, -0.008349422604369487],
  [-0.01815076335490522, -0.10057889800800736, 1.1187296613629125],
];
/** AgX's inset matrix (rows; Filament's AgXInsetMatrix, whose GLSL listing is column-major). */
export const AGX_INSET: Matrix3 = [
  [0.856627153315983, 0.0951212405381588, 0.0482516061458583],
  [0.137318972929847, 0.761241990602591, 0.101439036467562],
  [0.11189821299995, 0.0767994186031903, 0.811302368396859],
];
/** AgX's outset matrix (rows): the inverse of Filament's AgXOutsetMatrixInv. */
export const AGX_OUTSET: Matrix3 = [
  [1.1271005818144368, -0.11060664309660322, -0.01649393871783457],
  [-0.1413297634984383, 1.1578237022162718, -0.016493938717834257],
  [-0.14132976349843826, -0.11060664309660294, 1.2519364065950402],
];
/** AgX's log2 window, in stops: 10 below and 6.5 above middle grey 0.18. */
export const AGX_MIN_EV = Math.log2(0.18) - 10;
export const AGX_MAX_EV = Math.log2(0.18) + 6.5;

/** Wrensch's polynomial fit of AgX's base-contrast sigmoid on [0, 1]. */
export function agxSigmoid(x: number): number {
  const x2 = x * x,
    x4 = x2 * x2;
  return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
}

/** AgX (base contrast, no look), linear Rec. 709 in and out, output in [0, 1]. */
export function toneMapAgx(c: Rgb): [number, number, number] {
  const inset = apply(AGX_INSET, apply(REC709_TO_REC2020, c));
  const encoded = inset.map((v) => {
    const ev = Math.log2(Math.max(v, 1e-10));
    return agxSigmoid(Math.min(1, Math.max(0, (ev - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV))));
  }) as unknown as Rgb;
  const display = apply(AGX_OUTSET, encoded).map((v) => Math.max(0, v) ** 2.2) as unknown as Rgb;
  return apply(REC2020_TO_REC709, display).map((v) => Math.min(1, Math.max(0, v))) as [number, number, number];
}

/** Reinhard's simple operator c/(1 + c), per channel. */
export function toneMapReinhard(c: Rgb): [number, number, number] {
  return [c[0] / (1 + c[0]), c[1] / (1 + c[1]), c[2] / (1 + c[2])];
}

/** No curve: the clamp to [0, 1] alone. */
export function toneMapLinear(c: Rgb): [number, number, number] {
  return [Math.min(1, c[0]), Math.min(1, c[1]), Math.min(1, c[2])];
}

const CURVES: Readonly<Record<ToneMapCurve, (c: Rgb) => [number, number, number]>> = {
  neutral: toneMapPbrNeutral,
  aces: toneMapAces,
  agx: toneMapAgx,
  reinhard: toneMapReinhard,
  linear: toneMapLinear,
};

/** The tone map the shader applies: negative input is clamped to 0 first (every curve is defined for x ≥ 0). */
export function toneMap(c: Rgb, which: ToneMap): [number, number, number] {
  const x: Rgb = [Math.max(0, c[0]), Math.max(0, c[1]), Math.max(0, c[2])];
  return CURVES[toneMapCurve(which)](x);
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
