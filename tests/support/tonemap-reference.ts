// Tone-mapping curves derived again for tests, without src/render/tonemap.ts: each from its publication, in another
// form where one exists (so a transcription slip in either place shows as a difference). Linear Rec. 709 in.
type V3 = [number, number, number];
type M3 = [V3, V3, V3];

const mul = (m: M3, v: readonly number[]): V3 => m.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]) as V3;
const matmul = (a: M3, b: M3): M3 =>
  a.map((r) => [0, 1, 2].map((j) => r[0] * b[0][j] + r[1] * b[1][j] + r[2] * b[2][j])) as M3;
const transpose = (m: M3): M3 => [0, 1, 2].map((j) => [m[0][j], m[1][j], m[2][j]]) as M3;

/** Inverse by cofactors. */
function invert(m: M3): M3 {
  const [[a, b, c], [d, e, f], [g, h, i]] = m;
  const det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  return [
    [(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det],
    [(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det],
    [(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det],
  ];
}

/** RGB → XYZ of a colour space from its primaries' and white's xy chromaticities (SMPTE RP 177). */
function rgbToXyz(primaries: readonly [number, number][], white: [number, number]): M3 {
  const xyz = ([x, y]: readonly [number, number]): V3 => [x / y, 1, (1 - x - y) / y];
  const p = transpose(primaries.map(xyz) as M3); // columns are the primaries
  const s = mul(invert(p), xyz(white));
  return p.map((r) => [r[0] * s[0], r[1] * s[1], r[2] * s[2]]) as M3;
}

const D65: [number, number] = [0.3127, 0.329];
const BT709 = rgbToXyz(
  [
    [0.64, 0.33],
    [0.3, 0.6],
    [0.15, 0.06],
  ],
  D65,
);
const BT2020 = rgbToXyz(
  [
    [0.708, 0.292],
    [0.17, 0.797],
    [0.131, 0.046],
  ],
  D65,
);
export const REF_709_TO_2020 = matmul(invert(BT2020), BT709);
const REF_2020_TO_709 = invert(REF_709_TO_2020);

// Filament's ToneMapper.cpp lists both matrices as GLSL mat3 constructors, i.e. column by column.
const AGX_INSET_COLUMNS: M3 = [
  [0.856627153315983, 0.137318972929847, 0.11189821299995],
  [0.0951212405381588, 0.761241990602591, 0.0767994186031903],
  [0.0482516061458583, 0.101439036467562, 0.811302368396859],
];
const AGX_OUTSET_INVERSE_COLUMNS: M3 = [
  [0.899796955911611, 0.11142098895748, 0.11142098895748],
  [0.0871996192028351, 0.875575586156966, 0.0871996192028349],
  [0.013003424885555, 0.0130034248855548, 0.801379391839686],
];
const INSET = transpose(AGX_INSET_COLUMNS);
const OUTSET = invert(transpose(AGX_OUTSET_INVERSE_COLUMNS));
/** Wrensch's sigmoid fit, coefficients of x⁰ … x⁶. */
const SIGMOID = [-0.00232, 0.1191, 0.4298, -6.868, 31.96, -40.14, 15.5];
const MIDDLE_GREY = 0.18,
  STOPS_BELOW = 10,
  STOPS_ABOVE = 6.5;

const clamp01 = (x: number) => Math.min(1, Math.max(0, x));

export function refAgx(c: readonly number[]): V3 {
  const v = mul(INSET, mul(REF_709_TO_2020, c));
  const s = v.map((x) => {
    // The window's position of x in stops relative to grey: log2(x/0.18) from −10 to +6.5.
    const t = clamp01((Math.log2(Math.max(x, 1e-10) / MIDDLE_GREY) + STOPS_BELOW) / (STOPS_BELOW + STOPS_ABOVE));
    return SIGMOID.reduce((sum, k, n) => sum + k * t ** n, 0);
  });
  const lin = mul(OUTSET, s).map((x) => Math.max(0, x) ** 2.2);
  return mul(REF_2020_TO_709, lin).map(clamp01) as V3;
}

/** Reinhard 2002 eq. 3 written as 1 − 1/(1 + x) (also right for x = ∞). */
export const refReinhard = (c: readonly number[]): V3 => c.map((x) => 1 - 1 / (1 + x)) as V3;

export const refLinear = (c: readonly number[]): V3 => c.map(clamp01) as V3;

/** Narkowicz 2016, (a x² + b x)/(c x² + d x + e) saturated; ∞ saturates. */
export function refAces(c: readonly number[]): V3 {
  return c.map((x) => {
    if (x === Infinity) return 1;
    return clamp01((2.51 * x * x + 0.03 * x) / (2.43 * x * x + 0.59 * x + 0.14));
  }) as V3;
}

/** Khronos PBR Neutral from the specification's equations (KhronosGroup/ToneMapping, PBR_Neutral/README.md). */
export function refNeutral(c: readonly number[]): V3 {
  const F90 = 0.04,
    Ks = 0.8 - F90,
    Kd = 0.15;
  const x = Math.min(c[0], c[1], c[2]);
  const f = x <= 2 * F90 ? x - (x * x) / (4 * F90) : F90;
  const p = Math.max(c[0] - f, c[1] - f, c[2] - f);
  if (p <= Ks) return c.map((ci) => ci - f) as V3;
  const pn = 1 - (1 - Ks) ** 2 / (p + 1 - 2 * Ks);
  const g = 1 / (Kd * (p - pn) + 1);
  // At p = ∞ the colour's share (ci − f)/p·g vanishes and only pn·(1 − g) = 1 remains.
  return c.map((ci) => (p === Infinity ? 1 : (ci - f) * (pn / p) * g + pn * (1 - g))) as V3;
}

export const REFERENCE_CURVES = {
  neutral: refNeutral,
  aces: refAces,
  agx: refAgx,
  reinhard: refReinhard,
  linear: refLinear,
} as const;
