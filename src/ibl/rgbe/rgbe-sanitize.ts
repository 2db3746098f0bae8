/** Texels that had at least one channel of each kind replaced (a texel can count in more than one). */
export interface SanitizeCounts {
  nan: number;
  /** +Inf or −Inf. */
  inf: number;
  /** Finite and below zero. */
  negative: number;
}

/**
 * Makes radiance safe for the GPU, in place, before upload: WGSL may assume NaN and Inf never occur (the "finite
 * math assumption"), and negative radiance has no meaning in the prefilter. Replaced values:
 *
 * - NaN, −Inf and finite negatives → 0;
 * - +Inf → the largest finite value of the same channel in the image (0 if it has none): as bright as the
 *   brightest real sample, but finite, so sums over it stay finite too.
 *
 * −0 is left as it is. Returns how many texels needed each kind of replacement.
 */
export function sanitizeRadiance(data: Float32Array, channels = 3): SanitizeCounts {
  const counts: SanitizeCounts = { nan: 0, inf: 0, negative: 0 };
  const n = Math.floor(data.length / channels) * channels;
  let positiveInf = false;
  for (let i = 0; i < n; i++) {
    const v = data[i];
    if (v >= 0 && v <= FLOAT32_MAX) continue;
    // Rare: classify the rest of this texel (its earlier channels were fine) and move on to the next one.
    const texelEnd = i - (i % channels) + channels;
    let nan = false;
    let inf = false;
    let negative = false;
    for (; i < texelEnd; i++) {
      const w = data[i];
      if (w >= 0 && w <= FLOAT32_MAX) continue;
      if (w !== w) {
        nan = true;
        data[i] = 0;
      } else if (w === Infinity) {
        inf = true;
        positiveInf = true;
      } else if (w === -Infinity) {
        inf = true;
        data[i] = 0;
      } else {
        negative = true;
        data[i] = 0;
      }
    }
    i--;
    if (nan) counts.nan++;
    if (inf) counts.inf++;
    if (negative) counts.negative++;
  }
  if (positiveInf) replacePositiveInf(data, n, channels);
  return counts;
}

const FLOAT32_MAX = 3.4028234663852886e38;

/** +Inf → the largest finite value of its channel (everything else is finite and ≥ 0 by now). */
function replacePositiveInf(data: Float32Array, n: number, channels: number): void {
  const maxFinite = new Float64Array(channels);
  for (let i = 0; i < n; i++) {
    const v = data[i];
    const c = i % channels;
    if (v !== Infinity && v > maxFinite[c]) maxFinite[c] = v;
  }
  for (let i = 0; i < n; i++) if (data[i] === Infinity) data[i] = maxFinite[i % channels];
}
