import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';
import { cubeProbes } from '../../src/ibl/verification/cube-probes.ts';
import { prefilteredRadiance } from '../../src/ibl/verification/prefilter-reference.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import {
  buildStudioEnvironment,
  planStudioEnvironment,
  type StudioEnvironment,
  type StudioEnvironmentOptions,
} from '../../src/ibl/studio-env.ts';
import { equirectPixelSolidAngle } from '../../src/ibl/cube-solid-angle.ts';
import {
  extractBrightPixels,
  ggxLobeNormalization,
  STUDIO_ENV_LIGHT_FLOATS,
  STUDIO_ENV_MAX_LIGHTS,
} from '../../src/ibl/studio-env-lights.ts';

/**
 * The studio build's bright-pixel split (src/ibl/studio-env-lights.ts): the map's brightest pixels are taken out and
 * summed exactly on every filtered level (shaders/ibl/studio-bright-lights.wgsl), the rest is sampled or summed.
 */

function mapOf(width: number, height: number, f: (row: number, col: number) => [number, number, number]): HdrImage {
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < height; r++) for (let c = 0; c < width; c++) data.set(f(r, c), (r * width + c) * 3);
  return { width, height, data };
}

/** A dim, noisy sky with a 2-pixel blue sun of 1e4 and a few hot pixels of 50–500. */
function sunnyMap(width = 256, height = 128): HdrImage {
  const rand = mulberry32(7);
  const hot = new Map<number, number>(
    Array.from({ length: 12 }, () => [Math.floor(rand() * width * height), 50 + 450 * rand()] as [number, number]),
  );
  return mapOf(width, height, (r, c) => {
    if (r === Math.floor(height / 4) && (c === Math.floor(0.59 * width) || c === Math.floor(0.59 * width) + 1))
      return [200, 900, 1e4];
    const h = hot.get(r * width + c);
    if (h !== undefined) return [h, 0.8 * h, 0.5 * h];
    const sky = 0.05 + 0.6 * Math.max(0, Math.cos((Math.PI * (r + 0.5)) / height));
    return [sky * (0.9 + 0.2 * rand()), sky, sky * 1.3];
  });
}

describe('extractBrightPixels (CPU)', () => {
  it('splits the map exactly: residual + excess / Ω gives every pixel back, and the residual never exceeds the threshold', () => {
    const map = sunnyMap();
    const split = extractBrightPixels(map, { maxCount: 8 });
    expect(split.count).toBe(8);
    expect(split.lights.length).toBe(8 * STUDIO_ENV_LIGHT_FLOATS);
    const back = Float64Array.from(split.residual.data);
    for (let k = 0; k < split.count; k++) {
      const o = k * STUDIO_ENV_LIGHT_FLOATS;
      const d = [split.lights[o], split.lights[o + 1], split.lights[o + 2]];
      // Find the light's pixel from its direction (the centre of exactly one pixel).
      let found = -1;
      for (let r = 0; r < map.height && found < 0; r++) {
        for (let c = 0; c < map.width; c++) {
          const p = equirectPixelDirection(r, c, map.width, map.height);
          if (Math.abs(p[0] - d[0]) + Math.abs(p[1] - d[1]) + Math.abs(p[2] - d[2]) < 1e-6) {
            found = r * map.width + c;
            break;
          }
        }
      }
      expect(found).toBeGreaterThanOrEqual(0);
      expect(split.pixels[k]).toBe(found);
      for (let ch = 0; ch < 3; ch++) expect(split.original[3 * k + ch]).toBe(map.data[3 * found + ch]);
      const omega = equirectPixelSolidAngle(Math.floor(found / map.width), map.width, map.height);
      for (let ch = 0; ch < 3; ch++) back[3 * found + ch] += split.lights[o + 4 + ch] / omega;
    }
    for (let i = 0; i < back.length; i++)
      expect(Math.abs(back[i] - map.data[i])).toBeLessThanOrEqual(1e-9 * Math.max(1, map.data[i]) * 1e3);
    for (let i = 0; i < split.residual.data.length; i++)
      expect(split.residual.data[i]).toBeLessThanOrEqual(Math.fround(split.threshold));
    // The build patches only the lights' pixels into the uploaded map: every other pixel must be unchanged.
    const lightPixels = new Set(split.pixels);
    for (let i = 0; i < map.width * map.height; i++) {
      if (lightPixels.has(i)) continue;
      for (let ch = 0; ch < 3; ch++) expect(split.residual.data[3 * i + ch]).toBe(map.data[3 * i + ch]);
    }
    expect(split.energyShare).toBeGreaterThan(0.3);
    expect(split.energyShare).toBeLessThan(1);
  });

  it('takes exactly the brightest pixels by their largest channel, brightest first, ties broken by pixel index', () => {
    const map = sunnyMap();
    const peak = (i: number) => Math.max(map.data[3 * i], map.data[3 * i + 1], map.data[3 * i + 2]);
    const order = Array.from({ length: map.width * map.height }, (_, i) => i).sort(
      (a, b) => peak(b) - peak(a) || a - b,
    );
    const split = extractBrightPixels(map, { maxCount: 5 });
    const want = order
      .slice(0, 5)
      .map((i) => equirectPixelDirection(Math.floor(i / map.width), i % map.width, map.width, map.height));
    for (let k = 0; k < 5; k++)
      for (let c = 0; c < 3; c++) expect(split.lights[k * STUDIO_ENV_LIGHT_FLOATS + c]).toBeCloseTo(want[k][c], 6);
    expect(split.threshold).toBe(peak(order[5]));
    // The two sun pixels have the same value: the lower index comes first.
    expect(split.lights[2]).toBeCloseTo(equirectPixelDirection(32, 151, map.width, map.height)[2], 6);
  });

  it('takes nothing from a map without outliers (constant, or a smooth sky): the build then has no light pass', () => {
    for (const map of [mapOf(64, 32, () => [2, 1, 0.5]), mapOf(64, 32, (r) => [1 + r / 32, 1, 1])]) {
      const split = extractBrightPixels(map);
      expect(split.count).toBe(0);
      expect(split.threshold).toBe(Infinity);
      expect(Array.from(split.residual.data)).toEqual(Array.from(map.data));
    }
    // A plateau of more equal pixels than fit is smooth at that size too: none is above the (count + 1)-th.
    const plateau = extractBrightPixels(
      mapOf(64, 32, (r, c) => (r < 10 ? [1000, 1000, 1000] : [0.1, 0.1, 0.1])),
      { maxCount: 16 },
    );
    expect(plateau.count).toBe(0);
  });

  it("gives the same split in place (the build's own copy becomes the residual, no second copy of the map)", () => {
    const map = sunnyMap(64, 32);
    const copy = extractBrightPixels(map, { maxCount: 8 });
    const own = { ...map, data: Float32Array.from(map.data) };
    const inPlace = extractBrightPixels(own, { maxCount: 8, inPlace: true });
    expect(inPlace.residual.data).toBe(own.data);
    expect(Array.from(inPlace.residual.data)).toEqual(Array.from(copy.residual.data));
    expect(Array.from(inPlace.lights)).toEqual(Array.from(copy.lights));
    expect(inPlace.count).toBe(copy.count);
  });

  it('rejects light counts outside [0, 256] and contrasts below 1 with a RangeError; 0 lights is allowed', () => {
    const map = sunnyMap(32, 16);
    expect(extractBrightPixels(map, { maxCount: 0 }).count).toBe(0);
    expect(() => extractBrightPixels(map, { maxCount: STUDIO_ENV_MAX_LIGHTS + 1 })).toThrow(RangeError);
    expect(() => extractBrightPixels(map, { maxCount: 1.5 })).toThrow(RangeError);
    expect(() => extractBrightPixels(map, { minContrast: 0.5 })).toThrow(RangeError);
    expect(() => extractBrightPixels(map, { minContrast: Number.NaN })).toThrow(RangeError);
  });
});

describe('ggxLobeNormalization: W(α²) = ∫ max(n·l, 0) D_GGX(h) dl', () => {
  /** Brute force over θ of l (φ symmetric): ∫ cosθ · D(θ/2) · 2π sinθ dθ on a fine midpoint grid. */
  const bruteForce = (a: number): number => {
    const steps = 400_000;
    let s = 0;
    for (let k = 0; k < steps; k++) {
      const th = ((k + 0.5) / steps) * (Math.PI / 2);
      const nl = Math.cos(th);
      const d = 0.5 * (1 - nl) + 0.5 * (1 + nl) * a;
      s += nl * (a / (Math.PI * d * d)) * 2 * Math.PI * Math.sin(th);
    }
    return (s * Math.PI) / 2 / steps;
  };

  it.each([1e-4, 3.2e-4, 0.0074, 0.0625, 0.3, 0.5, 0.51, 0.8, 1])('matches a brute-force integral at α² = %d', (a) => {
    expect(Math.abs(ggxLobeNormalization(a) / bruteForce(a) - 1)).toBeLessThan(2e-4);
  });

  it('is 1 at α = 1 (D = 1/π), tends to 4 as α → 0, is continuous where its two forms meet, and rejects α² outside (0, 1]', () => {
    expect(ggxLobeNormalization(1)).toBeCloseTo(1, 6);
    expect(ggxLobeNormalization(1e-12)).toBeCloseTo(4, 6);
    expect(Math.abs(ggxLobeNormalization(0.5) / ggxLobeNormalization(0.5 + 1e-9) - 1)).toBeLessThan(1e-6);
    for (const bad of [0, -1, 1.5, Number.NaN]) expect(() => ggxLobeNormalization(bad)).toThrow(RangeError);
  });
});

describe('studio build with bright pixels (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  const MAP = sunnyMap(512, 256);
  const BASE: StudioEnvironmentOptions = { baseSize: 64, samples: 32, integrateFrom: 2, integrateSourceSize: 16 };
  const built: StudioEnvironment[] = [];
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('studio-env-lights'));
  }, 60_000);
  afterAll(() => {
    for (const e of built) e.destroy();
    device?.destroy();
  });

  const build = async (image: HdrImage, options: StudioEnvironmentOptions) => {
    const env = await withErrorScopes(device, 'studio env build', () => buildStudioEnvironment(device, image, options));
    built.push(env);
    return env;
  };
  /** Relative RMSE of each filtered level at 32 probes against the float64 reference. */
  const levelErrors = async (env: StudioEnvironment, image: HdrImage) => {
    const out: number[] = [];
    for (const l of env.levels.slice(1)) {
      const data = await readHalfTextureLevel(device, env.levelTextures[l.level], 4, 0);
      let num = 0,
        den = 0;
      for (const p of cubeProbes(l.size, 32)) {
        const want = prefilteredRadiance(image, p.direction, l.roughness);
        const o = ((p.face * l.size + p.y) * l.size + p.x) * 4;
        for (let c = 0; c < 3; c++) {
          num += (data[o + c] / env.scale - want[c]) ** 2;
          den += want[c] ** 2;
        }
      }
      out.push(Math.sqrt(num / den));
    }
    return out;
  };

  it('brings every filtered level of a sunny map within 2 % of float64 at 32 samples, where the map sampled whole is off by far more', async () => {
    const lit = await build(MAP, BASE);
    const unlit = await build(MAP, { ...BASE, lights: 0 });
    expect(lit.lights).toBeGreaterThan(2);
    expect(unlit.lights).toBe(0);
    const litErr = await levelErrors(lit, MAP);
    const unlitErr = await levelErrors(unlit, MAP);
    console.log(
      `sunny ${MAP.width}×${MAP.height} map, 64² base, 32 samples: ${lit.lights} lights (${(100 * lit.lightEnergyShare).toFixed(1)} % of the energy); ` +
        `relative RMSE per filtered level with lights ${litErr.map((e) => `${(100 * e).toFixed(2)} %`).join(' / ')}, without ${unlitErr.map((e) => `${(100 * e).toFixed(2)} %`).join(' / ')}`,
    );
    // Level 1 (α = 0.018, a lobe about one equirect pixel wide) carries the point-versus-bilinear difference of the sun.
    litErr.forEach((e) => expect(e).toBeLessThan(0.02));
    // Without the split the same schedule misses the bound by far (the sun's fireflies): the bound separates them.
    expect(Math.max(...unlitErr)).toBeGreaterThan(0.05);
  }, 120_000);

  it('keeps level 0 (the mirror) the whole map: the sun is in it at full strength', async () => {
    const env = await build(MAP, BASE);
    const size = env.levels[0].size;
    const data = await readHalfTextureLevel(device, env.levelTextures[0], 4, 0);
    let max = 0;
    for (let i = 2; i < data.length; i += 4) max = Math.max(max, data[i] / env.scale);
    // The 2-pixel sun resampled bilinearly into 64² texels (each about 2.8 equirect pixels wide) keeps a good part of its 1e4.
    expect(max).toBeGreaterThan(1000);
    expect(max).toBeLessThanOrEqual(1e4 * (1 + 1e-3));
    expect(size).toBe(64);
  }, 60_000);

  it('gives the same levels when its stages are recorded again (the stage timers repeat them): the mirror keeps the sun', async () => {
    const once = await build(MAP, BASE);
    const plan = planStudioEnvironment(device, MAP, BASE);
    try {
      for (let run = 0; run < 3; run++) {
        const encoder = device.createCommandEncoder();
        for (const stage of plan.stages) stage.encode(encoder);
        device.queue.submit([encoder.finish()]);
      }
      for (const l of once.levels) {
        const want = await readHalfTextureLevel(device, once.levelTextures[l.level], 4, 0);
        const got = await readHalfTextureLevel(device, plan.environment.levelTextures[l.level], 4, 0);
        let worst = 0;
        for (let i = 0; i < want.length; i++) worst = Math.max(worst, Math.abs(got[i] - want[i]));
        expect(worst, `level ${l.level}`).toBe(0);
      }
    } finally {
      plan.release();
      plan.environment.destroy();
    }
  }, 60_000);

  it('uploads the map once: the residual is patched into the same texture (no second equirect-sized texture)', async () => {
    const sizes: number[][] = [];
    const create = device.createTexture.bind(device);
    device.createTexture = (descriptor: GPUTextureDescriptor) => {
      sizes.push(Array.from(descriptor.size as Iterable<number>));
      return create(descriptor);
    };
    try {
      const env = await build(MAP, BASE);
      expect(env.lights).toBeGreaterThan(2);
    } finally {
      device.createTexture = create;
    }
    expect(sizes.filter(([w, h]) => w === MAP.width && h === MAP.height)).toHaveLength(1);
  }, 60_000);
});
