import { RelightError } from '../../errors.ts';

/**
 * The inverse display transform for LDR environment photos (JPEG / PNG / WebP / AVIF): display-referred sRGB
 * code values → linear radiance the IBL can sum. One place for its constants and their reasons.
 *
 * 1. The sRGB EOTF (IEC 61966-2-1; https://www.color.org/chardata/rgb/srgb.xalter): the piecewise curve, not a
 *    2.2 gamma, so that dark values come back as the camera's encoder meant them. Pixels are read as sRGB whatever
 *    ICC profile the file carries (decoding runs with colour-space conversion off, so the bytes are the file's).
 * 2. An optional highlight expansion: a photo clips its sun and lamps to 1.0, so as decoded they are no brighter
 *    than a white wall and light nothing. Above a knee the pixel's luminance Y (Rec. 709 weights, on the linear
 *    values) is lifted along f(Y) = Y + (peak − 1)·t³, t = (Y − knee)/(1 − knee): f(knee) = knee with slope 1 (no
 *    visible seam), f(1) = peak, monotonic in between; all three channels are scaled by f(Y)/Y, which keeps the
 *    pixel's hue. Luminance, not the brightest channel, so that a saturated blue sky (one channel near 1) is left
 *    alone while near-white clipped light sources are lifted. peak = 1 turns it off.
 */

/** Where the sRGB EOTF's linear toe ends (code value) and its slope there. */
const SRGB_TOE = 0.04045;
const SRGB_TOE_SLOPE = 12.92;
const SRGB_OFFSET = 0.055;
const SRGB_EXPONENT = 2.4;

/** Linear luminance above which highlights are expanded (≈ sRGB code 231 of 255): only near-clipped pixels move. */
export const HIGHLIGHT_KNEE = 0.8;
/**
 * Default radiance of a fully clipped pixel after expansion: 16× a white wall (4 stops), enough for a photo's sun or
 * lamps to cast light and highlights, not so much that a clipped window swamps the rest of the panorama.
 */
export const DEFAULT_HIGHLIGHT_PEAK = 16;
/** The largest peak accepted (2^16); beyond it one clipped pixel would outweigh any real panorama. */
export const MAX_HIGHLIGHT_PEAK = 65536;

export interface LdrLinearizeOptions {
  /** Radiance of a clipped (1, 1, 1) pixel after expansion; 1 = plain sRGB EOTF. Default DEFAULT_HIGHLIGHT_PEAK. */
  readonly highlightPeak?: number;
}

/** The sRGB EOTF: code value in [0, 1] → linear in [0, 1]. */
export function srgbToLinear(c: number): number {
  return c <= SRGB_TOE ? c / SRGB_TOE_SLOPE : ((c + SRGB_OFFSET) / (1 + SRGB_OFFSET)) ** SRGB_EXPONENT;
}

/** Rec. 709 / sRGB luminance weights (the primaries sRGB shares with Rec. 709). */
export const LUMINANCE_WEIGHTS = [0.2126, 0.7152, 0.0722] as const;

/** The highlight expansion of one pixel of linear luminance y: the factor every channel is multiplied by. */
export function highlightGain(y: number, peak: number): number {
  if (peak === 1 || y <= HIGHLIGHT_KNEE) return 1;
  const t = Math.min(1, (y - HIGHLIGHT_KNEE) / (1 - HIGHLIGHT_KNEE));
  return (y + (peak - 1) * t * t * t) / y;
}

/** The EOTF as a table for integer code values 0 … maxCode (255 for 8-bit, 65535 for 16-bit PNG). */
function eotfTable(maxCode: number): Float32Array {
  const table = new Float32Array(maxCode + 1);
  for (let i = 0; i <= maxCode; i++) table[i] = srgbToLinear(i / maxCode);
  return table;
}

let table8: Float32Array | null = null;
let table16: Float32Array | null = null;

/** The EOTF table for 8- or 16-bit code values (built once each). */
export function srgbTable(bits: 8 | 16): Float32Array {
  if (bits === 8) return (table8 ??= eotfTable(255));
  return (table16 ??= eotfTable(65535));
}

export function checkHighlightPeak(peak: number): number {
  if (!(peak >= 1 && peak <= MAX_HIGHLIGHT_PEAK)) {
    throw new RelightError('bad-option', `highlightPeak must be a number from 1 to ${MAX_HIGHLIGHT_PEAK}, not ${peak}`);
  }
  return peak;
}

/**
 * Interleaved integer code values (RGB or RGBA, 8 or 16 bits; alpha ignored: an environment is opaque) → linear
 * RGB float32, 3 values a texel, with the highlight expansion applied.
 */
export function linearizeLdr(
  pixels: Uint8Array | Uint8ClampedArray | Uint16Array,
  width: number,
  height: number,
  channels: 3 | 4,
  options: LdrLinearizeOptions = {},
): Float32Array {
  const peak = checkHighlightPeak(options.highlightPeak ?? DEFAULT_HIGHLIGHT_PEAK);
  const table = srgbTable(pixels instanceof Uint16Array ? 16 : 8);
  const n = width * height;
  const out = new Float32Array(n * 3);
  for (let i = 0, s = 0, o = 0; i < n; i++, s += channels, o += 3) {
    const r = table[pixels[s]!]!,
      g = table[pixels[s + 1]!]!,
      b = table[pixels[s + 2]!]!;
    const k = highlightGain(LUMINANCE_WEIGHTS[0] * r + LUMINANCE_WEIGHTS[1] * g + LUMINANCE_WEIGHTS[2] * b, peak);
    out[o] = r * k;
    out[o + 1] = g * k;
    out[o + 2] = b * k;
  }
  return out;
}
