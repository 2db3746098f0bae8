// The GPU reference-mode renderer (G-buffer + shading passes of the renderer) against the float64 CPU
// reference renderer (tests/render/cpu-reference/, written from refgaussian.md, not from the GPU code), on the
// generated scenes at 128×128 under two bundled HDRIs: PSNR ≥ 40 dB for the shaded image and every debug view.
// The CPU side reads the environment through the float64 twin of the runtime lookup, from the same texels.
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { RelitRenderer } from '../../src/render/relit-renderer.ts';
import { GBUFFER_HAS_DEPTH, GBufferPass, type GBufferLayout } from '../../src/render/gbuffer-pass.ts';
import { expectCode } from '../helpers/expect-code.ts';
import { DEBUG_VIEWS, type DebugView } from '../../src/render/shade-pass.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { buildEnvironmentMaps, type EnvironmentMaps } from '../../src/ibl/environment.ts';
import {
  environmentRotation,
  rotateDirection,
  type EnvironmentOrientation,
} from '../../src/ibl/environment-rotation.ts';
import { BRDF_LUT_SIZE } from '../../src/ibl/brdf-lut.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { renderReferenceCpu, type CpuRenderResult } from './cpu-reference/index.ts';
import { referenceLight, type CubeLevel } from './cpu-cube-lookup.ts';
import { psnr } from './image-metrics.ts';

const repo = resolve(import.meta.dirname, '../..');
const SIZE = 128;
const BACKGROUND: [number, number, number] = [1, 1, 1];
let device: GPUDevice;
const maps = new Map<string, { maps: EnvironmentMaps; levels: CubeLevel[] }>();
let lut: Float32Array;

beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('reference render'));
  for (const name of ['park', 'studio']) {
    const image = decodeRgbe(new Uint8Array(readFileSync(join(repo, 'public/hdri', `${name}.hdr`))));
    const m = buildEnvironmentMaps(device, image, 'reference', { keepCube: true });
    if (m.mode !== 'reference' || !m.environment.texture) throw new Error('reference maps with their cube expected');
    const levels: CubeLevel[] = [];
    for (const l of m.environment.levels)
      levels.push({ size: l.size, data: await readHalfTextureLevel(device, m.environment.texture!, 4, l.level) });
    maps.set(name, { maps: m, levels });
  }
  lut = await readHalfTextureLevel(device, maps.get('park')!.maps.brdfLut, 2, 0);
}, 300_000);
afterAll(() => device?.destroy());

/** The LUT as the GPU's linear, clamp-to-edge sampler reads it (texel centres at (i + ½)/256). */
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
  const entry = SCENES.find((s) => s.name === name)!;
  return parsePly(encodePly(entry.build())).cloud;
}

/** A camera that frames the scene's bounds from the front and a little above (along its up axis). */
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

/** The compact layout keeps no depth: its depth view is refused (tested below). */
const viewsOf = (layout: GBufferLayout): DebugView[] =>
  DEBUG_VIEWS.filter((v) => v !== 'depth' || GBUFFER_HAS_DEPTH[layout]);

interface Case {
  gpu: Map<DebugView, Uint8Array>;
  cpu: CpuRenderResult;
  far: number;
}

async function renderBoth(
  scene: string,
  hdr: string,
  up: 'y' | 'z',
  yawDeg: number,
  layout: GBufferLayout,
): Promise<Case> {
  const cloud = loadScene(scene);
  const camera = frame(cloud, up);
  const env = maps.get(hdr)!;
  if (env.maps.mode !== 'reference') throw new Error('reference maps expected');
  const orientation: EnvironmentOrientation = { up, yaw: (yawDeg * Math.PI) / 180 };
  const far = 2 * Math.hypot(...camera.eye.map((e, a) => e - camera.target[a]));
  const { splats } = uploadSortedScene(device, cloud, camera);
  const renderer = new RelitRenderer(device, splats, env.maps, 'rgba8unorm', { gbuffer: layout });
  const output = device.createTexture({
    size: [SIZE, SIZE],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  const gpu = new Map<DebugView, Uint8Array>();
  for (const view of viewsOf(layout)) {
    await withErrorScopes(device, `render ${view}`, () =>
      renderer.render({
        camera,
        orientation,
        settings: { view, background: BACKGROUND, depthFar: far },
        orderVersion: 1,
        output,
      }),
    );
    gpu.set(view, await readRgba8Texture(device, output));
  }
  renderer.destroy();
  output.destroy();
  splats.destroy();
  const m = environmentRotation(orientation);
  const cpu = renderReferenceCpu(cloud, camera, {
    light: (d, r) => referenceLight(env.levels, rotateDirection(m, d), r),
    lut: lutLookup,
    background: BACKGROUND,
  });
  return { gpu, cpu, far };
}

/** What the GPU's debug view shows, from the CPU result: rgb in [0, 1] per pixel. */
function cpuView(c: CpuRenderResult, view: DebugView, far: number): Float64Array {
  const n = c.width * c.height;
  const out = new Float64Array(n * 3);
  const clamp = (x: number) => Math.min(1, Math.max(0, x));
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < 3; k++) {
      let v: number;
      switch (view) {
        case 'shaded':
          v = c.shaded[i * 3 + k];
          break;
        case 'base':
          v = c.base[i * 3 + k];
          break;
        case 'normal':
          v = c.normal[i * 3 + k] * 0.5 + 0.5;
          break;
        case 'roughness':
          v = c.roughness[i];
          break;
        case 'reflectance':
          v = c.reflectance[i];
          break;
        case 'albedo':
          v = c.albedo[i * 3 + k];
          break;
        case 'env':
          v = c.envAtR[i * 3 + k];
          break;
        case 'alpha':
          v = c.alpha[i];
          break;
        case 'depth':
          v = c.depth[i] / far;
          break;
      }
      out[i * 3 + k] = clamp(v);
    }
  }
  return out;
}

describe('reference mode on the GPU against the float64 CPU reference (128×128)', () => {
  it.each([
    ['spheres', 'park', 'y', 0, 'precise'],
    ['spheres', 'studio', 'y', 90, 'precise'],
    ['product', 'park', 'z', 30, 'precise'],
    ['chrome-sphere', 'studio', 'y', 0, 'precise'],
    ['spheres', 'park', 'y', 0, 'compact'],
    ['product', 'park', 'z', 30, 'compact'],
    ['chrome-sphere', 'studio', 'y', 0, 'compact'],
  ] as const)(
    '%s under %s.hdr (up %s, yaw %i°), %s G-buffer: ≥ 40 dB PSNR for the shaded image and every debug view',
    async (scene, hdr, up, yaw, layout) => {
      const { gpu, cpu, far } = await renderBoth(scene, hdr, up, yaw, layout);
      const rows = viewsOf(layout).map((view) => ({ view, ...psnr(gpu.get(view)!, cpuView(cpu, view, far)) }));
      console.log(`${scene} / ${hdr} / ${layout}: ${rows.map((r) => `${r.view} ${r.psnr.toFixed(1)} dB`).join(', ')}`);
      for (const r of rows) {
        expect(r.nonFinite, r.view).toBe(0);
        expect(r.psnr, r.view).toBeGreaterThanOrEqual(40);
      }
    },
    300_000,
  );
});

describe('the compact G-buffer', () => {
  it('studio shading decodes it as the reference pass does: the chrome sphere within 40 dB of the precise frame, not equal', async () => {
    const cloud = loadScene('chrome-sphere');
    const camera = frame(cloud, 'y');
    const image = decodeRgbe(new Uint8Array(readFileSync(join(repo, 'public/hdri', 'studio.hdr'))));
    const studio = buildEnvironmentMaps(device, image, 'studio', { studio: { baseSize: 32, samples: 16 } });
    const { splats } = uploadSortedScene(device, cloud, camera);
    const output = device.createTexture({
      size: [SIZE, SIZE],
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    const frames: Uint8Array[] = [];
    for (const layout of ['precise', 'compact'] as const) {
      const renderer = new RelitRenderer(device, splats, studio, 'rgba8unorm', { gbuffer: layout });
      await withErrorScopes(device, `studio ${layout}`, () =>
        renderer.render({
          camera,
          orientation: { up: 'y', yaw: 0 },
          settings: { view: 'shaded', background: BACKGROUND, depthFar: 10 },
          orderVersion: 1,
          output,
        }),
      );
      frames.push(await readRgba8Texture(device, output));
      renderer.destroy();
    }
    const reference = new Float64Array(SIZE * SIZE * 3);
    for (let i = 0; i < SIZE * SIZE; i++) for (let k = 0; k < 3; k++) reference[i * 3 + k] = frames[0][i * 4 + k] / 255;
    const r = psnr(frames[1], reference);
    console.log(`studio chrome sphere, compact against precise: ${r.psnr.toFixed(1)} dB`);
    expect(r.psnr).toBeGreaterThanOrEqual(40);
    expect(r.psnr).toBeLessThan(100); // psnr() caps identical images at 120 dB
    output.destroy();
    splats.destroy();
  }, 300_000);

  it('refuses the depth view (it keeps no depth) with render-unsupported, and draws the others', async () => {
    const cloud = loadScene('spheres');
    const camera = frame(cloud, 'y');
    const { splats } = uploadSortedScene(device, cloud, camera);
    const renderer = new RelitRenderer(device, splats, maps.get('park')!.maps, 'rgba8unorm', { gbuffer: 'compact' });
    const output = device.createTexture({
      size: [SIZE, SIZE],
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    const inputs = (view: DebugView) => ({
      camera,
      orientation: { up: 'y' as const, yaw: 0 },
      settings: { view, background: BACKGROUND, depthFar: 10 },
      orderVersion: 1,
      output,
    });
    const pass = new GBufferPass(device, splats, 'compact');
    expect(pass.formats).toEqual(['rgb10a2unorm', 'rgb10a2unorm', 'rgb10a2unorm', 'rgb10a2unorm']);
    pass.destroy();
    expectCode(() => renderer.render(inputs('depth')), 'render-unsupported');
    await withErrorScopes(device, 'compact alpha view', () => renderer.render(inputs('alpha')));
    renderer.destroy();
    output.destroy();
    splats.destroy();
  });
});
