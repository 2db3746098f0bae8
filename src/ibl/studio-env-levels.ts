/**
 * The mip schedule of the `studio` environment profile and its runtime roughness → lod mapping (Filament's, ibl.md
 * §1): level k of L has perceptual roughness pr = lodToPerceptualRoughness(k/(L−1)) = 1 − sqrt(1 − k/(L−1)),
 * α = pr²; the lookup uses the exact inverse lod = (L−1)·pr·(2 − pr). With the default 5 levels (256…16) that is
 * pr = 0, 0.134, 0.293, 0.5, 1 (α = 0, 0.018, 0.086, 0.25, 1).
 *
 * "roughness" throughout this project is the perceptual roughness of Ref-Gaussian's material (α = roughness²).
 * The WGSL twin is `studio_env_lod` in shaders/common/studio-env.wgsl; its constant comes from `studioEnvWgslConstants`.
 */
export const STUDIO_ENV_BASE_SIZE = 256;
/**
 * 256…16. A 16² face is 5.6° per texel, against an α = 1 lobe that spans the hemisphere, and the α = 0.25 lobe
 * (32² level, 2.8° texels) is about 20° wide: coarser levels would be interpolated over lobes they cannot resolve,
 * finer ones below 16² buy nothing (the 8² level would be a 6th sample of the same α = 1 blur). Filament's cmgen
 * makes the same choice ("works very well for a 256 cubemap with 5 levels").
 */
export const STUDIO_ENV_LEVEL_COUNT = 5;
/**
 * Filtered-importance-sampling lod bias in source mips: Filament's log4(K) with K = 4 ("a bit of overlapping").
 * It trades a little extra blur (bias) for much less noise at a given sample count; ibl-report measures the sum.
 */
export const STUDIO_ENV_LOD_BIAS = 1;

/**
 * GGX samples per filtered-importance-sampling level (index = level; level 0 is the mirror copy and takes none;
 * only level 1 uses FIS with the default STUDIO_ENV_INTEGRATE_FROM). The sampled source is the map without its 256
 * brightest pixels (studio-env-lights.ts: they are summed exactly), so nothing in it is a firefly and 256 samples
 * do better than 2048 did with the sun left in (bench/README.md, ibl: "How the defaults follow").
 */
export const STUDIO_ENV_DEFAULT_SAMPLES: readonly number[] = [0, 256, 256, 256, 256];

/**
 * How a level is made: `mirror` = copy of the source base (level 0, no filtering); `fis` = GGX filtered importance
 * sampling over the source mip chain (studio-env-kernel.ts); `integrate` = the GGX sum over every texel of a source
 * mip (shaders/ibl/studio-ggx-integrate.wgsl). Every filtered level adds the exact sum of the map's lights.
 */
export type StudioEnvMethod = 'mirror' | 'fis' | 'integrate';

/**
 * First level made by `integrate` (levels 1 … below it use `fis`). A sum has no noise at all, and from level 2 (64²,
 * roughness 0.29) on, the 32² mip it sums is cheap: 6·64²·6·32² = 1.5e8 texel pairs. Level 1's lobe (about 1°)
 * needs the 128² mip: 1e10 pairs, so FIS there (bench/README.md, ibl: the errors and costs of both).
 */
export const STUDIO_ENV_INTEGRATE_FROM = 2;

/**
 * Face size of the source mip that 'integrate' levels sum over (at most the base). With the bright pixels summed
 * exactly the rest of the map is smooth, so a coarse mip is enough; without the lights a coarse texel moved a sun
 * to its centre and the sums needed the 64² mip, 4× the work (bench/README.md, ibl: "How the defaults follow").
 */
export const STUDIO_ENV_INTEGRATE_SOURCE_SIZE = 32;

export interface StudioEnvLevel {
  readonly level: number;
  readonly method: StudioEnvMethod;
  /** Face size in texels. */
  readonly size: number;
  /** Perceptual roughness (α = roughness²); 0 on level 0, 1 on the last. */
  readonly roughness: number;
  /** GGX samples per texel (`fis`), source texels summed per texel (`integrate`: 6·(source face)²), 0 (`mirror`). */
  readonly samples: number;
}

/**
 * Where the levels sit in roughness (level k of L, M = L − 1; level 0 is always the mirror):
 * - `perceptual` (Filament's, the default): pr_k = 1 − sqrt(1 − k/M), evenly spaced in lod = M·pr·(2 − pr);
 * - `alpha`: α_k = k/M, evenly spaced in α;
 * - `solid-angle` (Karis's rule): α_k = 2^(k − M) for k ≥ 1, so each level's lobe solid angle (∝ α²) is 4× the one
 *   before, as its texels' are: most levels at low roughness, the lod linear in log2 α.
 */
export type StudioEnvSpacing = 'perceptual' | 'alpha' | 'solid-angle';

/**
 * How the lookup turns roughness into a fractional level: `curve` = the spacing's own inverse (the default:
 * lod = M·r·(2 − r) for `perceptual`, M·α for `alpha`, M + log2 α above level 1 for `solid-angle`, linear in α below
 * it); `alpha` = the level pair the curve picks, mixed linearly in α (so a lobe between two levels takes each in
 * proportion to how close its α is to theirs); `mirror-tail` = the curve from level 1 on, and from the mirror to
 * level 1 the mix t = (α/α_1)², always linear: for angles θ ≫ α a GGX lobe of the reflected direction falls as
 * α²/θ⁴, so t·D_α1 is the lobe's own tail and the rest, D_α − t·D_α1 ≥ 0 (mass 1 − t), a core about 2α wide that the
 * mirror read stands for. Between two filtered levels the same α² weights are far off (bench/README.md, lookup).
 */
export type StudioEnvLodMapping = 'curve' | 'alpha' | 'mirror-tail';

/**
 * How the lookup mixes the two levels that bracket a lobe: `linear` in value (what a trilinear filter does), or
 * `geometric` (per channel v0^(1−t)·v1^t, i.e. linear in log radiance). Near a small bright source the prefiltered
 * radiance goes roughly as α^−2 at the lobe's centre and α^2 in its tail, power laws that a linear mix of levels a
 * factor 2 apart in α misses by tens of percent and the geometric one follows (exactly, with t linear in log α: the
 * solid-angle spacing's curve).
 */
export type StudioEnvLevelBlend = 'linear' | 'geometric';

/**
 * What the lookup reads for the mirror (level 0): `cube` = level 0 of the atlas, the map resampled to the base face
 * size; `equirect` = the sanitised source equirect itself, kept on the GPU (width·height·8 bytes), read bilinearly as
 * the float64 reference does, so a mirror is not resampled twice (equirect → cube → bilinear) and keeps the source's
 * detail.
 */
export type StudioEnvMirrorSource = 'cube' | 'equirect';

export const STUDIO_ENV_MIRROR_SOURCE: StudioEnvMirrorSource = 'cube';

/**
 * The `equirect` mirror keeps maps of at most this many pixels (2048×1024: 16 MiB of rgba16float); a larger map's
 * environment reads the cube's level 0 instead (its `mirrorSource` says which), so an 8192×4096 upload (268 MB) is
 * never held for the lookup.
 */
export const STUDIO_ENV_MIRROR_MAX_TEXELS = 2048 * 1024;

export const STUDIO_ENV_SPACING: StudioEnvSpacing = 'perceptual';
export const STUDIO_ENV_LEVEL_BLEND: StudioEnvLevelBlend = 'linear';
export const STUDIO_ENV_LOD_MAPPING: StudioEnvLodMapping = 'curve';

const SPACING_CODES: Record<StudioEnvSpacing, number> = { perceptual: 0, alpha: 1, 'solid-angle': 2 };
const MAPPING_CODES: Record<StudioEnvLodMapping, number> = { curve: 0, alpha: 1, 'mirror-tail': 2 };
const BLEND_CODES: Record<StudioEnvLevelBlend, number> = { linear: 0, geometric: 1 };
const MIRROR_CODES: Record<StudioEnvMirrorSource, number> = { cube: 0, equirect: 1 };

/**
 * Levels per doubling of α under the solid-angle spacing (α_k = 2^((k − M)/P)): 1 is Karis's rule; more put the
 * levels closer than the lobe's solid angle doubles, where a mix of two levels is too far from either.
 */
export const STUDIO_ENV_LEVELS_PER_OCTAVE = 1;

function checkPerOctave(perOctave: number): void {
  if (!(Number.isInteger(perOctave) && perOctave >= 1 && perOctave <= 8))
    throw new RangeError(`studio environment: levels per octave must be an integer from 1 to 8, got ${perOctave}`);
}

/** Perceptual roughness of level `level` of `levelCount` under `spacing` (`perOctave`: solid-angle's density). */
export function studioEnvLevelRoughness(
  level: number,
  levelCount = STUDIO_ENV_LEVEL_COUNT,
  spacing: StudioEnvSpacing = STUDIO_ENV_SPACING,
  perOctave = STUDIO_ENV_LEVELS_PER_OCTAVE,
): number {
  const m = levelCount - 1;
  if (level <= 0) return 0;
  if (spacing === 'alpha') return Math.sqrt(Math.min(1, level / m));
  if (spacing === 'solid-angle') return Math.sqrt(2 ** ((Math.min(level, m) - m) / perOctave));
  return lodToPerceptualRoughness(level / m);
}

/** Filament's lodToPerceptualRoughness: the inverse of lod/(L−1) = pr·(2 − pr) on [0, 1]. */
export function lodToPerceptualRoughness(lodFraction: number): number {
  const t = Math.min(1, Math.max(0, lodFraction));
  return 1 - Math.sqrt(1 - t);
}

/**
 * The runtime lookup level for a roughness (r clamped to [0, 1], NaN → 0): with the defaults (L−1)·r·(2 − r). The
 * WGSL twin is studio_env_lod.
 */
export function studioEnvLod(
  roughness: number,
  levelCount = STUDIO_ENV_LEVEL_COUNT,
  spacing: StudioEnvSpacing = STUDIO_ENV_SPACING,
  mapping: StudioEnvLodMapping = STUDIO_ENV_LOD_MAPPING,
  perOctave = STUDIO_ENV_LEVELS_PER_OCTAVE,
): number {
  const r = Number.isNaN(roughness) ? 0 : Math.min(1, Math.max(0, roughness));
  const m = levelCount - 1;
  const a = r * r;
  let lod: number;
  if (spacing === 'alpha') lod = m * a;
  else if (spacing === 'solid-angle') {
    const a1 = 2 ** ((1 - m) / perOctave);
    lod = a < a1 ? a / a1 : m + perOctave * Math.log2(a);
  } else lod = m * r * (2 - r);
  if (mapping === 'curve') return lod;
  if (mapping === 'mirror-tail') {
    if (lod >= 1) return lod;
    return Math.min(1, (a / studioEnvLevelRoughness(1, levelCount, spacing, perOctave) ** 2) ** 2);
  }
  const k = Math.min(Math.floor(lod), m - 1);
  const a0 = studioEnvLevelRoughness(k, levelCount, spacing, perOctave) ** 2;
  const a1 = studioEnvLevelRoughness(k + 1, levelCount, spacing, perOctave) ** 2;
  return k + Math.min(1, Math.max(0, (a - a0) / Math.max(a1 - a0, 1e-12)));
}

/** Face sizes of a halving chain: baseSize >> level (the layout when no level sets its own size). */
export function studioEnvHalvingSizes(baseSize = STUDIO_ENV_BASE_SIZE, levelCount = STUDIO_ENV_LEVEL_COUNT): number[] {
  return Array.from({ length: levelCount }, (_, level) => baseSize >> level);
}

/**
 * Face sizes for levels that each hold their own lobe (not tied to mip halving): level 0 = the base (the mirror),
 * level k = `texelsPerAlpha`/α_k rounded up to a power of two, within [`minSize`, base]. A lobe about 2α wide then
 * spans ≥ texelsPerAlpha/… texels at every level, and no rough level shrinks below `minSize`² (a 4² face cannot hold
 * an α = 1 lobe: bench/README.md, lookup).
 */
export function studioEnvLobeSizes(
  baseSize: number,
  levelCount: number,
  spacing: StudioEnvSpacing,
  texelsPerAlpha = 8,
  minSize = 16,
  perOctave = STUDIO_ENV_LEVELS_PER_OCTAVE,
): number[] {
  return Array.from({ length: levelCount }, (_, level) => {
    if (level === 0) return baseSize;
    const alpha = studioEnvLevelRoughness(level, levelCount, spacing, perOctave) ** 2;
    const size = 2 ** Math.ceil(Math.log2(texelsPerAlpha / alpha));
    return Math.min(baseSize, Math.max(minSize, size));
  });
}

/**
 * The level table for a chain starting at `baseSize` (a power of two) with `levelCount` levels, halving unless
 * `sizes` gives every level's own face size (sizes[0] must be the base: level 0 is the mirror copy of it);
 * `samples` gives the FIS count per level (index = level; entry 0 is ignored) or one count for every FIS level;
 * levels from `integrateFrom` on are integrated (pass levelCount for FIS everywhere).
 */
export function studioEnvLevels(
  baseSize = STUDIO_ENV_BASE_SIZE,
  levelCount = STUDIO_ENV_LEVEL_COUNT,
  samples: number | readonly number[] = STUDIO_ENV_DEFAULT_SAMPLES,
  integrateFrom = STUDIO_ENV_INTEGRATE_FROM,
  integrateSourceSize = STUDIO_ENV_INTEGRATE_SOURCE_SIZE,
  spacing: StudioEnvSpacing = STUDIO_ENV_SPACING,
  sizes?: readonly number[],
  perOctave = STUDIO_ENV_LEVELS_PER_OCTAVE,
): StudioEnvLevel[] {
  checkPerOctave(perOctave);
  if (!(spacing in SPACING_CODES)) throw new RangeError(`studio environment: unknown level spacing "${spacing}"`);
  if (!Number.isInteger(Math.log2(baseSize)) || levelCount < 2) {
    throw new RangeError(`studio environment: base size ${baseSize} cannot hold ${levelCount} levels`);
  }
  if (!sizes && baseSize >> (levelCount - 1) < 1) {
    throw new RangeError(`studio environment: base size ${baseSize} cannot hold ${levelCount} halving levels`);
  }
  if (
    sizes &&
    (sizes.length !== levelCount ||
      sizes[0] !== baseSize ||
      !sizes.every((s) => Number.isInteger(s) && s >= 1 && s <= baseSize))
  ) {
    throw new RangeError(
      `studio environment: level sizes [${sizes.join(', ')}] must be ${levelCount} integers in [1, ${baseSize}], the first the base`,
    );
  }
  return Array.from({ length: levelCount }, (_, level): StudioEnvLevel => {
    const size = sizes ? sizes[level] : baseSize >> level;
    const roughness = studioEnvLevelRoughness(level, levelCount, spacing, perOctave);
    if (level === 0) return { level, method: 'mirror', size, roughness, samples: 0 };
    if (level >= Math.max(1, integrateFrom)) {
      const source = Math.min(baseSize, integrateSourceSize);
      if (!(Number.isInteger(Math.log2(source)) && source >= 1))
        throw new RangeError(
          `studio environment: integrate source size must be a power of two, got ${integrateSourceSize}`,
        );
      return { level, method: 'integrate', size, roughness, samples: 6 * source * source };
    }
    const n = typeof samples === 'number' ? samples : samples[Math.min(level, samples.length - 1)];
    if (!(Number.isInteger(n) && n >= 1))
      throw new RangeError(`studio environment: level ${level} needs a positive sample count, got ${n}`);
    return { level, method: 'fis', size, roughness, samples: n };
  });
}

/**
 * Prelude for shaders that include common/studio-env.wgsl: the level count, the schedule's lookup and the atlas
 * layout of its levels (`sizes`: every level's face size, default the halving chain from STUDIO_ENV_BASE_SIZE; the
 * rows are levelAtlasRows', the layout planLevelAtlas in src/ibl/cube-atlas.ts fills).
 */
export function studioEnvWgslConstants(
  levelCount = STUDIO_ENV_LEVEL_COUNT,
  spacing: StudioEnvSpacing = STUDIO_ENV_SPACING,
  mapping: StudioEnvLodMapping = STUDIO_ENV_LOD_MAPPING,
  sizes: readonly number[] = studioEnvHalvingSizes(STUDIO_ENV_BASE_SIZE, levelCount),
  blend: StudioEnvLevelBlend = STUDIO_ENV_LEVEL_BLEND,
  perOctave = STUDIO_ENV_LEVELS_PER_OCTAVE,
  mirror: StudioEnvMirrorSource = STUDIO_ENV_MIRROR_SOURCE,
): string {
  checkPerOctave(perOctave);
  if (!(mirror in MIRROR_CODES)) throw new RangeError(`studio environment: unknown mirror source "${mirror}"`);
  if (!(blend in BLEND_CODES)) throw new RangeError(`studio environment: unknown level blend "${blend}"`);
  if (!(spacing in SPACING_CODES)) throw new RangeError(`studio environment: unknown level spacing "${spacing}"`);
  if (!(mapping in MAPPING_CODES)) throw new RangeError(`studio environment: unknown lod mapping "${mapping}"`);
  if (sizes.length !== levelCount || !sizes.every((s) => Number.isInteger(s) && s >= 1))
    throw new RangeError(`studio environment: ${levelCount} level sizes expected, got [${sizes.join(', ')}]`);
  const rows = levelAtlasRows(sizes);
  return [
    `const STUDIO_ENV_MAX_LOD: f32 = ${(levelCount - 1).toFixed(1)};`,
    `const STUDIO_ENV_SPACING: u32 = ${SPACING_CODES[spacing]}u;`,
    `const STUDIO_ENV_LOD_MAPPING: u32 = ${MAPPING_CODES[mapping]}u;`,
    `const STUDIO_ENV_LEVEL_BLEND: u32 = ${BLEND_CODES[blend]}u;`,
    `const STUDIO_ENV_LEVELS_PER_OCTAVE: f32 = ${perOctave.toFixed(1)};`,
    `const STUDIO_ENV_MIRROR_SOURCE: u32 = ${MIRROR_CODES[mirror]}u;`,
    `const STUDIO_ENV_LEVEL_SIZES = array<u32, ${levelCount}>(${sizes.map((s) => `${s}u`).join(', ')});`,
    `const STUDIO_ENV_LEVEL_ROWS = array<u32, ${levelCount}>(${rows.map((s) => `${s}u`).join(', ')});`,
  ].join('\n');
}

/**
 * Source overrides for shaders that include common/studio-env.wgsl: with the `equirect` mirror its
 * common/studio-env-mirror.wgsl (level 0 from the atlas) gives way to render/studio-env-mirror-equirect.wgsl, which
 * binds the source equirect at @group(0) @binding(STUDIO_ENV_MIRROR_BINDING).
 */
export function studioEnvMirrorSources(mirror: StudioEnvMirrorSource): Record<string, string> {
  return mirror === 'equirect'
    ? { 'common/studio-env-mirror.wgsl': '#include "render/studio-env-mirror-equirect.wgsl"\n' }
    : {};
}

/** Binding (group 0) of the source equirect in shaders that read the mirror from it (the shading pass, the probe). */
export const STUDIO_ENV_MIRROR_BINDING = 9;

/** First atlas row of each level's tiles (border included): the levels stacked, each (size + 2) texels tall. */
export function levelAtlasRows(sizes: readonly number[]): number[] {
  const rows: number[] = [];
  let y = 0;
  for (const s of sizes) {
    rows.push(y);
    y += s + 2;
  }
  return rows;
}
