// The G-buffer passes size each quad by what can reach α ≥ 1/255 (r² ≤ 2·ln(255·o), at most the 3σ cutoff), along
// the ellipse's own axes for 3D Gaussians. That is only a saving if no pixel the 3σ box would draw goes missing:
// on scenes of faint, large, anisotropic splats the raw α target (rgba16float) must match the float64 CPU
// references, which evaluate every pixel of the 3σ box, to within f16 rounding, far below the 1/255 a lost pixel
// would cost.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { GBufferPass, GBUFFER_FORMATS } from '../../src/render/gbuffer-pass.ts';
import { cameraMatrices, type PinholeCamera } from '../../src/render/camera.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { renderGaussiansCpu } from './cpu-reference/gaussian-raster.ts';
import { renderReferenceCpu } from './cpu-reference/index.ts';

const S = 96;
const camera: PinholeCamera = {
  eye: [0.3, 0.2, 3],
  target: [0, 0, 0],
  up: [0, 1, 0],
  fovyDeg: 45,
  width: S,
  height: S,
};
let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('faint splat quads'));
});
afterAll(() => device?.destroy());

/** Faint splats (opacity from just above 1/255 to 0.5) with large, thin, randomly turned axes, barely overlapping. */
function faint(kind: '3dgs' | '2dgs', n: number, seed: number): SplatCloud {
  const rng = mulberry32(seed);
  const k = kind === '3dgs' ? 3 : 2;
  const positions = new Float32Array(3 * n),
    scales = new Float32Array(k * n),
    rotations = new Float32Array(4 * n);
  const opacities = new Float32Array(n),
    colors = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) {
    positions.set([(rng() - 0.5) * 2.4, (rng() - 0.5) * 2.4, (rng() - 0.5) * 0.5], 3 * i);
    const axes = [0.02 + 0.25 * rng(), 0.005 + 0.05 * rng(), 0.01 + 0.02 * rng()];
    scales.set(axes.slice(0, k), k * i);
    const q = [rng() - 0.5, rng() - 0.5, rng() - 0.5, rng() - 0.5];
    const l = Math.hypot(...q);
    rotations.set(
      q.map((v) => v / l),
      4 * i,
    );
    // Log-uniform: as many splats near the 1/255 floor as near 0.5.
    opacities[i] = (1.02 / 255) * Math.exp(rng() * Math.log((0.5 * 255) / 1.02));
    colors.set([rng(), rng(), rng()], 3 * i);
  }
  return {
    kind,
    count: n,
    shDegree: 0,
    positions,
    scaleComponents: k,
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

async function gpuAlpha(cloud: SplatCloud): Promise<Float32Array> {
  const { splats } = uploadSortedScene(device, cloud, camera);
  const pass = new GBufferPass(device, splats);
  const target = device.createTexture({
    size: [S, S],
    format: GBUFFER_FORMATS.base,
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  try {
    const m = cameraMatrices(camera, 0.01, 1e4);
    await withErrorScopes(device, 'faint splats', () => {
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
    return Float32Array.from({ length: S * S }, (_, i) => raw[4 * i + 3]);
  } finally {
    pass.destroy();
    target.destroy();
    splats.destroy();
  }
}

function compareAlpha(name: string, gpu: Float32Array, cpu: Float64Array): void {
  let faintPixels = 0,
    sum = 0,
    off = 0;
  for (let i = 0; i < cpu.length; i++) {
    const d = gpu[i] - cpu[i];
    sum += d;
    if (Math.abs(d) > 2 / 255) off++;
    if (cpu[i] > 0 && cpu[i] < 0.02) faintPixels++;
  }
  const mean = sum / cpu.length;
  console.log(
    `${name}: mean Δα ${mean.toExponential(2)}, ${off} of ${cpu.length} px off by more than 2/255 (${faintPixels} px with 0 < α < 0.02)`,
  );
  // The scene is mostly faint edges, or the test would not test anything.
  expect(faintPixels).toBeGreaterThan(cpu.length / 10);
  // Lost pixels take α away: quads 20 % too small in r² (a hand-made mutation) gave a mean of −1.0e-3 / −5.6e-4
  // and 212 / 94 pixels off by more than 2/255; the shipped sizing gives |mean| ≈ 1e-5 and 0 / 4 such pixels
  // (α flipping across the 1/255 floor between f32 and float64).
  expect(Math.abs(mean)).toBeLessThan(1e-4);
  expect(off).toBeLessThanOrEqual(cpu.length / 1000);
}

describe('quads sized by α ≥ 1/255 draw every pixel the 3σ box would', () => {
  it('3D Gaussians (EWA, quads along the ellipse axes)', async () => {
    const cloud = faint('3dgs', 400, 11);
    compareAlpha('faint 3DGS', await gpuAlpha(cloud), renderGaussiansCpu(cloud, camera).alpha);
  }, 120_000);

  it('surfels (2DGS, the shrunk compute_aabb box united with the low-pass disk)', async () => {
    const cloud = faint('2dgs', 400, 12);
    const cpu = renderReferenceCpu(
      cloud,
      camera,
      { light: () => [0, 0, 0], lut: () => [0, 0], background: [0, 0, 0] },
      { earlyOut: false },
    );
    compareAlpha('faint 2DGS', await gpuAlpha(cloud), cpu.alpha);
  }, 120_000);
});
