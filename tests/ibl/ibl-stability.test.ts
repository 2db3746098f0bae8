import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { lookUpEnvironment, studioEnvLodOnGpu } from './env-lookup.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { fromHalf, toHalf } from '../../src/util/half.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';
import { cubeTexelDirection, type CubeFace, type Vec3 } from '../../src/ibl/cube-faces.ts';
import { cubeRadiantIntegral, equirectRadiantIntegral } from '../../src/ibl/cube-solid-angle.ts';
import { sampleEquirectBilinear } from '../../src/ibl/verification/prefilter-reference.ts';
import { sanitizeRadiance } from '../../src/ibl/rgbe/rgbe-sanitize.ts';
import { BRDF_LUT_SIZE, brdfLutFor } from '../../src/ibl/brdf-lut.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import {
  buildStudioEnvironment,
  type StudioEnvironment,
  type StudioEnvironmentOptions,
} from '../../src/ibl/studio-env.ts';
import { STUDIO_ENV_LEVEL_COUNT, studioEnvLod, studioEnvWgslConstants } from '../../src/ibl/studio-env-levels.ts';
import { STUDIO_ENV_SOURCE_MAX } from '../../src/ibl/studio-env-source.ts';

/**
 * Numerical stability of the IBL precompute (the issue's list): white furnace, a 1e5 / 1e6 single-texel sun, NaN /
 * ±Inf / negative input, an all-black map, roughness 0 / 1 / out of range and grazing n·v. Everything on the
 * Safari-like device (no features, default limits). Builds are small (SwiftShader is a CPU): 64×32 equirects into a
 * 32² base (levels 32, 16, 8, 4, 2; 64² for the suns), with the default fis / integrate split, and the furnace also
 * with every filtered level made by fis and by integrate, so both methods are checked at every roughness.
 */

const MAX_LOD = STUDIO_ENV_LEVEL_COUNT - 1;
const SMALL: StudioEnvironmentOptions = { baseSize: 32, samples: 128 };
const W = 64,
  H = 32;

let device: GPUDevice;

function imageOf(
  width: number,
  height: number,
  radiance: (d: Vec3, row: number, col: number) => [number, number, number],
): HdrImage {
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < height; r++)
    for (let c = 0; c < width; c++)
      data.set(radiance(equirectPixelDirection(r, c, width, height), r, c), (r * width + c) * 3);
  return { width, height, data };
}

const SUN_ROW = 8,
  SUN_COL = 40,
  SUN_BACKGROUND = 0.05;
/**
 * The sun maps are built at 64² (levels 64, 32, 16, 8, 4): at 32² the 8² and 4² levels are coarser than their GGX
 * lobes, so ∫ L dΩ summed at texel centres misses a sharp peak by several % whatever the filter does (measured at
 * 32² with the old fis/fis/integrate/integrate split: +2.1 %, +6.2 %, +2.5 %, −1.9 %).
 */
const SUN_OPTIONS: StudioEnvironmentOptions = { baseSize: 64, samples: 256 };
const sunImage = (sun: number) =>
  imageOf(W, H, (_, r, c) =>
    r === SUN_ROW && c === SUN_COL ? [sun, sun, sun] : [SUN_BACKGROUND, SUN_BACKGROUND, SUN_BACKGROUND],
  );

/** A soft map with a 1e5 sun and, at seeded texels, NaN, +Inf, −Inf and negative channels. */
function dirtyImage(): HdrImage {
  const image = imageOf(W, H, (d, r, c) =>
    r === 20 && c === 10 ? [1e5, 9e4, 8e4] : [0.1 + 0.4 * Math.max(0, d[1]), 0.2, 0.3 + 0.1 * d[0]],
  );
  const rng = mulberry32(17);
  const bad = [NaN, NaN, NaN, Infinity, Infinity, -Infinity, -Infinity, -1, -1e-20, -3e38];
  for (const v of bad) image.data[Math.floor(rng() * W * H) * 3 + Math.floor(rng() * 3)] = v;
  return image;
}

interface Built {
  readonly env: StudioEnvironment;
  /** rgb per texel, stored value (NOT divided by scale). */
  readonly levels: Float32Array[];
}

async function build(image: HdrImage, options: StudioEnvironmentOptions = SMALL): Promise<Built> {
  const env = await withErrorScopes(device, 'studio env build', () => buildStudioEnvironment(device, image, options));
  const levels: Float32Array[] = [];
  for (const l of env.levels) {
    const rgba = await readHalfTextureLevel(device, env.levelTextures[l.level], 4, 0);
    levels.push(Float32Array.from({ length: (rgba.length / 4) * 3 }, (_, i) => rgba[Math.floor(i / 3) * 4 + (i % 3)]));
  }
  return { env, levels };
}

const WHITE: [number, number, number] = [1, 1, 1];
const COLOURED: [number, number, number] = [0.02, 0.3, 5];
const SUNS = [1e5, 1e6] as const;

const built = new Map<string, Built>();
let sunImages: Map<number, HdrImage>;
let dirty: HdrImage;
let dirtyBefore: Uint32Array;
let lut: Float32Array;
let setupMs = 0;

beforeAll(async () => {
  const t0 = performance.now();
  ({ device } = await createSafariLikeDevice('ibl-stability'));
  built.set('white', await build(imageOf(W, H, () => [...WHITE])));
  built.set('coloured', await build(imageOf(W, H, () => [...COLOURED])));
  // The same furnace with every filtered level made one way: all fis (level 4 reads the 1² source mip), all integrate.
  built.set(
    'white fis',
    await build(
      imageOf(W, H, () => [...WHITE]),
      { ...SMALL, integrateFrom: STUDIO_ENV_LEVEL_COUNT },
    ),
  );
  built.set(
    'white integrate',
    await build(
      imageOf(W, H, () => [...WHITE]),
      { ...SMALL, integrateFrom: 1 },
    ),
  );
  sunImages = new Map(SUNS.map((s) => [s, sunImage(s)]));
  for (const s of SUNS) built.set(`sun ${s}`, await build(sunImages.get(s)!, SUN_OPTIONS));
  dirty = dirtyImage();
  dirtyBefore = Uint32Array.from(new Uint32Array(dirty.data.buffer));
  built.set('dirty', await build(dirty));
  built.set('black', await build(imageOf(W, H, () => [0, 0, 0])));
  const texture = await withErrorScopes(device, 'BRDF LUT build', () => brdfLutFor(device));
  lut = await readHalfTextureLevel(device, texture, 2);
  setupMs = performance.now() - t0;
  console.log(`ibl-stability setup (${built.size} studio builds + BRDF LUT): ${setupMs.toFixed(0)} ms`);
}, 120_000);
afterAll(() => {
  for (const b of built.values()) b.env.destroy();
  device?.destroy();
});

const get = (name: string): Built => built.get(name)!;

/** How many values of each level are NaN, ±Inf or negative (one expect per level keeps the loops fast). */
const unsafeCounts = (levels: readonly Float32Array[]) =>
  levels.map((level) => level.reduce((n, v) => (Number.isFinite(v) && v >= 0 ? n : n + 1), 0));
const halfOf = (x: number) => fromHalf(toHalf(x));

describe('white furnace: a constant environment stays constant on every level', () => {
  it.each([
    ['white (1.0)', 'white', WHITE],
    ['coloured (0.02, 0.3, 5)', 'coloured', COLOURED],
    ['white (1.0), every filtered level by fis', 'white fis', WHITE],
    ['white (1.0), every filtered level by integrate', 'white integrate', WHITE],
  ] as const)('keeps %s at its input value in every texel of every level, to f16 rounding', (_, name, rgb) => {
    const { env, levels } = get(name);
    expect(env.scale).toBe(1);
    const stored = rgb.map(halfOf);
    let offHalf = 0; // texels not bit-equal to the f16 input (information only: an f32 mean may round either way)
    const perLevel = levels.map((level) => {
      let maxRel = 0;
      for (let i = 0; i < level.length; i++) {
        maxRel = Math.max(maxRel, Math.abs(level[i] - rgb[i % 3]) / rgb[i % 3]);
        if (level[i] !== stored[i % 3]) offHalf++;
      }
      return maxRel;
    });
    console.log(
      `furnace ${name}: max relative deviation per level (${env.levels.map((l) => l.method).join(', ')}) ` +
        `${perLevel.map((e) => e.toExponential(2)).join(', ')}; values ≠ f16(input): ${offHalf}`,
    );
    // f16 rounding of the input is ≤ 2^−11 = 4.9e-4 relative; one more f16 ulp for the f32 weighted mean: 1e-3.
    for (const e of perLevel) expect(e).toBeLessThanOrEqual(1e-3);
  });

  it('has a BRDF LUT with A, B ≥ 0 and A + B ≤ 1 + 2e-3 in every texel (energy: the split-sum DFG never exceeds 1)', () => {
    let maxSum = 0,
      minAB = Infinity,
      nonFinite = 0;
    for (let i = 0; i < lut.length; i += 2) {
      if (!(Number.isFinite(lut[i]) && Number.isFinite(lut[i + 1]))) nonFinite++;
      minAB = Math.min(minAB, lut[i], lut[i + 1]);
      maxSum = Math.max(maxSum, lut[i] + lut[i + 1]);
    }
    console.log(`BRDF LUT: min(A, B) = ${minAB}, max A + B = ${maxSum.toFixed(5)}`);
    expect(nonFinite).toBe(0);
    expect(minAB).toBeGreaterThanOrEqual(0);
    expect(maxSum).toBeLessThanOrEqual(1 + 2e-3);
  });
});

describe.each(SUNS)('a single-texel sun of %d on a 0.05 background', (sun) => {
  it('leaves no NaN, Inf or negative value in any level', () => {
    const { levels } = get(`sun ${sun}`);
    expect(unsafeCounts(levels)).toEqual(levels.map(() => 0));
  });

  it('pre-scales by a power of two < 1 that fits the sun under 32768, and reports the unscaled maximum', () => {
    const { env } = get(`sun ${sun}`);
    expect(env.scale).toBeLessThan(1);
    expect(Number.isInteger(Math.log2(env.scale))).toBe(true);
    expect(sun * env.scale).toBeLessThanOrEqual(STUDIO_ENV_SOURCE_MAX);
    expect(sun * env.scale).toBeGreaterThan(STUDIO_ENV_SOURCE_MAX / 2);
    expect(env.maxRadiance).toBe(Math.fround(sun));
  });

  it("keeps level 0's maximum (÷ scale) at the float64 bilinear maximum to f16 rounding: the sun is not clamped", () => {
    const { env, levels } = get(`sun ${sun}`);
    const size = env.levels[0].size;
    let want = 0,
      got = 0;
    for (let f = 0; f < 6; f++) {
      for (let y = 0; y < size; y++) {
        for (let x = 0; x < size; x++) {
          want = Math.max(
            want,
            ...sampleEquirectBilinear(sunImages.get(sun)!, cubeTexelDirection(f as CubeFace, x, y, size)),
          );
        }
      }
    }
    for (const v of levels[0]) got = Math.max(got, v / env.scale);
    console.log(
      `sun ${sun}: level 0 max ÷ scale ${got.toPrecision(6)}, float64 bilinear max ${want.toPrecision(6)} (relative ${((got - want) / want).toExponential(2)})`,
    );
    expect(want).toBeGreaterThan(65504); // above the f16 limit: without the pre-scale it would be clamped
    expect(Math.abs(got - want) / want).toBeLessThan(1e-3);
  });

  it("preserves ∫ L dΩ on every filtered level (fis within 3 %, integrate within 1 % of the equirect's): a normalised GGX convolution keeps it", () => {
    const { env, levels } = get(`sun ${sun}`);
    const want = equirectRadiantIntegral(sunImages.get(sun)!)[0];
    const errors = env.levels.map(
      (l, k) =>
        cubeRadiantIntegral(
          levels[k].map((v) => v / env.scale),
          l.size,
          3,
        )[0] /
          want -
        1,
    );
    console.log(
      `sun ${sun}: ∫L dΩ relative error per level (${env.levels.map((l) => l.method).join(', ')}) ${errors.map((e) => `${(e * 100).toFixed(2)} %`).join(', ')}`,
    );
    // Measured (SwiftShader, both suns alike): mirror −0.2 %, fis +1.1 %, integrate +0.2 %, +0.3 %, −0.3 %. (fis on
    // level 2 instead, 256 samples: +4.6 %, 1024: +1.7 %: FIS energy converges with the count; the default integrates it.)
    env.levels.forEach((l, k) => {
      if (l.method !== 'mirror') expect(Math.abs(errors[k])).toBeLessThan(l.method === 'fis' ? 3e-2 : 1e-2);
    });
  });
});

describe('NaN, ±Inf and negative texels in the input', () => {
  it('builds without NaN, Inf or negative values in any level, counts what it replaced, and leaves the input as it was', () => {
    const { env, levels } = get('dirty');
    const copy = new Float32Array(Uint32Array.from(dirtyBefore).buffer);
    const want = sanitizeRadiance(copy);
    console.log(`dirty map: sanitised ${JSON.stringify(env.sanitized)}, scale ${env.scale}, max ${env.maxRadiance}`);
    expect(want.nan + want.inf + want.negative).toBeGreaterThanOrEqual(8);
    expect(env.sanitized).toEqual(want);
    expect(new Uint32Array(dirty.data.buffer)).toEqual(dirtyBefore);
    // +Inf became its channel's largest finite value, so the sun (1e5, red) stays the maximum: scale 1/4.
    expect(env.maxRadiance).toBe(copy.reduce((m, v) => Math.max(m, v), 0));
    expect(env.maxRadiance).toBe(1e5);
    expect(env.scale).toBe(2 ** -2);
    expect(unsafeCounts(levels)).toEqual(levels.map(() => 0));
  });
});

describe('all-black map', () => {
  it('is exactly 0 in every texel of every level (no 0/0)', () => {
    const { env, levels } = get('black');
    expect(env.scale).toBe(1);
    expect(env.maxRadiance).toBe(0);
    const nonZero = levels.map((level) => level.filter((v) => v !== 0).length);
    expect(nonZero).toEqual(env.levels.map(() => 0));
  });
});

describe('roughness 0 / 1 / out of range and grazing n·v', () => {
  const rough = [0, 1, -1, -1e30, -3.4e38, 1 + 1e-6, 2, 1e30, 3.4e38, 1e-30, 0.5];
  const want = [0, MAX_LOD, 0, 0, 0, MAX_LOD, MAX_LOD, MAX_LOD, MAX_LOD, 0, 3];

  it('maps roughness 0 → lod 0 and 1 → MAX_LOD, clamped outside [0, 1], in TS', () => {
    rough.forEach((r, i) => expect(studioEnvLod(r)).toBeCloseTo(want[i], 12));
    expect(studioEnvLod(-Infinity)).toBe(0);
    expect(studioEnvLod(Infinity)).toBe(MAX_LOD);
    expect(studioEnvLod(1, 3)).toBe(2);
  });

  it('maps roughness 0 → lod 0 and 1 → MAX_LOD, clamped outside [0, 1], in WGSL (studio_env_lod)', async () => {
    const got = await studioEnvLodOnGpu(device, rough);
    got.forEach((m, i) => expect(Math.abs(m - want[i])).toBeLessThan(1e-6));
  });

  it('has a finite BRDF LUT in [0, 1] at grazing n·v (column 0) and on the roughness 0 and 1 rows', () => {
    const N = BRDF_LUT_SIZE;
    const texels: number[] = [];
    for (let row = 0; row < N; row++) texels.push(row * N); // column 0: n·v = 0.5/256
    for (let col = 0; col < N; col++) texels.push(col, (N - 1) * N + col); // rows 0 and N − 1
    for (const t of texels) {
      for (const v of [lut[2 * t], lut[2 * t + 1]]) {
        expect(Number.isFinite(v)).toBe(true);
        expect(v).toBeGreaterThanOrEqual(0);
        expect(v).toBeLessThanOrEqual(1);
      }
    }
  });

  it('looks up finite, non-negative radiance ≤ the map maximum at roughness 0, 1 and out of range next to a 1e6 sun', async () => {
    const { env, levels } = get('sun 1000000');
    const rng = mulberry32(5);
    const dirs: Vec3[] = Array.from({ length: 128 }, () => [2 * rng() - 1, 2 * rng() - 1, 2 * rng() - 1] as Vec3);
    // The brightest level-0 texel's centre: at roughness 0 the lookup returns that texel ÷ scale (> 65504).
    let best = 0;
    for (let i = 0; i < levels[0].length; i += 3) if (levels[0][i] > levels[0][best]) best = i;
    const size = env.levels[0].size,
      texel = best / 3;
    const bright = cubeTexelDirection(
      Math.floor(texel / (size * size)) as CubeFace,
      texel % size,
      Math.floor(texel / size) % size,
      size,
    );
    dirs.push(bright, [0, 1, 0], [0, -1, 0], [1, 1, 1]);
    const roughness = [0, 1, -1, 2, 0.5];
    const got = await lookUp(env, dirs, roughness);
    for (const v of got) {
      expect(Number.isFinite(v)).toBe(true);
      expect(v).toBeGreaterThanOrEqual(0);
      expect(v).toBeLessThanOrEqual(env.maxRadiance * (1 + 1e-3));
    }
    const atBright = got[(dirs.length - 4) * roughness.length * 3];
    const wantBright = levels[0][best] / env.scale;
    console.log(
      `sample_studio_env at the brightest texel, roughness 0: ${atBright.toPrecision(6)} (texel ÷ scale ${wantBright.toPrecision(6)})`,
    );
    expect(Math.abs(atBright - wantBright) / wantBright).toBeLessThan(1e-2);
  });
});

/** sample_studio_env over dirs × roughness with inv_scale = 1/env.scale; rgb per (direction, roughness). */
function lookUp(env: StudioEnvironment, dirs: readonly Vec3[], roughness: readonly number[]): Promise<Float32Array> {
  return lookUpEnvironment(device, {
    include: 'common/studio-env.wgsl',
    call: 'sample_studio_env(atlas, env_sampler, p.xyz, p.w, u.x)',
    prelude: studioEnvWgslConstants(
      env.levels.length,
      env.spacing,
      env.lodMapping,
      env.levels.map((l) => l.size),
    ),
    atlas: env.atlas.view,
    probes: new Float32Array(dirs.flatMap((d) => roughness.flatMap((r) => [...d, r]))),
    uniform: Float32Array.of(1 / env.scale, 0, 0, 0),
  });
}
