import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import {
  buildEnvironmentMaps,
  destroyEnvironmentMaps,
  type EnvironmentMaps,
  type ShadingMode,
} from '../../src/ibl/environment.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';

let device: GPUDevice;
const created: string[] = [];
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('environment maps'));
  // Record every texture the build makes, by label.
  const createTexture = device.createTexture.bind(device);
  device.createTexture = (descriptor: GPUTextureDescriptor) => {
    created.push(descriptor.label ?? '(no label)');
    return createTexture(descriptor);
  };
});
afterAll(() => device?.destroy());

const image: HdrImage = { width: 32, height: 16, data: new Float32Array(32 * 16 * 3).fill(0.5) };
const options = { reference: { baseSize: 16 }, studio: { baseSize: 16, samples: 16 } };

async function texturesFor(mode: ShadingMode): Promise<string[]> {
  created.length = 0;
  const maps = await withErrorScopes(device, `${mode} maps`, () => buildEnvironmentMaps(device, image, mode, options));
  await device.queue.onSubmittedWorkDone();
  expect(maps.mode).toBe(mode);
  destroyEnvironmentMaps(maps);
  return [...created];
}

describe('environment maps per shading mode', () => {
  it('builds only the reference profile (and the LUT once) in reference mode', async () => {
    const made = await texturesFor('reference');
    expect(made).toContain('ReferenceEnvironment.texture');
    expect(made).toContain('BrdfLut.texture');
    expect(made.filter((l) => l.startsWith('StudioEnvironment'))).toEqual([]);
    expect(made.some((l) => /irradiance/i.test(l))).toBe(false);
  });

  it('builds only the studio profile in studio mode, reusing the device LUT', async () => {
    const made = await texturesFor('studio');
    expect(made).toContain('StudioEnvironment.level0');
    expect(made.filter((l) => l.startsWith('ReferenceEnvironment'))).toEqual([]);
    expect(made).not.toContain('BrdfLut.texture'); // built once per device, by the first mode
    expect(made.some((l) => /irradiance/i.test(l))).toBe(false);
  });

  it.each(['reference', 'studio'] as const)(
    '%s: lets the cube go once built (the shading reads the atlas), unless keepCube',
    async (mode) => {
      const destroyed = new Set<string>();
      const createTexture = device.createTexture;
      device.createTexture = (descriptor: GPUTextureDescriptor) => {
        const t = createTexture(descriptor);
        const destroy = t.destroy.bind(t);
        t.destroy = () => {
          destroyed.add(descriptor.label ?? '(no label)');
          destroy();
        };
        return t;
      };
      try {
        const cube = mode === 'reference' ? 'ReferenceEnvironment.texture' : 'StudioEnvironment.level0';
        const atlas = mode === 'reference' ? 'ReferenceEnvironment.atlas' : 'StudioEnvironment.atlas';
        // The studio profile's levels are one texture each (their own face sizes): level 0 stands for them.
        const cubeOf = (maps: EnvironmentMaps) =>
          maps.mode === 'reference' ? maps.environment.texture : (maps.environment.levelTextures?.[0] ?? null);
        const dropped = await withErrorScopes(device, `${mode} maps`, () =>
          buildEnvironmentMaps(device, image, mode, options),
        );
        const kept = await withErrorScopes(device, `${mode} maps, cube kept`, () =>
          buildEnvironmentMaps(device, image, mode, { ...options, keepCube: true }),
        );
        await device.queue.onSubmittedWorkDone();
        await new Promise((r) => setTimeout(r, 0));
        expect(cubeOf(dropped)).toBeNull();
        expect(destroyed.has(cube)).toBe(true);
        expect(destroyed.has(atlas)).toBe(false);
        expect(cubeOf(kept)).not.toBeNull();
        expect(cubeOf(kept)!.label).toBe(cube);
        destroyed.clear();
        destroyEnvironmentMaps(dropped);
        destroyEnvironmentMaps(kept);
        expect(destroyed.has(cube)).toBe(true);
      } finally {
        device.createTexture = createTexture;
      }
    },
  );

  it('hands out the same LUT texture for both modes', () => {
    const a = buildEnvironmentMaps(device, image, 'reference', options);
    const b = buildEnvironmentMaps(device, image, 'studio', options);
    expect(a.brdfLut).toBe(b.brdfLut);
    destroyEnvironmentMaps(a);
    destroyEnvironmentMaps(b);
  });
});
