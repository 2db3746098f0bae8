import type { HdrImage } from './rgbe/rgbe-image.ts';
import { equirectPixelDirection } from './equirect.ts';
import { equirectPixelSolidAngle } from './cube-solid-angle.ts';

/** Limits on the lights taken out (extractBrightPixels). */
export interface BrightPixelOptions {
  /** At most this many pixels become lights (≤ STUDIO_ENV_MAX_LIGHTS). */
  readonly maxCount?: number;
  /** A pixel must exceed this multiple of the mean radiance to become a light. */
  readonly minContrast?: number;
  /**
   * Write the residual into `image.data` itself instead of a copy (the build's own scaled copy, once uploaded whole:
   * an 8192×4096 map is 400 MB of float32).
   */
  readonly inPlace?: boolean;
}

/** The uniform array in studio-bright-lights.wgsl holds this many lights; the WGSL constant comes from studioEnvLightsWgslConstants. */
export const STUDIO_ENV_MAX_LIGHTS = 256;
/**
 * Enough lights for softboxes that span hundreds of pixels, not only a sun of a few, at a cost per filtered texel
 * well below level 1's sampling (bench/README.md, ibl: the studio.hdr sweep).
 */
export const STUDIO_ENV_DEFAULT_LIGHTS = 256;
export const STUDIO_ENV_LIGHT_MIN_CONTRAST = 16;
/** Floats per light in the uniform array: direction, 0, excess radiance × solid angle, 0. */
export const STUDIO_ENV_LIGHT_FLOATS = 8;

export interface BrightPixels {
  /** The map with every light's excess removed (same size; its own buffer, or the input's with `inPlace`). */
  readonly residual: HdrImage;
  /** `count` lights × STUDIO_ENV_LIGHT_FLOATS: (direction.xyz, 0, (L − T)·Ω rgb, 0), brightest first. */
  readonly lights: Float32Array;
  /** The lights' pixel indices (row · width + col), in the lights' order: the only pixels residual and map differ in. */
  readonly pixels: Uint32Array;
  /** Those pixels' rgb in the map before the split (3 per light), so an in-place split can be undone there. */
  readonly original: Float32Array;
  readonly count: number;
  /** Largest channel value left in the residual's light pixels (Infinity when there are none). */
  readonly threshold: number;
  /** Share of the map's ∫ L dΩ (summed over rgb) the lights carry. */
  readonly energyShare: number;
}

/**
 * Splits a sanitised (finite, non-negative) studio source into a residual and its brightest pixels, which the build
 * sums exactly as lights (ibl.md §8 on suns).
 *
 * Filtered importance sampling and sums over a coarse mip both fail on small, very bright lights: a sample that
 * hits the sun is a firefly, and a coarse texel moves the sun to its centre, and real maps hold much of their
 * energy in a handful of pixels (bench/README.md, ibl). So the build splits the sanitised map into
 *
 *   residual = min(L, T) per channel   and   lights = the excess L − min(L, T) of the ≤ maxCount pixels above T,
 *
 * which sum back to the map exactly. The residual is what the sampled and summed levels see (smooth: few samples
 * converge); each light is a point at its pixel centre with the pixel's exact solid angle, added to every texel of
 * every filtered level with its exact GGX weight (shaders/ibl/studio-bright-lights.wgsl). A point per pixel is what
 * the float64 reference does outside a lobe's core too (src/ibl/verification/prefilter-reference.ts).
 *
 * T is the largest value left in the map: the (maxCount + 1)-th brightest pixel's largest channel, and never below
 * `minContrast` × the map's mean (solid-angle weighted) largest channel, so a map without outliers keeps every pixel
 * and its build has no light pass at all.
 */
export function extractBrightPixels(image: HdrImage, options: BrightPixelOptions = {}): BrightPixels {
  const maxCount = options.maxCount ?? STUDIO_ENV_DEFAULT_LIGHTS;
  const minContrast = options.minContrast ?? STUDIO_ENV_LIGHT_MIN_CONTRAST;
  if (!(Number.isInteger(maxCount) && maxCount >= 0 && maxCount <= STUDIO_ENV_MAX_LIGHTS)) {
    throw new RangeError(
      `studio environment: light count must be an integer in [0, ${STUDIO_ENV_MAX_LIGHTS}], got ${maxCount}`,
    );
  }
  if (!(minContrast >= 1)) throw new RangeError(`studio environment: light contrast must be ≥ 1, got ${minContrast}`);
  const { width, height, data } = image;
  const pixels = width * height;
  const peak = (i: number) => Math.max(data[3 * i], data[3 * i + 1], data[3 * i + 2]);

  // The maxCount + 1 brightest pixels by a min-heap ordered by (peak, −index): O(n log K), ties broken by index.
  const keep = maxCount + 1;
  const heap = new Int32Array(keep);
  let size = 0;
  const below = (a: number, b: number) => {
    const pa = peak(a),
      pb = peak(b);
    return pa < pb || (pa === pb && a > b);
  };
  const siftDown = (at: number) => {
    for (;;) {
      const l = 2 * at + 1,
        r = l + 1;
      let m = at;
      if (l < size && below(heap[l], heap[m])) m = l;
      if (r < size && below(heap[r], heap[m])) m = r;
      if (m === at) return;
      [heap[at], heap[m]] = [heap[m], heap[at]];
      at = m;
    }
  };
  let meanPeak = 0;
  let energy = 0;
  for (let row = 0; row < height; row++) {
    const omega = equirectPixelSolidAngle(row, width, height);
    for (let col = 0; col < width; col++) {
      const i = row * width + col;
      meanPeak += omega * peak(i);
      energy += omega * (data[3 * i] + data[3 * i + 1] + data[3 * i + 2]);
      if (size < keep) {
        heap[size] = i;
        for (let at = size++; at > 0; ) {
          const up = (at - 1) >> 1;
          if (!below(heap[at], heap[up])) break;
          [heap[at], heap[up]] = [heap[up], heap[at]];
          at = up;
        }
      } else if (below(heap[0], i)) {
        heap[0] = i;
        siftDown(0);
      }
    }
  }
  meanPeak /= 4 * Math.PI;
  const ranked = Array.from(heap.subarray(0, size)).sort((a, b) => (below(a, b) ? 1 : below(b, a) ? -1 : 0));
  const floor = minContrast * meanPeak;
  const threshold = Math.max(floor, ranked.length > maxCount ? peak(ranked[maxCount]) : 0);
  const chosen = ranked.slice(0, maxCount).filter((i) => peak(i) > threshold);

  const residual = options.inPlace ? data : Float32Array.from(data.subarray(0, pixels * 3));
  const lights = new Float32Array(chosen.length * STUDIO_ENV_LIGHT_FLOATS);
  const original = new Float32Array(chosen.length * 3);
  let lightEnergy = 0;
  chosen.forEach((i, k) => {
    const row = Math.floor(i / width),
      col = i % width;
    const omega = equirectPixelSolidAngle(row, width, height);
    const d = equirectPixelDirection(row, col, width, height);
    const o = k * STUDIO_ENV_LIGHT_FLOATS;
    lights.set(d, o);
    for (let c = 0; c < 3; c++) {
      // The residual keeps exactly T (an f32); the excess is what the pixel loses, so residual + excess = L in float64.
      const value = data[3 * i + c];
      original[3 * k + c] = value;
      const kept = Math.min(value, Math.fround(threshold));
      residual[3 * i + c] = kept;
      lights[o + 4 + c] = (value - kept) * omega;
      lightEnergy += (value - kept) * omega;
    }
  });
  return {
    residual: { width, height, data: residual },
    lights,
    pixels: Uint32Array.from(chosen),
    original,
    count: chosen.length,
    threshold: chosen.length > 0 ? threshold : Infinity,
    energyShare: energy > 0 ? lightEnergy / energy : 0,
  };
}

/**
 * W(α²) = ∫ max(n·l, 0) · D_GGX(h) dl over the sphere (V = N): the normaliser that turns a light's
 * (L·Ω)·(n·l)·D into its share of the prefiltered radiance. With h drawn from D·(n·h) (u uniform, cos²θh =
 * (1 − u)/((1 − u) + α²u)) and dl = 4(n·h)dh, W = 4 ∫₀^{1/(1+α²)} (2cos²θh − 1) du, which is
 * 4 [1/(1 − a) + 2a/(1 − a)² · ln(2a/(1 + a))] with a = α² (→ 4 as α → 0; exactly 1 at α = 1, where D = 1/π).
 * The closed form cancels as a → 1, so above a = 0.5 the smooth integrand is summed instead (midpoints).
 */
export function ggxLobeNormalization(alphaSq: number): number {
  const a = alphaSq;
  if (!(a > 0 && a <= 1)) throw new RangeError(`GGX lobe normalisation needs α² in (0, 1], got ${a}`);
  if (a <= 0.5) return 4 * (1 / (1 - a) + ((2 * a) / (1 - a) ** 2) * Math.log((2 * a) / (1 + a)));
  const top = 1 / (1 + a);
  const steps = 4096;
  let sum = 0;
  for (let k = 0; k < steps; k++) {
    const u = ((k + 0.5) / steps) * top;
    sum += (1 - u * (1 + a)) / (1 - u * (1 - a));
  }
  return (4 * sum * top) / steps;
}

/** The per-level factor of studio-bright-lights.wgsl: α²/(π·W(α²)) (D's constant over the normaliser). */
export function studioEnvLightNorm(alphaSq: number): number {
  return alphaSq / (Math.PI * ggxLobeNormalization(alphaSq));
}

/** Prelude for shaders that include ibl/studio-bright-lights.wgsl. */
export function studioEnvLightsWgslConstants(): string {
  return `const STUDIO_ENV_MAX_LIGHTS: u32 = ${STUDIO_ENV_MAX_LIGHTS}u;`;
}
