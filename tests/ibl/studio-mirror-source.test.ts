// The studio lookup near the mirror (issue 19): the mirror read from the source equirect (mirrorSource 'equirect')
// and the mirror-tail mix below level 1 (lodMapping 'mirror-tail'), checked on the GPU through the shading pass's own
// code (probeStudioLookup) against the bilinear equirect and the weights (α/α_1)² derived again here. Small maps:
// SwiftShader is a CPU.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import {
  STUDIO_ENV_MIRROR_MAX_TEXELS,
  studioEnvLevelRoughness,
  studioEnvLod,
  studioEnvMirrorSources,
  studioEnvWgslConstants,
} from '../../src/ibl/studio-env-levels.ts';
import { buildStudioEnvironment, type StudioEnvironment } from '../../src/ibl/studio-env.ts';
import { prepareStudioSource } from '../../src/ibl/studio-env-source.ts';
import { probeStudioLookup } from '../../src/ibl/verification/studio-lookup-probe.ts';
import { sphereDirections } from '../../src/ibl/verification/lookup-reference.ts';
import { sampleEquirectBilinear } from '../../src/ibl/verification/prefilter-reference.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

/** Detail at the texel scale over a gradient, and a few hot texels that the build takes out as lights. */
function busyMap(width: number, height: number): HdrImage {
  const rand = mulberry32(23);
  const data = new Float32Array(width * height * 3);
  for (let i = 0; i < width * height; i++) {
    const y = Math.floor(i / width) / height;
    for (let c = 0; c < 3; c++) data[3 * i + c] = 0.2 + y * (c + 1) * 0.3 + rand() * 0.8;
  }
  for (let k = 0; k < 6; k++) {
    const i = Math.floor(rand() * width * height);
    data.fill(200 + 50 * k, 3 * i, 3 * i + 3);
  }
  return { width, height, data };
}

describe('mirror-tail lod mapping (CPU twin)', () => {
  it('is the curve from level 1 on, and (α/α_1)² of level 1 below it', () => {
    for (const [n, spacing, p] of [
      [5, 'perceptual', 1],
      [14, 'solid-angle', 2],
    ] as const) {
      const a1 = studioEnvLevelRoughness(1, n, spacing, p) ** 2;
      for (const r of [0, 0.01, 0.03, 0.06, 0.1, Math.sqrt(a1) * 0.999]) {
        const want = (r * r) / a1;
        expect(studioEnvLod(r, n, spacing, 'mirror-tail', p)).toBeCloseTo(want * want, 12);
      }
      for (const r of [Math.sqrt(a1), 0.3, 0.55, 0.8, 1])
        expect(studioEnvLod(r, n, spacing, 'mirror-tail', p)).toBe(studioEnvLod(r, n, spacing, 'curve', p));
    }
    expect(studioEnvWgslConstants(5, 'perceptual', 'mirror-tail')).toContain('const STUDIO_ENV_LOD_MAPPING: u32 = 2u;');
  });

  it('names the mirror source in the prelude and swaps the mirror read only for the equirect', () => {
    expect(studioEnvWgslConstants(5)).toContain('const STUDIO_ENV_MIRROR_SOURCE: u32 = 0u;');
    const prelude = studioEnvWgslConstants(5, 'perceptual', 'curve', undefined, 'linear', 1, 'equirect');
    expect(prelude).toContain('const STUDIO_ENV_MIRROR_SOURCE: u32 = 1u;');
    expect(studioEnvMirrorSources('cube')).toEqual({});
    expect(Object.keys(studioEnvMirrorSources('equirect'))).toEqual(['common/studio-env-mirror.wgsl']);
    expect(() => studioEnvWgslConstants(5, 'perceptual', 'curve', undefined, 'linear', 1, 'sphere' as 'cube')).toThrow(
      RangeError,
    );
  });
});

describe('mirror from the source equirect (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  const map = busyMap(96, 48);
  const options = { baseSize: 32, samples: 32, integrateSourceSize: 16, lights: 4 } as const;
  let cube: StudioEnvironment;
  let equirect: StudioEnvironment;
  let tail: StudioEnvironment;
  let tailGeometric: StudioEnvironment;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('studio-mirror-source'));
    const build = (o: Parameters<typeof buildStudioEnvironment>[2]) =>
      withErrorScopes(device, 'build', () => buildStudioEnvironment(device, map, { ...options, ...o }));
    cube = await build({});
    equirect = await build({ mirrorSource: 'equirect' });
    tail = await build({ mirrorSource: 'equirect', lodMapping: 'mirror-tail' });
    tailGeometric = await build({
      mirrorSource: 'equirect',
      lodMapping: 'mirror-tail',
      levelCount: 6,
      spacing: 'solid-angle',
      levelsPerOctave: 2,
      levelBlend: 'geometric',
      integrateFrom: 3,
      levelSizes: [32, 32, 32, 16, 16, 16],
    });
  }, 180_000);
  afterAll(() => {
    for (const e of [cube, equirect, tail, tailGeometric]) e?.destroy();
    device?.destroy();
  });

  it('keeps the source on the GPU only for the equirect mirror', () => {
    expect(cube.mirrorSource).toBe('cube');
    expect(cube.mirrorTexture).toBeNull();
    expect(equirect.mirrorSource).toBe('equirect');
    expect([equirect.mirrorTexture?.width, equirect.mirrorTexture?.height]).toEqual([96, 48]);
    expect(equirect.lights).toBe(4);
    expect(STUDIO_ENV_MIRROR_MAX_TEXELS).toBeGreaterThanOrEqual(2048 * 1024);
  });

  it("reads the mirror as the bilinear source, its lights included, where the cube's level 0 resamples it", async () => {
    const source = prepareStudioSource(map);
    const unscaled = { ...source.image, data: source.image.data.map((v) => v / source.scale) };
    const dirs = sphereDirections(200);
    const want = dirs.map((d) => sampleEquirectBilinear(unscaled, d));
    const rel = (got: Float32Array) => {
      let num = 0,
        den = 0;
      want.forEach((w, i) =>
        w.forEach((x, c) => {
          num += (got[3 * i + c] - x) ** 2;
          den += x * x;
        }),
      );
      return Math.sqrt(num / den);
    };
    const at = (env: StudioEnvironment) =>
      probeStudioLookup(
        device,
        env,
        dirs.map((direction) => ({ direction, roughness: 0 })),
      );
    const fromEquirect = await at(equirect);
    // f16 storage (11 significant bits) is all that is left.
    expect(rel(fromEquirect)).toBeLessThan(1e-3);
    expect(rel(await at(cube))).toBeGreaterThan(20 * rel(fromEquirect));
    // The hot texels, read at their centres: the lights were put back after the residual's pass.
    const { width, height } = map;
    for (let k = 0; k < width * height; k++) {
      if (map.data[3 * k] < 200) continue;
      const d = equirectPixelDirection(Math.floor(k / width), k % width, width, height);
      const [got] = await probeStudioLookup(device, equirect, [{ direction: d, roughness: 0 }]);
      expect(Math.abs(got - map.data[3 * k]) / map.data[3 * k]).toBeLessThan(1e-3);
    }
  });

  it('mixes (α/α_1)² of level 1 into the mirror below level 1, linearly whatever the blend', async () => {
    const dirs = sphereDirections(24);
    for (const env of [tail, tailGeometric]) {
      const n = env.levels.length;
      const r1 = env.levels[1].roughness;
      const read = (roughness: number) =>
        probeStudioLookup(
          device,
          env,
          dirs.map((direction) => ({ direction, roughness })),
        );
      const [mirror, level1] = [await read(0), await read(r1)];
      for (const f of [0.3, 0.6, 0.9]) {
        const r = f * r1;
        const t = ((r * r) / (r1 * r1)) ** 2;
        const got = await read(r);
        got.forEach((v, i) => {
          const want = (1 - t) * mirror[i] + t * level1[i];
          expect(Math.abs(v - want)).toBeLessThanOrEqual(2e-3 * Math.max(1, want));
        });
      }
      expect(n).toBeGreaterThan(2);
    }
  });
});
