// The studio shading pass with the mirror read from the source equirect (mirrorSource 'equirect', issue 19): the pass
// binds the environment's kept equirect and its lookup reads it at r = 0. On an empty G-buffer (α = 0, normal 0) the
// `env` view shows the lookup along the camera ray at roughness 0, which is then the same bilinear read of the same
// texture as the sky background: the two views must agree, where the cube's level 0 (resampled) does not.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { buildStudioEnvironment, type StudioEnvironment } from '../../src/ibl/studio-env.ts';
import { environmentRotation } from '../../src/ibl/environment-rotation.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { cameraMatrices } from '../../src/render/camera.ts';
import { GBUFFER_FORMATS } from '../../src/render/gbuffer-pass.ts';
import { StudioShadePass, type StudioShadeFrame } from '../../src/render/studio-shade-pass.ts';
import type { DebugView } from '../../src/render/shade-pass.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

const W = 32,
  H = 16;

/** Texel-scale detail (what a second resampling blurs) over a gradient. */
function detailedMap(width: number, height: number): HdrImage {
  const rand = mulberry32(31);
  const data = new Float32Array(width * height * 3);
  for (let i = 0; i < width * height; i++)
    for (let c = 0; c < 3; c++) data[3 * i + c] = 0.05 + 0.4 * rand() + (0.1 * c * Math.floor(i / width)) / height;
  return { width, height, data };
}

describe('studio shading pass with the equirect mirror (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  let pass: StudioShadePass;
  let target: GPUTexture;
  let gbuffer: GPUTexture[];
  let lut: GPUTexture;
  let cube: StudioEnvironment;
  let equirect: StudioEnvironment;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('studio-shade-mirror'));
    pass = new StudioShadePass(device, 'rgba16float');
    target = device.createTexture({
      label: 'studio-shade-mirror.target',
      size: [W, H],
      format: 'rgba16float',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    // New textures read as zero: α = 0 and a zero normal everywhere, so R is the camera ray.
    gbuffer = (['base', 'normal', 'albedo', 'surface'] as const).map((name) =>
      device.createTexture({
        label: `studio-shade-mirror.${name}`,
        size: [W, H],
        format: GBUFFER_FORMATS[name],
        usage: GPUTextureUsage.TEXTURE_BINDING,
      }),
    );
    // Neither view reads the LUT's values (α = 0): any rg16float texture binds.
    lut = device.createTexture({
      label: 'studio-shade-mirror.lut',
      size: [4, 4],
      format: 'rg16float',
      usage: GPUTextureUsage.TEXTURE_BINDING,
    });
    const map = detailedMap(64, 32);
    const options = { baseSize: 32, samples: 16, integrateSourceSize: 16 } as const;
    cube = await withErrorScopes(device, 'cube build', () => buildStudioEnvironment(device, map, options));
    equirect = await withErrorScopes(device, 'equirect build', () =>
      buildStudioEnvironment(device, map, { ...options, mirrorSource: 'equirect', lodMapping: 'mirror-tail' }),
    );
  }, 120_000);
  afterAll(() => {
    for (const t of [target, lut, ...(gbuffer ?? [])]) t?.destroy();
    cube?.destroy();
    equirect?.destroy();
    pass?.destroy();
    device?.destroy();
  });

  const frame = (background: StudioShadeFrame['background']): StudioShadeFrame => {
    const m = cameraMatrices(
      { eye: [0, 0, 0], target: [0.3, 0.2, -1], up: [0, 1, 0], fovyDeg: 100, width: W, height: H },
      0.01,
      10,
    );
    return {
      view: m.view,
      cameraPosition: [0, 0, 0],
      focal: m.focal,
      width: W,
      height: H,
      environmentRotation: environmentRotation({ up: 'y', yaw: 0.4 }),
      background,
      exposureEv: 0,
      intensity: 1,
      toneMap: 'linear',
    };
  };

  const render = async (env: StudioEnvironment, view: DebugView, sky: GPUTexture | null): Promise<Float32Array> => {
    await withErrorScopes(device, `shade ${view}`, () => {
      const encoder = device.createCommandEncoder();
      pass.encode(
        encoder,
        target.createView(),
        {
          gbuffer: gbuffer.map((t) => t.createView()),
          environment: env,
          brdfLut: lut,
          ...(sky ? { sky: sky.createView() } : {}),
        },
        frame(sky ? 'environment' : [1, 1, 1]),
        view,
      );
      device.queue.submit([encoder.finish()]);
    });
    return readHalfTextureLevel(device, target, 4, 0);
  };

  it("shows the sky's own texel values in a mirror, where the cube's level 0 does not", async () => {
    const sky = await render(equirect, 'shaded', equirect.mirrorTexture);
    const fromEquirect = await render(equirect, 'env', null);
    const fromCube = await render(cube, 'env', null);
    let worstEquirect = 0,
      worstCube = 0;
    for (let i = 0; i < W * H; i++)
      for (let c = 0; c < 3; c++) {
        worstEquirect = Math.max(worstEquirect, Math.abs(fromEquirect[4 * i + c] - sky[4 * i + c]));
        worstCube = Math.max(worstCube, Math.abs(fromCube[4 * i + c] - sky[4 * i + c]));
      }
    // Both are f16 values of the same read (a few ulps at most, near 0.5); the resampled cube is off by far more.
    expect(worstEquirect).toBeLessThan(2e-3);
    expect(worstCube).toBeGreaterThan(0.02);
  }, 120_000);
});
