import type { HdrImage } from './rgbe/rgbe-image.ts';
import { sanitizeRadiance, type SanitizeCounts } from './rgbe/rgbe-sanitize.ts';

/** Largest stored channel value: one binade below f16's 65504, so f16 rounding never reaches Inf. */
export const STUDIO_ENV_SOURCE_MAX = 32768;

/** 2^−k, k ≥ 0 the smallest integer with max·2^−k ≤ 32768; 1 for max ≤ 32768 (dim maps are not scaled up). */
export function studioEnvScale(maxRadiance: number): number {
  if (Number.isNaN(maxRadiance) || maxRadiance === Infinity)
    throw new RangeError(`studio environment: maximum radiance must be finite (sanitise first), got ${maxRadiance}`);
  if (!(maxRadiance > STUDIO_ENV_SOURCE_MAX)) return 1;
  let k = Math.max(0, Math.ceil(Math.log2(maxRadiance / STUDIO_ENV_SOURCE_MAX)));
  while (maxRadiance * 2 ** -k > STUDIO_ENV_SOURCE_MAX) k++; // log2 rounding at exact powers of two
  return 2 ** -k;
}

export interface StudioEnvSource {
  /** Sanitised radiance · scale, row 0 = top (+Y); every channel ≤ STUDIO_ENV_SOURCE_MAX. */
  readonly image: HdrImage;
  /** Stored value = radiance · scale. */
  readonly scale: number;
  /** Largest channel value after sanitising, unscaled. */
  readonly maxRadiance: number;
  /** What sanitizeRadiance replaced in the copy (the caller's image is left as it is). */
  readonly sanitized: SanitizeCounts;
}

/**
 * The studio profile's source upload: the equirect as rgba16float (filterable everywhere) after sanitising a copy of
 * the radiance and multiplying it by a power of two `scale` so the brightest channel is ≤ 32768 (ibl.md §8: one
 * binade below the f16 limit 65504, so f16 rounding can never reach Inf). Radiance is never clamped; the lookup
 * divides by `scale` again. A power of two changes only exponents, so scaling is exact (until f16 subnormals,
 * below 6e-8·max/32768, which carry no visible light next to such a maximum).
 */
export function prepareStudioSource(image: HdrImage): StudioEnvSource {
  const { width, height } = image;
  const data = Float32Array.from(image.data.subarray(0, width * height * 3));
  const sanitized = sanitizeRadiance(data);
  let max = 0;
  for (let i = 0; i < data.length; i++) if (data[i] > max) max = data[i];
  const scale = studioEnvScale(max);
  if (scale !== 1) for (let i = 0; i < data.length; i++) data[i] *= scale;
  return { image: { width, height, data }, scale, maxRadiance: max, sanitized };
}
