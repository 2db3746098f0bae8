// Scenes without material on the GPU (ColorRenderer: EWA for 3D Gaussians, the exact surfel intersection for 2DGS,
// then the colour composite) against the float64 CPU references (cpu-reference/gaussian-raster.ts for 3DGS, the
// surfel renderer for 2DGS): ≥ 40 dB PSNR for the composited image and the base and alpha views, on a random
// anisotropic 3DGS scene with SH degree 1, on the real guitar capture (public/captures/guitar.spz, in the repo), and on a 2DGS scene.
// Also: the colour path holds one colour target and no environment maps, and refuses views that need material.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { parseSource } from '../../src/loader/load-pipeline.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { expectCode } from '../helpers/expect-code.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { SH_C0, type SplatCloud } from '../../src/loader/splat-cloud.ts';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { ColorRenderer } from '../../src/render/color-renderer.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import type { Background, DebugView } from '../../src/render/shade-pass.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { renderGaussiansCpu } from './cpu-reference/gaussian-raster.ts';
import { renderReferenceCpu } from './cpu-reference/index.ts';
import { psnr } from './image-metrics.ts';
import { GBufferPass, GBUFFER_FORMATS } from '../../src/render/gbuffer-pass.ts';
import { cameraMatrices } from '../../src/render/camera.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';

const SIZE = 128;
let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('colour render'));
});
afterAll(() => device?.destroy());

/** 600 anisotropic Gaussians in a unit box, SH degree 1, plus large ones beside the view (the 1.3 frustum guard). */
function randomGaussians(): SplatCloud {
  const rng = mulberry32(0x3d65);
  const n = 600;
  const positions = new Float32Array(3 * n),
    scales = new Float32Array(3 * n),
    rotations = new Float32Array(4 * n);
  const opacities = new Float32Array(n),
    colors = new Float32Array(3 * n),
    shRest = new Float32Array(9 * n);
  for (let i = 0; i < n; i++) {
    const side = i >= n - 24;
    positions.set(
      side
        ? [(i % 2 ? 1 : -1) * (2.2 + rng()), rng() * 2 - 1, rng() - 0.5]
        : [rng() * 2 - 1, rng() * 2 - 1, rng() * 2 - 1],
      3 * i,
    );
    for (let a = 0; a < 3; a++) scales[3 * i + a] = side ? 0.3 + 0.4 * rng() : 0.004 * Math.exp(rng() * Math.log(40));
    const q = [rng() - 0.5, rng() - 0.5, rng() - 0.5, rng() - 0.5];
    const l = Math.hypot(...q);
    rotations.set(
      q.map((v) => v / l),
      4 * i,
    );
    opacities[i] = 0.15 + 0.84 * rng();
    for (let c = 0; c < 3; c++) colors[3 * i + c] = 0.5 + SH_C0 * (rng() * 3 - 1.5);
    for (let k = 0; k < 9; k++) shRest[9 * i + k] = (rng() - 0.5) * 0.4;
  }
  return {
    kind: '3dgs',
    count: n,
    shDegree: 1,
    positions,
    scaleComponents: 3,
    scales,
    rotations,
    opacities,
    colors,
    shRest,
    material: null,
    dropped: { nan: 0, zeroQuaternion: 0 },
    saturatedLogits: 0,
  };
}

/** The real capture as the repo ships it (SPZ; the PLY's axes, −Y up), through the loader's format detection. */
async function guitar(): Promise<SplatCloud> {
  const bytes = new Uint8Array(readFileSync(resolve(import.meta.dirname, '../../public/captures/guitar.spz')));
  return (await parseSource({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, {})).cloud;
}

/** A generated surfel scene with its material dropped: a 2DGS scene. */
function surfels2dgs(): SplatCloud {
  const cloud = parsePly(encodePly(SCENES.find((s) => s.name === 'spheres')!.build())).cloud;
  return { ...cloud, kind: '2dgs', material: null };
}

const cameras = {
  random: { eye: [0.6, 0.5, 3.2], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 45, width: SIZE, height: SIZE },
  guitar: { eye: [1.5, -2.4, 5.5], target: [0.08, -2.0, 0.2], up: [0, -1, 0], fovyDeg: 45, width: SIZE, height: SIZE },
  spheres: { eye: [1.2, 1.0, 3.4], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 50, width: SIZE, height: SIZE },
} satisfies Record<string, PinholeCamera>;

async function renderGpu(
  cloud: SplatCloud,
  camera: PinholeCamera,
  views: readonly [DebugView, Background][],
): Promise<Uint8Array[]> {
  const { splats } = uploadSortedScene(device, cloud, camera);
  const renderer = new ColorRenderer(device, splats, 'rgba8unorm');
  const output = device.createTexture({
    size: [camera.width, camera.height],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  try {
    const out: Uint8Array[] = [];
    for (const [view, background] of views) {
      await withErrorScopes(device, `colour ${view}`, () =>
        renderer.render({
          camera,
          orientation: { up: 'y', yaw: 0 },
          settings: { view, background, depthFar: 10 },
          orderVersion: 1,
          output,
        }),
      );
      out.push(await readRgba8Texture(device, output));
    }
    expect(renderer.plan.passes).toEqual(['shade']); // after the first frame only the composite re-ran
    expect([...renderer.plan.transients]).toEqual(['gbuffer.base']);
    return out;
  } finally {
    renderer.destroy();
    output.destroy();
    splats.destroy();
  }
}

/** CPU colour and alpha images (3 floats per pixel, clamped) from premultiplied colour C and α. */
function cpuImages(color: Float64Array, alpha: Float64Array) {
  const n = alpha.length;
  const clamp = (x: number) => Math.min(1, Math.max(0, x));
  const base = new Float64Array(3 * n),
    overWhite = new Float64Array(3 * n),
    a3 = new Float64Array(3 * n);
  for (let i = 0; i < n; i++)
    for (let k = 0; k < 3; k++) {
      base[3 * i + k] = clamp(color[3 * i + k]);
      overWhite[3 * i + k] = clamp(color[3 * i + k] + (1 - alpha[i]));
      a3[3 * i + k] = alpha[i];
    }
  return { base, overWhite, alpha: a3 };
}

const VIEWS: [DebugView, Background][] = [
  ['shaded', [1, 1, 1]],
  ['base', [1, 1, 1]],
  ['alpha', null],
  ['shaded', null],
];

function compare(name: string, gpu: Uint8Array[], color: Float64Array, alpha: Float64Array): void {
  const cpu = cpuImages(color, alpha);
  const rows = [
    ['shaded over white', psnr(gpu[0], cpu.overWhite)],
    ['base', psnr(gpu[1], cpu.base)],
    ['alpha', psnr(gpu[2], cpu.alpha)],
    ['transparent (premultiplied colour)', psnr(gpu[3], cpu.base)],
  ] as const;
  console.log(`${name}: ${rows.map(([v, r]) => `${v} ${r.psnr.toFixed(1)} dB`).join(', ')}`);
  for (const [v, r] of rows) {
    expect(r.nonFinite, v).toBe(0);
    expect(r.psnr, v).toBeGreaterThanOrEqual(40);
  }
  // The transparent output carries α itself.
  let alphaErr = 0;
  for (let i = 0; i < alpha.length; i++) alphaErr = Math.max(alphaErr, Math.abs(gpu[3][4 * i + 3] / 255 - alpha[i]));
  expect(alphaErr).toBeLessThan(0.05);
}

describe('colour path (scenes without material) on the GPU against float64 CPU references (128×128)', () => {
  it('3DGS, random anisotropic Gaussians with SH degree 1 and large off-screen ones: ≥ 40 dB', async () => {
    const cloud = randomGaussians();
    const gpu = await renderGpu(cloud, cameras.random, VIEWS);
    const cpu = renderGaussiansCpu(cloud, cameras.random);
    let covered = 0;
    for (const a of cpu.alpha) if (a > 0.5) covered++;
    expect(covered).toBeGreaterThan(2000);
    compare('random 3DGS', gpu, cpu.color, cpu.alpha);
  }, 300_000);

  it('3DGS, the real guitar capture (90,854 splats): ≥ 40 dB', async () => {
    const cloud = await guitar();
    const gpu = await renderGpu(cloud, cameras.guitar, VIEWS);
    const cpu = renderGaussiansCpu(cloud, cameras.guitar);
    compare('guitar.ply', gpu, cpu.color, cpu.alpha);
  }, 300_000);

  it('2DGS surfels (the spheres scene without material): ≥ 40 dB', async () => {
    const cloud = surfels2dgs();
    const gpu = await renderGpu(cloud, cameras.spheres, VIEWS);
    const cpu = renderReferenceCpu(
      cloud,
      cameras.spheres,
      { light: () => [0, 0, 0], lut: () => [0, 0], background: [0, 0, 0] },
      { earlyOut: false },
    );
    compare('2DGS spheres', gpu, cpu.base, cpu.alpha);
  }, 300_000);

  it('refuses the views that need material and Ref-Gaussian scenes, with typed errors', async () => {
    const cloud = randomGaussians();
    const camera = cameras.random;
    const { splats } = uploadSortedScene(device, cloud, camera);
    const renderer = new ColorRenderer(device, splats, 'rgba8unorm');
    const output = device.createTexture({
      size: [SIZE, SIZE],
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    try {
      for (const view of ['normal', 'roughness', 'env', 'depth'] as const) {
        expectCode(
          () =>
            renderer.render({
              camera,
              orientation: { up: 'y', yaw: 0 },
              settings: { view, background: null, depthFar: 10 },
              orderVersion: 1,
              output,
            }),
          'render-unsupported',
        );
      }
      expectCode(
        () =>
          renderer.render({
            camera,
            orientation: { up: 'y', yaw: 0 },
            settings: { view: 'shaded', background: 'environment', depthFar: 10 },
            orderVersion: 1,
            output,
          }),
        'render-unsupported',
      );
      const relit = parsePly(encodePly(SCENES.find((s) => s.name === 'spheres')!.build())).cloud;
      const up = uploadSortedScene(device, relit, camera);
      expectCode(() => new ColorRenderer(device, up.splats, 'rgba8unorm'), 'render-unsupported');
      up.splats.destroy();
    } finally {
      renderer.destroy();
      output.destroy();
      splats.destroy();
    }
  }, 120_000);
});

/** n Gaussians of one σ (all three axes) spread over a box around `center`. */
function gaussianBlob(
  center: readonly number[],
  spread: number,
  sigma: readonly number[],
  n: number,
  seed: number,
  opacity = 0.8,
): SplatCloud {
  const rng = mulberry32(seed);
  const positions = new Float32Array(3 * n),
    scales = new Float32Array(3 * n),
    rotations = new Float32Array(4 * n);
  const opacities = new Float32Array(n).fill(opacity),
    colors = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) positions[3 * i + a] = center[a] + (rng() - 0.5) * spread;
    scales.set(sigma, 3 * i);
    const q = [rng() - 0.5, rng() - 0.5, rng() - 0.5, rng() - 0.5];
    const l = Math.hypot(...q);
    rotations.set(
      q.map((v) => v / l),
      4 * i,
    );
    colors.set([rng(), rng(), rng()], 3 * i);
  }
  return {
    kind: '3dgs',
    count: n,
    shDegree: 0,
    positions,
    scaleComponents: 3,
    scales,
    rotations,
    opacities,
    colors,
    shRest: null,
    material: null,
    dropped: { nan: 0, zeroQuaternion: 0 },
    saturatedLogits: 0,
  };
}

describe('EWA on stiff and extreme 3DGS inputs (64×64): the raw G-buffer colour target is finite, α in [0, 1], and the image matches float64', () => {
  const S = 64;
  const cases: [string, SplatCloud, PinholeCamera][] = [
    [
      'σ = 1e-6 dots (the 0.3 px dilation alone)',
      gaussianBlob([0, 0, 0], 1, [1e-6, 1e-6, 1e-6], 300, 1),
      { eye: [0, 0, 3], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40, width: S, height: S },
    ],
    [
      'σ = 1e-6 × 1e3 needles',
      gaussianBlob([0, 0, 0], 1, [1e-6, 1e3, 1e-6], 40, 2, 0.3),
      { eye: [0, 0, 3], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40, width: S, height: S },
    ],
    [
      'σ = 1e3 Gaussians around the camera',
      gaussianBlob([0, 0, 0], 6, [1e3, 1e3, 1e3], 12, 3, 0.05),
      { eye: [0, 0, 0.5], target: [0, 0, -1], up: [0, 1, 0], fovyDeg: 60, width: S, height: S },
    ],
    [
      'a cluster 1e5 from the origin, the camera 3 units away',
      gaussianBlob([1e5, -1e5, 1e5], 1, [0.05, 0.02, 0.08], 300, 4),
      { eye: [1e5, -1e5, 1e5 + 3], target: [1e5, -1e5, 1e5], up: [0, 1, 0], fovyDeg: 40, width: S, height: S },
    ],
    [
      'the camera inside a cloud (centres from 0.2 to 2 away, straddling the frustum guard)',
      gaussianBlob([0, 0, 0], 4, [0.1, 0.3, 0.05], 400, 5),
      { eye: [0, 0, 0], target: [0, 0, -1], up: [0, 1, 0], fovyDeg: 70, width: S, height: S },
    ],
  ];
  for (const [name, cloud, camera] of cases) {
    it(name, async () => {
      const { splats } = uploadSortedScene(device, cloud, camera);
      const pass = new GBufferPass(device, splats);
      const target = device.createTexture({
        size: [S, S],
        format: GBUFFER_FORMATS.base,
        usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
      });
      try {
        const m = cameraMatrices(camera, 0.01, 1e4);
        await withErrorScopes(device, name, () => {
          const encoder = device.createCommandEncoder();
          pass.encode(encoder, [target.createView()], {
            viewProjection: m.viewProjection,
            view: m.view,
            cameraPosition: camera.eye,
            width: S,
            height: S,
            depthFar: 10,
            focal: m.focal,
          });
          device.queue.submit([encoder.finish()]);
        });
        const raw = await readHalfTextureLevel(device, target, 4, 0);
        let bad = 0,
          badAlpha = 0;
        for (let i = 0; i < raw.length; i++) if (!Number.isFinite(raw[i])) bad++;
        for (let i = 3; i < raw.length; i += 4) if (!(raw[i] >= 0 && raw[i] <= 1)) badAlpha++;
        const cpu = renderGaussiansCpu(cloud, camera);
        const gpu8 = new Uint8Array(S * S * 4),
          want = new Float64Array(S * S * 3);
        for (let i = 0; i < S * S; i++)
          for (let k = 0; k < 3; k++) {
            gpu8[4 * i + k] = Math.round(255 * Math.min(1, Math.max(0, raw[4 * i + k] + (1 - raw[4 * i + 3]))));
            want[3 * i + k] = Math.min(1, Math.max(0, cpu.color[3 * i + k] + (1 - cpu.alpha[i])));
          }
        let covered = 0;
        for (const a of cpu.alpha) if (a > 0.05) covered++;
        const p = psnr(gpu8, want);
        console.log(
          `${name}: ${bad} non-finite, ${badAlpha} α outside [0, 1], ${covered} px covered, ${p.psnr.toFixed(1)} dB against float64`,
        );
        expect(bad).toBe(0);
        expect(badAlpha).toBe(0);
        expect(p.psnr).toBeGreaterThanOrEqual(35);
      } finally {
        pass.destroy();
        target.destroy();
        splats.destroy();
      }
    }, 120_000);
  }
});
