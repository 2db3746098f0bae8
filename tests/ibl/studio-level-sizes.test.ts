// Studio levels of their own face sizes (StudioEnvironmentOptions.levelSizes): the size rule, the level atlas's layout
// (levelAtlasRows / planLevelAtlas, read through the STUDIO_ENV_LEVEL_* prelude tables), and the lookup's hand-made
// mix of the two bracketing levels, linear and geometric, checked on the GPU through the shading pass's own code
// (probeStudioLookup). Small maps: SwiftShader is a CPU.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import {
  levelAtlasRows,
  studioEnvLevelRoughness,
  studioEnvLevels,
  studioEnvLobeSizes,
  studioEnvLod,
  studioEnvWgslConstants,
} from '../../src/ibl/studio-env-levels.ts';
import { cubeAtlasTileOrigin, levelAtlasSize } from '../../src/ibl/cube-atlas.ts';
import {
  buildStudioEnvironment,
  STUDIO_ENV_ACCURATE_OPTIONS,
  type StudioEnvironment,
} from '../../src/ibl/studio-env.ts';
import { probeStudioLookup } from '../../src/ibl/verification/studio-lookup-probe.ts';
import { sphereDirections } from '../../src/ibl/verification/lookup-reference.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { cubeTexelDirection, type CubeFace } from '../../src/ibl/cube-faces.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

/** A map with detail at every scale: random texels over a smooth gradient, and a few hot spots. */
function busyMap(width: number, height: number): HdrImage {
  const rand = mulberry32(19);
  const data = new Float32Array(width * height * 3);
  for (let i = 0; i < width * height; i++) {
    const y = Math.floor(i / width) / height;
    for (let c = 0; c < 3; c++) data[3 * i + c] = 0.2 + y * (c + 1) * 0.3 + rand() * 0.5;
  }
  for (let k = 0; k < 5; k++) {
    const i = Math.floor(rand() * width * height);
    data.fill(60 + 20 * k, 3 * i, 3 * i + 3);
  }
  return { width, height, data };
}

describe('levels per octave (solid-angle spacing)', () => {
  it('puts P levels per doubling of α, and the lookup reads level k at its own roughness', () => {
    for (const p of [1, 2, 3]) {
      const n = 4 * p + 2;
      for (let k = 1; k < n - 1; k++) {
        const a0 = studioEnvLevelRoughness(k, n, 'solid-angle', p) ** 2;
        const a1 = studioEnvLevelRoughness(k + 1, n, 'solid-angle', p) ** 2;
        expect(a1 / a0).toBeCloseTo(2 ** (1 / p), 12);
      }
      expect(studioEnvLevelRoughness(n - 1, n, 'solid-angle', p)).toBe(1);
      for (let k = 0; k < n; k++)
        for (const mapping of ['curve', 'alpha'] as const)
          expect(
            studioEnvLod(studioEnvLevelRoughness(k, n, 'solid-angle', p), n, 'solid-angle', mapping, p),
          ).toBeCloseTo(k, 9);
    }
    expect(() => studioEnvLevels(64, 6, 16, 3, 16, 'solid-angle', undefined, 0)).toThrow(RangeError);
    expect(() => studioEnvWgslConstants(5, 'solid-angle', 'curve', undefined, 'linear', 1.5)).toThrow(RangeError);
  });
});

describe('level sizes', () => {
  it('gives each level 4/α texels (a power of two) within [16, base], the base to level 0', () => {
    expect(studioEnvLobeSizes(256, 11, 'solid-angle', 4)).toEqual([256, 256, 256, 256, 256, 128, 64, 32, 16, 16, 16]);
    expect(studioEnvLobeSizes(512, 8, 'solid-angle', 4)).toEqual([512, 256, 128, 64, 32, 16, 16, 16]);
    // Two levels per doubling of α: α_1 = 2^−3.5 → 4/α = 45 → 64, α_2 = 1/8 → 32, α_3 = 2^−2.5 → 23 → 32, then 16.
    expect(studioEnvLobeSizes(256, 9, 'solid-angle', 4, 16, 2)).toEqual([256, 64, 32, 32, 16, 16, 16, 16, 16]);
    // α = 1 at the last level whatever the spacing: never below the floor.
    for (const spacing of ['perceptual', 'alpha', 'solid-angle'] as const)
      expect(studioEnvLobeSizes(256, 6, spacing).at(-1)).toBe(16);
  });

  it('builds the level table from the given sizes, and rejects sizes that do not fit', () => {
    const sizes = [64, 64, 32, 16, 16, 16];
    const levels = studioEnvLevels(64, 6, 16, 3, 16, 'solid-angle', sizes);
    expect(levels.map((l) => l.size)).toEqual(sizes);
    expect(levels.map((l) => l.roughness)).toEqual(
      Array.from({ length: 6 }, (_, k) => studioEnvLevelRoughness(k, 6, 'solid-angle')),
    );
    expect(levels.map((l) => l.method)).toEqual(['mirror', 'fis', 'fis', 'integrate', 'integrate', 'integrate']);
    expect(studioEnvLevels(64, 6, 16, 3, 16, 'solid-angle', sizes, 2).map((l) => l.roughness)).toEqual(
      Array.from({ length: 6 }, (_, k) => studioEnvLevelRoughness(k, 6, 'solid-angle', 2)),
    );
    // More levels than a halving chain of 64 holds (64 >> 7 = 0) is fine with sizes of their own.
    expect(studioEnvLevels(64, 8, 16, 3, 16, 'solid-angle', [64, 64, 64, 32, 16, 16, 16, 16])).toHaveLength(8);
    expect(() => studioEnvLevels(64, 8, 16, 3, 16, 'solid-angle')).toThrow(RangeError);
    for (const bad of [
      [64, 32, 16],
      [32, 32, 16, 16, 16, 16],
      [64, 128, 16, 16, 16, 16],
      [64, 32, 0, 16, 16, 16],
      [64, 32, 16.5, 16, 16, 16],
    ])
      expect(() => studioEnvLevels(64, 6, 16, 3, 16, 'solid-angle', bad)).toThrow(RangeError);
  });

  it('stacks the levels in atlas rows, the halving chain where cube-atlas.ts puts it', () => {
    expect(levelAtlasRows([256, 128, 64, 32, 16])).toEqual([0, 258, 388, 454, 488]);
    for (let k = 0; k < 5; k++)
      expect(levelAtlasRows([256, 128, 64, 32, 16])[k]).toBe(cubeAtlasTileOrigin(256, k, 0)[1]);
    expect(levelAtlasSize([64, 64, 32, 16, 16])).toEqual({ width: 6 * 66, height: 66 + 66 + 34 + 18 + 18 });
    expect(() => levelAtlasSize([])).toThrow(RangeError);
    const prelude = studioEnvWgslConstants(3, 'solid-angle', 'curve', [64, 32, 16], 'geometric');
    expect(prelude).toContain('const STUDIO_ENV_LEVEL_SIZES = array<u32, 3>(64u, 32u, 16u);');
    expect(prelude).toContain('const STUDIO_ENV_LEVEL_ROWS = array<u32, 3>(0u, 66u, 100u);');
    expect(prelude).toContain('const STUDIO_ENV_LEVEL_BLEND: u32 = 1u;');
    expect(() => studioEnvWgslConstants(3, 'solid-angle', 'curve', [64, 32])).toThrow(RangeError);
  });
});

describe('the accurate preset', () => {
  it('is 19 levels two per doubling of α, 256² down to 16², FIS below α = 1/16 and sums from it, mixed geometrically, the mirror from the equirect with its tail', () => {
    const o = STUDIO_ENV_ACCURATE_OPTIONS;
    const levels = studioEnvLevels(
      256,
      o.levelCount,
      o.samples,
      o.integrateFrom,
      undefined,
      o.spacing,
      o.levelSizes,
      o.levelsPerOctave,
    );
    expect(levels).toHaveLength(19);
    expect(levels.map((l) => l.size)).toEqual([
      256, 256, 256, 256, 256, 256, 256, 256, 128, 128, 64, 64, 32, 32, 16, 16, 16, 16, 16,
    ]);
    for (let k = 2; k < 19; k++)
      expect(levels[k].roughness ** 2 / levels[k - 1].roughness ** 2).toBeCloseTo(Math.SQRT2, 12);
    expect(levels[10].roughness ** 2).toBeCloseTo(1 / 16, 12);
    expect(levels.map((l) => l.method)).toEqual([
      'mirror',
      ...Array<string>(9).fill('fis'),
      ...Array<string>(9).fill('integrate'),
    ]);
    expect(levels.filter((l) => l.method === 'fis').every((l) => l.samples === 256)).toBe(true);
    expect(o.levelBlend).toBe('geometric');
    expect([o.mirrorSource, o.lodMapping]).toEqual(['equirect', 'mirror-tail']);
  });
});

describe('lookup over levels of their own sizes (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  const sizes = [32, 32, 32, 16, 16, 16];
  const options = {
    baseSize: 32,
    levelCount: 6,
    spacing: 'solid-angle',
    levelsPerOctave: 2,
    samples: 32,
    integrateFrom: 3,
    integrateSourceSize: 16,
    levelSizes: sizes,
  } as const;
  let linear: StudioEnvironment;
  let geometric: StudioEnvironment;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('studio-level-sizes'));
    const map = busyMap(128, 64);
    linear = await withErrorScopes(device, 'linear build', () => buildStudioEnvironment(device, map, options));
    geometric = await withErrorScopes(device, 'geometric build', () =>
      buildStudioEnvironment(device, map, { ...options, levelBlend: 'geometric' }),
    );
  }, 120_000);
  afterAll(() => {
    linear?.destroy();
    geometric?.destroy();
    device?.destroy();
  });

  it('keeps one texture per level at its own size, and an atlas that holds them all', () => {
    expect(linear.levelTextures.map((t) => [t.width, t.height, t.depthOrArrayLayers, t.mipLevelCount])).toEqual(
      sizes.map((s) => [s, s, 6, 1]),
    );
    expect([linear.atlas.texture.width, linear.atlas.texture.height]).toEqual([
      levelAtlasSize(sizes).width,
      levelAtlasSize(sizes).height,
    ]);
    expect(linear.levelBlend).toBe('linear');
    expect(linear.levelsPerOctave).toBe(2);
    expect(geometric.levelBlend).toBe('geometric');
  });

  it("reads each level's own texels at that level's roughness (texel centres: the bilinear read is the texel)", async () => {
    for (const env of [linear, geometric])
      for (const l of env.levels) {
        const data = await readHalfTextureLevel(device, env.levelTextures[l.level], 4, 0);
        const texels: { face: CubeFace; x: number; y: number }[] = [];
        for (const face of [0, 2, 5] as const)
          for (const [x, y] of [
            [0, 0],
            [l.size - 1, 3],
            [l.size >> 1, (l.size >> 1) - 1],
          ])
            texels.push({ face, x, y });
        const got = await probeStudioLookup(
          device,
          env,
          texels.map((t) => ({ direction: cubeTexelDirection(t.face, t.x, t.y, l.size), roughness: l.roughness })),
        );
        texels.forEach((t, i) => {
          const at = 4 * ((t.face * l.size + t.y) * l.size + t.x);
          for (let c = 0; c < 3; c++) {
            const want = data[at + c] / env.scale;
            expect(Math.abs(got[3 * i + c] - want)).toBeLessThanOrEqual(2e-3 * Math.max(1, want));
          }
        });
      }
  });

  it('mixes the bracketing levels linearly, or geometrically with levelBlend geometric', async () => {
    const dirs = sphereDirections(24);
    for (const k of [0, 1, 2, 4]) {
      const r0 = studioEnvLevelRoughness(k, 6, 'solid-angle', 2);
      const r1 = studioEnvLevelRoughness(k + 1, 6, 'solid-angle', 2);
      // Half-way in lod: in α for the first interval (linear below level 1), in log2 α above it.
      const mid = k === 0 ? Math.sqrt(r1 ** 2 / 2) : Math.sqrt(r0 * r1);
      for (const env of [linear, geometric]) {
        const at = (roughness: number) =>
          probeStudioLookup(
            device,
            env,
            dirs.map((direction) => ({ direction, roughness })),
          );
        const [lo, hi, got] = [await at(r0), await at(r1), await at(mid)];
        got.forEach((v, i) => {
          const want =
            env.levelBlend === 'geometric'
              ? Math.sqrt(Math.max(lo[i], 1e-6) * Math.max(hi[i], 1e-6))
              : (lo[i] + hi[i]) / 2;
          expect(Math.abs(v - want)).toBeLessThanOrEqual(2e-3 * Math.max(1, want));
        });
      }
    }
  });
});
