import type { HdrImage } from './rgbe-image.ts';

export type Rgb = [number, number, number];

export interface RadianceStats {
  min: Rgb;
  max: Rgb;
  /** Plain per-texel mean (not weighted by solid angle). */
  mean: Rgb;
}

/**
 * Per-channel minimum, maximum and mean, accumulated in float64. Meant for sanitised data: a NaN or Inf in the
 * image propagates into the result. An empty image gives zeros.
 */
export function radianceStats(image: HdrImage): RadianceStats {
  const { data } = image;
  const n = image.width * image.height;
  if (n === 0) return { min: [0, 0, 0], max: [0, 0, 0], mean: [0, 0, 0] };
  let r0 = Infinity,
    g0 = Infinity,
    b0 = Infinity;
  let r1 = -Infinity,
    g1 = -Infinity,
    b1 = -Infinity;
  let rs = 0,
    gs = 0,
    bs = 0;
  for (let i = 0; i < n * 3; i += 3) {
    const r = data[i],
      g = data[i + 1],
      b = data[i + 2];
    if (r < r0) r0 = r;
    if (r > r1) r1 = r;
    if (g < g0) g0 = g;
    if (g > g1) g1 = g;
    if (b < b0) b0 = b;
    if (b > b1) b1 = b;
    rs += r;
    gs += g;
    bs += b;
  }
  if (rs !== rs || gs !== gs || bs !== bs) {
    // A NaN never wins a comparison, so report it in min/max as well.
    if (rs !== rs) r0 = r1 = NaN;
    if (gs !== gs) g0 = g1 = NaN;
    if (bs !== bs) b0 = b1 = NaN;
  }
  return { min: [r0, g0, b0], max: [r1, g1, b1], mean: [rs / n, gs / n, bs / n] };
}
