/**
 * The mip schedule of Ref-Gaussian's EnvLight (scene/light.py `build_mips`, refgaussian.md §3): levels from the
 * base size down by halves to baseSize/8 (128 → 16 in the reference, 4 levels); level k < L−1 is filtered with
 * roughness k/(L−2)·(0.5 − 0.08) + 0.08, the last with 1.0; each filter's cone is `ggxConeCosine`.
 */
export const REFERENCE_ENV_BASE_SIZE = 128;
export const REFERENCE_ENV_LEVEL_COUNT = 4;
export const REFERENCE_ENV_MIN_ROUGHNESS = 0.08;
export const REFERENCE_ENV_MID_ROUGHNESS = 0.5;
/** Fraction of the (θ-uniform) cumulative GGX lobe inside the filter cone (`cutoff` of build_mips). */
export const REFERENCE_ENV_CONE_CUTOFF = 0.99;

export interface ReferenceEnvLevel {
  readonly level: number;
  /** Face size in texels. */
  readonly size: number;
  readonly roughness: number;
  /** cos of the filter cone's half-angle: texels l with n·l below it are left out. */
  readonly coneCosine: number;
}

/**
 * nvdiffrec's `__ndfBounds` (renderutils/ops.py): θ on 10⁶ uniform steps over [0, π/2], the running sum of
 * D_GGX(α² = roughness⁴, cos θ) (not weighted by sin θ), and cos θ at the first step where it reaches `cutoff` of
 * the total.
 */
export function ggxConeCosine(roughness: number, cutoff = REFERENCE_ENV_CONE_CUTOFF, steps = 1_000_000): number {
  const alphaSq = roughness ** 4;
  const ndf = (c: number) => {
    const d = (c * alphaSq - c) * c + 1;
    return alphaSq / (d * d * Math.PI);
  };
  const cosAt = (i: number) => Math.cos((i * (Math.PI / 2)) / (steps - 1));
  let total = 0;
  for (let i = 0; i < steps; i++) total += ndf(cosAt(i));
  let running = 0;
  for (let i = 0; i < steps; i++) {
    running += ndf(cosAt(i));
    if (running >= total * cutoff) return cosAt(i);
  }
  return cosAt(steps - 1);
}

const coneCache = new Map<number, number>();

function cachedConeCosine(roughness: number): number {
  let c = coneCache.get(roughness);
  if (c === undefined) {
    c = ggxConeCosine(roughness);
    coneCache.set(roughness, c);
  }
  return c;
}

/** The level table for a chain starting at `baseSize` (a power of two ≥ 8). */
export function referenceEnvLevels(
  baseSize = REFERENCE_ENV_BASE_SIZE,
  levelCount = REFERENCE_ENV_LEVEL_COUNT,
): ReferenceEnvLevel[] {
  if (!Number.isInteger(Math.log2(baseSize)) || baseSize >> (levelCount - 1) < 1) {
    throw new RangeError(`reference environment: base size ${baseSize} cannot hold ${levelCount} halving levels`);
  }
  return Array.from({ length: levelCount }, (_, level) => {
    const roughness =
      level === levelCount - 1
        ? 1
        : (level / (levelCount - 2)) * (REFERENCE_ENV_MID_ROUGHNESS - REFERENCE_ENV_MIN_ROUGHNESS) +
          REFERENCE_ENV_MIN_ROUGHNESS;
    return { level, size: baseSize >> level, roughness, coneCosine: cachedConeCosine(roughness) };
  });
}

/**
 * EnvLight.get_mip: the (fractional) mip level for a roughness, with L levels:
 * r < 0.5 ? (clamp(r, 0.08, 0.5) − 0.08)/0.42 · (L − 2) : (clamp(r, 0.5, 1) − 0.5)/0.5 + L − 2.
 * The WGSL twin (L = 4) is `reference_env_mip` in shaders/common/reference-env.wgsl.
 */
export function referenceEnvMip(roughness: number, levelCount = REFERENCE_ENV_LEVEL_COUNT): number {
  const lo = REFERENCE_ENV_MIN_ROUGHNESS,
    mid = REFERENCE_ENV_MID_ROUGHNESS;
  if (roughness < mid) return ((Math.min(mid, Math.max(lo, roughness)) - lo) / (mid - lo)) * (levelCount - 2);
  return (Math.min(1, Math.max(mid, roughness)) - mid) / (1 - mid) + levelCount - 2;
}
