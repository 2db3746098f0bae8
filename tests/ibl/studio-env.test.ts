import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { studioEnvLodOnGpu } from './env-lookup.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';
import { cubeProbes } from '../../src/ibl/verification/cube-probes.ts';
import { cubeTexelDirection, type CubeFace, type Vec3 } from '../../src/ibl/cube-faces.ts';
import { prefilteredRadiance, sampleEquirectBilinear } from '../../src/ibl/verification/prefilter-reference.ts';
import { sanitizeRadiance } from '../../src/ibl/rgbe/rgbe-sanitize.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import {
  buildStudioEnvironment,
  planStudioEnvironment,
  STUDIO_ENV_FORMAT,
  type StudioEnvironment,
} from '../../src/ibl/studio-env.ts';
import {
  STUDIO_ENV_BASE_SIZE,
  STUDIO_ENV_DEFAULT_SAMPLES,
  STUDIO_ENV_INTEGRATE_FROM,
  STUDIO_ENV_INTEGRATE_SOURCE_SIZE,
  STUDIO_ENV_LEVEL_COUNT,
  studioEnvLevels,
  studioEnvLod,
} from '../../src/ibl/studio-env-levels.ts';
import { STUDIO_ENV_SOURCE_MAX, studioEnvScale } from '../../src/ibl/studio-env-source.ts';

/**
 * The `studio` environment profile (src/ibl/studio-env.ts): its level table and lod mapping, the power-of-two
 * pre-scale, and the GPU build against the float64 reference (prefilteredRadiance) on a small smooth map.
 * Builds are kept small (SwiftShader is a CPU): a 128×64 equirect into a 64² base, 256 GGX samples.
 */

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

/** Sky gradient, coloured azimuthal bands and a soft blob: smooth, so every level is resolvable at a small size. */
function smoothEnvironment(width: number, height: number): HdrImage {
  return imageOf(width, height, (d) => {
    const phi = Math.atan2(d[0], -d[2]);
    const blob = 0.9 * Math.exp(-((d[0] - 0.6) ** 2 + (d[1] - 0.5) ** 2 + (d[2] + 0.6) ** 2) / 0.05);
    const sky = 0.02 + 0.5 * Math.max(0, d[1]);
    return [
      sky + 0.3 * (0.5 + 0.5 * Math.sin(3 * phi)) + blob,
      sky + 0.2 * (0.5 + 0.5 * Math.cos(2 * phi)),
      sky * 0.5 + 0.002 + blob * 0.5,
    ];
  });
}

async function build(
  image: HdrImage,
  options: Parameters<typeof buildStudioEnvironment>[2],
): Promise<{ env: StudioEnvironment; ms: number }> {
  const t0 = performance.now();
  const env = await withErrorScopes(device, 'studio env build', () => buildStudioEnvironment(device, image, options));
  await device.queue.onSubmittedWorkDone();
  return { env, ms: performance.now() - t0 };
}

/** Every level, rgb only, already divided by env.scale: index ((face·n + y)·n + x)·3 + c. */
async function readLevels(env: StudioEnvironment): Promise<Float32Array[]> {
  const out: Float32Array[] = [];
  for (const l of env.levels) {
    const rgba = await readHalfTextureLevel(device, env.levelTextures[l.level], 4, 0);
    out.push(
      Float32Array.from({ length: (rgba.length / 4) * 3 }, (_, i) => rgba[Math.floor(i / 3) * 4 + (i % 3)] / env.scale),
    );
  }
  return out;
}

const texelIndex = (face: CubeFace, x: number, y: number, size: number) => ((face * size + y) * size + x) * 3;

// The smooth map and its build, shared by the build tests below.
const SMOOTH = smoothEnvironment(128, 64);
const SMOOTH_BEFORE = Float32Array.from(SMOOTH.data);
const SMOOTH_OPTIONS = { baseSize: 64, samples: 256 } as const;
let smooth: StudioEnvironment;
let smoothLevels: Float32Array[];
let smoothMs = 0;
// The same map with every filtered level made by fis (integrateFrom = levelCount), so fis is checked at every roughness.
let smoothFis: StudioEnvironment;
let smoothFisLevels: Float32Array[];

beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('studio-env'));
  ({ env: smooth, ms: smoothMs } = await build(SMOOTH, SMOOTH_OPTIONS));
  smoothLevels = await readLevels(smooth);
  ({ env: smoothFis } = await build(SMOOTH, { ...SMOOTH_OPTIONS, integrateFrom: STUDIO_ENV_LEVEL_COUNT }));
  smoothFisLevels = await readLevels(smoothFis);
}, 120_000);
afterAll(() => {
  smooth?.destroy();
  smoothFis?.destroy();
  device?.destroy();
});

describe('studio environment levels (studio-env-levels.ts)', () => {
  it('has 5 levels of 256, 128, 64, 32, 16 texels by default, made by mirror, fis, integrate, integrate, integrate', () => {
    const levels = studioEnvLevels();
    expect(STUDIO_ENV_BASE_SIZE).toBe(256);
    expect(STUDIO_ENV_LEVEL_COUNT).toBe(5);
    expect(STUDIO_ENV_INTEGRATE_FROM).toBe(2);
    expect(STUDIO_ENV_INTEGRATE_SOURCE_SIZE).toBe(32);
    expect(levels.map((l) => l.level)).toEqual([0, 1, 2, 3, 4]);
    expect(levels.map((l) => l.size)).toEqual([256, 128, 64, 32, 16]);
    expect(levels.map((l) => l.method)).toEqual(['mirror', 'fis', 'integrate', 'integrate', 'integrate']);
    // fis: the default sample count; integrate: every texel of the 32² source mip it sums over (6·32²).
    expect(levels.map((l) => l.samples)).toEqual([
      0,
      STUDIO_ENV_DEFAULT_SAMPLES[1],
      6 * 32 * 32,
      6 * 32 * 32,
      6 * 32 * 32,
    ]);
  });

  it('gives level k of 5 the perceptual roughness 1 − sqrt(1 − k/4): 0, 0.134, 0.293, 0.5, 1', () => {
    const levels = studioEnvLevels();
    levels.forEach((l, k) => expect(l.roughness).toBeCloseTo(1 - Math.sqrt(1 - k / 4), 14));
    expect(levels.map((l) => Number(l.roughness.toFixed(3)))).toEqual([0, 0.134, 0.293, 0.5, 1]);
    // Other level counts follow the same schedule: last level always roughness 1.
    studioEnvLevels(64, 3, 16).forEach((l, k) => expect(l.roughness).toBeCloseTo(1 - Math.sqrt(1 - k / 2), 14));
  });

  it('honours baseSize / levelCount / samples / integrateFrom, and rejects chains that cannot halve', () => {
    const fisOnly = studioEnvLevels(64, 4, [0, 32, 48, 64], 4);
    expect(fisOnly.map((l) => [l.size, l.method, l.samples])).toEqual([
      [64, 'mirror', 0],
      [32, 'fis', 32],
      [16, 'fis', 48],
      [8, 'fis', 64],
    ]);
    // integrate sums over the integrateSourceSize mip (coarser than the level itself is allowed), never above the base.
    const integrated = studioEnvLevels(32, 3, 99, 1, 8);
    expect(integrated.map((l) => [l.method, l.samples])).toEqual([
      ['mirror', 0],
      ['integrate', 6 * 8 * 8],
      ['integrate', 6 * 8 * 8],
    ]);
    expect(studioEnvLevels(32, 3, 99, 1, 64).map((l) => l.samples)).toEqual([0, 6 * 32 * 32, 6 * 32 * 32]);
    expect(() => studioEnvLevels(32, 3, 99, 1, 12)).toThrow(RangeError);
    expect(() => studioEnvLevels(48)).toThrow(RangeError);
    expect(() => studioEnvLevels(8, 5)).toThrow(RangeError);
    expect(() => studioEnvLevels(64, 5, 0)).toThrow(RangeError);
  });

  it('inverts the roughness schedule at run time: studioEnvLod(roughness of level k) = k, in TS and WGSL alike', async () => {
    const levels = studioEnvLevels();
    levels.forEach((l) => expect(studioEnvLod(l.roughness)).toBeCloseTo(l.level, 12));
    // Between levels: lod = 4·r·(2 − r).
    const extra = [0.05, 0.25, 0.7, 0.9];
    extra.forEach((r) => expect(studioEnvLod(r)).toBeCloseTo(4 * r * (2 - r), 12));
    const rough = [...levels.map((l) => l.roughness), ...extra];
    const want = rough.map((r) => studioEnvLod(r));
    const lod = await studioEnvLodOnGpu(device, rough);
    // f32 evaluation of 4·r·(2 − r) from an f32 r: a few ulps of 4.
    lod.forEach((m, i) => expect(Math.abs(m - want[i])).toBeLessThan(2e-6));
  });
});

describe('studioEnvScale (power-of-two pre-scale into f16)', () => {
  it('leaves maps whose brightest channel is ≤ 32768 unscaled', () => {
    for (const max of [0, 1e-6, 0.05, 1, 1000, 32767.5, 32768]) expect(studioEnvScale(max)).toBe(1);
  });

  it.each([
    [32769, 2 ** -1],
    [65504, 2 ** -1],
    [65536, 2 ** -1],
    [1e5, 2 ** -2],
    [1e6, 2 ** -5],
    [3e38, 2 ** -113],
    [3.4028234663852886e38, 2 ** -113],
  ])('scales max %d by the power of two %d, which brings it into (16384, 32768]', (max, want) => {
    const scale = studioEnvScale(max);
    expect(scale).toBe(want);
    expect(scale).toBeGreaterThan(0);
    expect(Number.isFinite(scale)).toBe(true);
    expect(Number.isInteger(Math.log2(scale))).toBe(true);
    expect(max * scale).toBeLessThanOrEqual(STUDIO_ENV_SOURCE_MAX);
    expect(max * scale).toBeGreaterThan(STUDIO_ENV_SOURCE_MAX / 2);
    // The scaled maximum is exact in f32 (a power of two only moves the exponent) and finite in f16.
    expect(Math.fround(Math.fround(max) * scale)).toBe(Math.fround(max) * scale);
  });
});

describe('studio environment build (GPU, Safari-like device, 128×64 smooth map → 64² base)', () => {
  it('records resample, source mips, one stage per filtered level, as the level table says, and the shading atlas', () => {
    const plan = planStudioEnvironment(device, SMOOTH, {
      baseSize: 32,
      levelCount: 4,
      samples: 16,
      integrateFrom: 2,
      integrateSourceSize: 16,
    });
    try {
      expect(plan.stages.map((s) => s.name)).toEqual([
        'resample',
        'source-mips',
        'level1',
        'level2',
        'level3',
        'atlas',
      ]);
      const a = plan.environment.atlas.texture;
      expect([a.width, a.height, a.format]).toEqual([6 * 34, 34 + 18 + 10 + 6, 'rgba16float']);
      expect(plan.environment.levels.map((l) => [l.size, l.method])).toEqual([
        [32, 'mirror'],
        [16, 'fis'],
        [8, 'integrate'],
        [4, 'integrate'],
      ]);
      // One texture per level, each its level's own face size (no mip chain: levels need not halve).
      expect(
        plan.environment.levelTextures.map((t) => [t.width, t.height, t.depthOrArrayLayers, t.mipLevelCount, t.format]),
      ).toEqual([32, 16, 8, 4].map((s) => [s, s, 6, 1, STUDIO_ENV_FORMAT]));
    } finally {
      plan.release();
      plan.environment.destroy();
    }
  });

  it('stores level 0 (mirror) as the bilinear equirect value along every texel centre, to f16 rounding', () => {
    const size = smooth.levels[0].size;
    let maxRel = 0;
    for (let f = 0; f < 6; f++) {
      for (let y = 0; y < size; y++) {
        for (let x = 0; x < size; x++) {
          const want = sampleEquirectBilinear(SMOOTH, cubeTexelDirection(f as CubeFace, x, y, size));
          const i = texelIndex(f as CubeFace, x, y, size);
          for (let c = 0; c < 3; c++) maxRel = Math.max(maxRel, Math.abs(smoothLevels[0][i + c] - want[c]) / want[c]);
        }
      }
    }
    console.log(
      `studio level 0 vs float64 bilinear (all ${6 * size * size} texels): max relative error ${maxRel.toExponential(2)}`,
    );
    // Two f16 roundings (the uploaded equirect and the stored level): ≤ 2·2^−11 = 9.8e-4 relative, plus f32 weights.
    expect(maxRel).toBeLessThan(1.2e-3);
  });

  // float64 references at the 24 probe texels of each level, per roughness (shared by the tests below).
  const references = new Map<string, [number, number, number][]>();
  const reference = (k: number, roughness: number) => {
    const key = `${k}/${roughness}`;
    if (!references.has(key))
      references.set(
        key,
        cubeProbes(smooth.levels[k].size, 24).map((p) => prefilteredRadiance(SMOOTH, p.direction, roughness)),
      );
    return references.get(key)!;
  };
  /** Relative RMSE of level k of `levels` at 24 probe texels against prefilteredRadiance(SMOOTH, direction, roughness). */
  const probeRmse = (levels: Float32Array[], k: number, roughness: number): number => {
    const size = smooth.levels[k].size;
    const want = reference(k, roughness);
    let num = 0,
      den = 0;
    cubeProbes(size, 24).forEach((p, j) => {
      const i = texelIndex(p.face, p.x, p.y, size);
      for (let c = 0; c < 3; c++) {
        num += (levels[k][i + c] - want[j][c]) ** 2;
        den += want[j][c] ** 2;
      }
    });
    return Math.sqrt(num / den);
  };

  it('matches the float64 prefiltered radiance at 24 probes per level: mirror and integrate < 0.1 %, fis < 1 % relative RMSE', () => {
    const t0 = performance.now();
    const errors = smooth.levels.map((l, k) => probeRmse(smoothLevels, k, l.roughness));
    // The same texels against the NEXT level's roughness: what a level filtered with the wrong lobe would score,
    // so the tolerances below are known to separate right from wrong.
    const wrong = smooth.levels.slice(0, -1).map((_, k) => probeRmse(smoothLevels, k, smooth.levels[k + 1].roughness));
    console.log(
      `studio env 64² (build ${smoothMs.toFixed(0)} ms, reference ${(performance.now() - t0).toFixed(0)} ms) vs float64 prefilteredRadiance: ` +
        `relative RMSE per level ${smooth.levels.map((l, k) => `${l.level} ${l.method} ${(errors[k] * 100).toFixed(3)} %`).join(', ')}; ` +
        `against the next level's roughness ${wrong.map((e) => `${(e * 100).toFixed(2)} %`).join(', ')}`,
    );
    // Measured on SwiftShader (128×64 map, 64² base, 256 samples): mirror 0.032 %, fis 0.37 %, integrate 0.029 %,
    // 0.034 %, 0.023 %; against the wrong roughness 5–18 %. mirror: two f16 roundings; fis: the noise of 256 rotated
    // samples plus the lod-bias blur; integrate: exact up to the 64² source mip and the centre-Jacobian solid angle.
    smooth.levels.forEach((l, k) => expect(errors[k]).toBeLessThan(l.method === 'fis' ? 1e-2 : 1e-3));
    for (const e of wrong) expect(e).toBeGreaterThan(2e-2);
  });

  it('matches the float64 prefiltered radiance with fis on every level: < 1.5 % up to roughness 0.5, < 5 % at roughness 1', () => {
    expect(smoothFis.levels.map((l) => l.method)).toEqual(['mirror', 'fis', 'fis', 'fis', 'fis']);
    const errors = smoothFis.levels.map((l, k) => probeRmse(smoothFisLevels, k, l.roughness));
    console.log(
      `studio env 64², fis everywhere, vs float64: relative RMSE per level ${errors.map((e) => `${(e * 100).toFixed(3)} %`).join(', ')}`,
    );
    // Measured: 0.032 %, 0.37 %, 0.62 %, 0.90 %, 2.9 %. At roughness 1 the lod-biased reads of the 1²–2² source mips
    // blur even a smooth map by ~3 %: one reason the rough levels are integrated by default.
    errors.forEach((e, k) => expect(e).toBeLessThan([1e-3, 1.5e-2, 1.5e-2, 1.5e-2, 5e-2][k]));
  });

  it("leaves the caller's image untouched and reports zero sanitised texels for a clean map", () => {
    expect(SMOOTH.data).toEqual(SMOOTH_BEFORE);
    expect(smooth.sanitized).toEqual({ nan: 0, inf: 0, negative: 0 });
    expect(smooth.scale).toBe(1);
    expect(smooth.maxRadiance).toBe(SMOOTH_BEFORE.reduce((m, v) => Math.max(m, v), 0));
  });

  it("sanitises a copy: NaN / ±Inf / negative texels are counted and replaced there, never in the caller's image", async () => {
    const rng = mulberry32(3);
    const image = imageOf(32, 16, () => [0.2 + rng(), 0.3, 0.4]);
    const bad: [number, number, number][] = [
      [5, 0, NaN],
      [9, 1, Infinity],
      [10, 2, Infinity],
      [40, 0, -Infinity],
      [77, 1, -2],
      [78, 2, -1e-9],
      [100, 0, NaN],
    ];
    for (const [t, c, v] of bad) image.data[t * 3 + c] = v;
    image.data[200 * 3] = NaN; // one texel with a NaN and a negative: counts once in each
    image.data[200 * 3 + 1] = -1;
    const bits = Uint32Array.from(new Uint32Array(image.data.buffer));
    const want = sanitizeRadiance(Float32Array.from(image.data));
    expect(want).toEqual({ nan: 3, inf: 3, negative: 3 });
    const { env } = await build(image, { baseSize: 16, levelCount: 3, samples: 16, integrateSourceSize: 16 });
    try {
      expect(new Uint32Array(image.data.buffer)).toEqual(bits); // bit for bit, NaN payloads included
      expect(env.sanitized).toEqual(want);
      for (const level of await readLevels(env)) for (const v of level) expect(Number.isFinite(v) && v >= 0).toBe(true);
    } finally {
      env.destroy();
    }
  });
});
