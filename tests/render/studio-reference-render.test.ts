// Studio mode on the GPU (G-buffer + studio shading pass, the environment built by the studio profile) against the
// float64 studio reference (tests/support/studio-reference.ts: continuous GGX integral, EOTF, LUT, exposure, PBR
// Neutral / ACES, OETF), on the chrome sphere at a roughness sweep (material override, reflectance 1) and on the
// product scene with its own materials. The G-buffer sums come from the float64 CPU reference renderer
// (tests/render/cpu-reference/), the LUT's (A, B) from the GPU's own LUT texels (its accuracy is ibl-report's).
// Small and cheap: 64×64 frames, sunset.hdr box-filtered to 128×64 so a 64² studio cube resolves it.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { RelitRenderer } from '../../src/render/relit-renderer.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { buildEnvironmentMaps, type EnvironmentMaps } from '../../src/ibl/environment.ts';
import { environmentRotation, rotateDirection } from '../../src/ibl/environment-rotation.ts';
import { BRDF_LUT_SIZE } from '../../src/ibl/brdf-lut.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { renderReferenceCpu } from './cpu-reference/index.ts';
import { psnr } from './image-metrics.ts';
import { ggxPrefiltered, studioPixel, type StudioDisplay, type V3 } from '../support/studio-reference.ts';

const repo = resolve(import.meta.dirname, '../..');
const SIZE = 64;
const SAMPLES = 512;
const BACKGROUND: V3 = [1, 1, 1];
let device: GPUDevice;
let image: HdrImage;
let maps: EnvironmentMaps;
let lut: Float32Array;

/** Box-filters an equirect by `f` in each axis. */
function downsample(src: HdrImage, f: number): HdrImage {
  const width = src.width / f,
    height = src.height / f;
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < src.height; r++)
    for (let c = 0; c < src.width; c++)
      for (let k = 0; k < 3; k++)
        data[3 * (Math.floor(r / f) * width + Math.floor(c / f)) + k] +=
          src.data[3 * (r * src.width + c) + k] / (f * f);
  return { width, height, data };
}

beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('studio reference render'));
  image = downsample(decodeRgbe(new Uint8Array(readFileSync(join(repo, 'public/hdri/sunset.hdr')))), 4);
  maps = buildEnvironmentMaps(device, image, 'studio', { studio: { baseSize: 64 } });
  lut = await readHalfTextureLevel(device, maps.brdfLut, 2, 0);
}, 300_000);
afterAll(() => device?.destroy());

/** The LUT as a linear, clamp-to-edge sampler reads it (texel centres at (i + ½)/n). */
function lutLookup(nov: number, rough: number): [number, number] {
  const n = BRDF_LUT_SIZE;
  const x = Math.min(n - 1, Math.max(0, nov * n - 0.5)),
    y = Math.min(n - 1, Math.max(0, rough * n - 0.5));
  const x0 = Math.floor(x),
    y0 = Math.floor(y),
    x1 = Math.min(n - 1, x0 + 1),
    y1 = Math.min(n - 1, y0 + 1);
  const tx = x - x0,
    ty = y - y0;
  const at = (c: number, r: number, k: number) => lut[(r * n + c) * 2 + k];
  return [0, 1].map(
    (k) =>
      (at(x0, y0, k) * (1 - tx) + at(x1, y0, k) * tx) * (1 - ty) + (at(x0, y1, k) * (1 - tx) + at(x1, y1, k) * tx) * ty,
  ) as [number, number];
}

function loadScene(name: string): SplatCloud {
  return parsePly(encodePly(SCENES.find((s) => s.name === name)!.build())).cloud;
}

/** A camera framing the scene's bounds from the front and a little above (along its up axis). */
function frame(cloud: SplatCloud, up: 'y' | 'z'): PinholeCamera {
  const lo = [Infinity, Infinity, Infinity],
    hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < cloud.count; i++)
    for (let a = 0; a < 3; a++) {
      lo[a] = Math.min(lo[a], cloud.positions[i * 3 + a]);
      hi[a] = Math.max(hi[a], cloud.positions[i * 3 + a]);
    }
  const c = lo.map((l, a) => (l + hi[a]) / 2) as [number, number, number];
  const r = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2;
  const d = (r / Math.tan((20 * Math.PI) / 180)) * 1.05;
  const eye: [number, number, number] =
    up === 'y'
      ? [c[0] + 0.35 * d, c[1] + 0.3 * d, c[2] + 0.88 * d]
      : [c[0] + 0.35 * d, c[1] - 0.88 * d, c[2] + 0.3 * d];
  return { eye, target: c, up: up === 'y' ? [0, 1, 0] : [0, 0, 1], fovyDeg: 40, width: SIZE, height: SIZE };
}

interface Shot {
  readonly scene: string;
  readonly up: 'y' | 'z';
  readonly yawDeg: number;
  readonly display: StudioDisplay;
  /** Uniform material (reflectance, roughness), or the scene's own. */
  readonly override?: { readonly reflectance: number; readonly roughness: number };
}

async function psnrOf(shot: Shot): Promise<number> {
  const cloud = loadScene(shot.scene);
  const camera = frame(cloud, shot.up);
  const orientation = { up: shot.up, yaw: (shot.yawDeg * Math.PI) / 180 };
  const far = 2 * Math.hypot(...camera.eye.map((e, a) => e - camera.target[a]));
  const { splats } = uploadSortedScene(device, cloud, camera);
  const renderer = new RelitRenderer(device, splats, maps, 'rgba8unorm', { gbuffer: 'precise' });
  const output = device.createTexture({
    size: [SIZE, SIZE],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  await withErrorScopes(device, `studio ${shot.scene}`, () =>
    renderer.render({
      camera,
      orientation,
      settings: {
        view: 'shaded',
        background: BACKGROUND,
        depthFar: far,
        exposureEv: shot.display.exposureEv,
        toneMap: shot.display.toneMap,
        materialOverride: shot.override ?? null,
      },
      orderVersion: 1,
      output,
    }),
  );
  const gpu = await readRgba8Texture(device, output);
  renderer.destroy();
  output.destroy();
  splats.destroy();

  // The G-buffer sums, R and n·v from the float64 CPU renderer; everything after them from the studio reference.
  const g = renderReferenceCpu(cloud, camera, { light: () => [0, 0, 0], lut: () => [0, 0], background: BACKGROUND });
  const m = environmentRotation(orientation);
  const want = new Float64Array(SIZE * SIZE * 3);
  for (let i = 0; i < SIZE * SIZE; i++) {
    const alpha = g.alpha[i];
    const refl = shot.override ? shot.override.reflectance * alpha : g.reflectance[i];
    const rough = shot.override ? shot.override.roughness * alpha : g.roughness[i];
    const r: V3 = [g.reflDir[3 * i], g.reflDir[3 * i + 1], g.reflDir[3 * i + 2]];
    const light: V3 =
      alpha > 0 ? ggxPrefiltered(image, rotateDirection(m, r), Math.min(1, Math.max(0, rough)), SAMPLES) : [0, 0, 0];
    const px = studioPixel(
      {
        alpha,
        base: [g.base[3 * i], g.base[3 * i + 1], g.base[3 * i + 2]],
        albedo: [g.albedo[3 * i], g.albedo[3 * i + 1], g.albedo[3 * i + 2]],
        refl,
        rough,
        light,
        fg: lutLookup(Math.min(1, Math.max(0, g.nDotV[i])), Math.min(1, Math.max(0, rough))),
      },
      shot.display,
    );
    want.set(px, 3 * i);
  }
  const r = psnr(gpu, want);
  expect(r.nonFinite).toBe(0);
  return r.psnr;
}

const NEUTRAL: StudioDisplay = { exposureEv: 0, toneMap: 'neutral', background: BACKGROUND };

describe('studio mode on the GPU against the float64 studio reference (64×64, sunset.hdr at 128×64)', () => {
  // Thresholds: this run's figures less about 2 dB. The glossy rows between the levels (0.05, 0.6) are the
  // lowest: the lookup's mix of two levels, which bench/README.md ("lookup") measures at every roughness.
  it.each([
    [0, 45],
    [0.05, 38],
    [0.15, 42],
    [0.3, 47],
    [0.6, 39],
    [1, 41],
  ])(
    'the chrome sphere at reflectance 1, roughness %f: ≥ %i dB',
    async (roughness, db) => {
      const got = await psnrOf({
        scene: 'chrome-sphere',
        up: 'y',
        yawDeg: 0,
        display: NEUTRAL,
        override: { reflectance: 1, roughness },
      });
      console.log(`studio chrome sphere, roughness ${roughness}: ${got.toFixed(1)} dB`);
      expect(got).toBeGreaterThanOrEqual(db);
    },
    120_000,
  );

  it.each([
    ['PBR Neutral, 0 EV', 46, NEUTRAL],
    ['ACES, +1 EV', 45, { exposureEv: 1, toneMap: 'aces', background: BACKGROUND } as StudioDisplay],
  ] as const)(
    'the product scene with its own materials, %s: ≥ %i dB',
    async (_name, db, display) => {
      const got = await psnrOf({ scene: 'product', up: 'z', yawDeg: 30, display });
      console.log(`studio product, ${_name}: ${got.toFixed(1)} dB`);
      expect(got).toBeGreaterThanOrEqual(db);
    },
    120_000,
  );
});
