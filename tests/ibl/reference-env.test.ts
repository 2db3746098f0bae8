import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { runCompute, withErrorScopes } from '../gpu/webgpu-common.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { toHalf } from '../../src/util/half.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';
import { createEquirectTexture } from '../../src/ibl/equirect-texture.ts';
import { buildReferenceEnvironment, type ReferenceEnvironment } from '../../src/ibl/reference-env.ts';
import { ggxConeCosine, referenceEnvLevels, referenceEnvMip } from '../../src/ibl/reference-env-levels.ts';
import {
  downsampleCube,
  equirectToLogitCube,
  ggxFilterTexel,
  logit,
  referenceEnvironmentCpu,
  referenceEnvLogit,
  sigmoid,
  type CpuCube,
} from '../../src/ibl/verification/cpu-reference.ts';
import type { CubeFace, Vec3 } from '../../src/ibl/cube-faces.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { readHalfTextureLevel as readHalfTexture } from '../../src/gpu/read-half-texture.ts';
import { lookUpEnvironment } from './env-lookup.ts';
import { planCubeAtlas, type CubeAtlas } from '../../src/ibl/cube-atlas.ts';
import { releaseAfterSubmittedWork } from '../../src/gpu/release-after-work.ts';

let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('reference-env'));
});
afterAll(() => device?.destroy());

const LOGIT_MIN = logit(0.001),
  LOGIT_MAX = logit(0.999);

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

/** Sky gradient, coloured azimuthal bands, a soft blob and a few hot pixels: every part of the encoding range. */
function syntheticEnvironment(width: number, height: number): HdrImage {
  const rng = mulberry32(7);
  const hot = new Set(Array.from({ length: 6 }, () => Math.floor(rng() * width * height)));
  return imageOf(width, height, (d, r, c) => {
    if (hot.has(r * width + c)) return [8, 6, 4];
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

async function build(image: HdrImage, baseSize: number): Promise<{ env: ReferenceEnvironment; ms: number }> {
  const equirect = createEquirectTexture(device, image);
  const t0 = performance.now();
  const env = await withErrorScopes(device, 'reference env build', () =>
    buildReferenceEnvironment(device, equirect, { baseSize }),
  );
  await device.queue.onSubmittedWorkDone();
  const ms = performance.now() - t0;
  equirect.destroy();
  return { env, ms };
}

/** Logits of every level, rgb only: index ((face·n + y)·n + x)·3 + c. */
async function readLevels(env: ReferenceEnvironment): Promise<Float32Array[]> {
  const out: Float32Array[] = [];
  for (const l of env.levels) {
    const rgba = await readHalfTexture(device, env.texture, 4, l.level);
    out.push(Float32Array.from({ length: (rgba.length / 4) * 3 }, (_, i) => rgba[Math.floor(i / 3) * 4 + (i % 3)]));
  }
  return out;
}

/** Relative RMSE in radiance (after the sigmoid) of GPU logits against float64 logits. */
function radianceRelRmse(gpu: ArrayLike<number>, cpu: ArrayLike<number>): number {
  let num = 0,
    den = 0;
  for (let i = 0; i < cpu.length; i++) {
    const c = sigmoid(cpu[i]);
    num += (sigmoid(gpu[i]) - c) ** 2;
    den += c * c;
  }
  return Math.sqrt(num / den);
}

/** One f16 ulp of x, the storage precision of the cube. */
const halfUlp = (x: number) => 2 ** (Math.floor(Math.log2(Math.max(Math.abs(x), 2 ** -14))) - 10);

describe('reference environment levels (EnvLight.build_mips)', () => {
  it('has 128, 64, 32, 16 texels filtered with roughness 0.08, 0.29, 0.5, 1.0', () => {
    const levels = referenceEnvLevels();
    expect(levels.map((l) => l.size)).toEqual([128, 64, 32, 16]);
    levels.forEach((l, k) => expect(l.roughness).toBeCloseTo([0.08, 0.29, 0.5, 1][k], 12));
  });

  it('computes the filter cones as __ndfBounds does: cos θ ≈ 0.99977, 0.9550, 0.4462, 0.0157', () => {
    const want = [0.99977, 0.955, 0.4462, 0.0157];
    referenceEnvLevels().forEach((l, k) => expect(Math.abs(l.coneCosine - want[k])).toBeLessThan(5e-5));
    expect(ggxConeCosine(0.08)).toBeCloseTo(0.999767, 6);
  });

  it('maps roughness to mip as get_mip, in TS and WGSL alike', async () => {
    const rough = [0, 0.05, 0.08, 0.185, 0.29, 0.4, 0.5, 0.75, 1, 1.5];
    const want = [0, 0, 0, 0.5, 1, 1.5238095238, 2, 2.5, 3, 3];
    rough.forEach((r, i) => expect(referenceEnvMip(r)).toBeCloseTo(want[i], 9));
    const code = composeWgsl('test.wgsl', {
      ...SHADER_SOURCES,
      'test.wgsl': `
#include "common/reference-env.wgsl"
@group(0) @binding(0) var<storage, read> rough: array<f32>;
@group(0) @binding(1) var<storage, read_write> mip: array<f32>;
@compute @workgroup_size(16)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x < arrayLength(&rough)) { mip[id.x] = reference_env_mip(rough[id.x]); }
}`,
    });
    const [, mip] = await runCompute(
      device,
      code,
      [
        { binding: 0, type: 'read-only-storage', data: new Float32Array(rough) },
        { binding: 1, type: 'storage', data: rough.length * 4 },
      ],
      1,
    );
    new Float32Array(mip!).forEach((m, i) => expect(m).toBeCloseTo(want[i], 5));
  });
});

describe('reference environment build (GPU, Safari-like device)', () => {
  it.each([
    ['white (1.0)', [1, 1, 1]],
    ['grey 0.18', [0.18, 0.18, 0.18]],
    ['coloured (0.02, 0.3, 5)', [0.02, 0.3, 5]],
  ] as const)('keeps a constant %s environment at its input logit on every level, to f16 rounding', async (_, rgb) => {
    const { env } = await build(
      imageOf(32, 16, () => [...rgb]),
      32,
    );
    const want = rgb.map(referenceEnvLogit);
    // One f16 ulp, plus 3e-4 for the f32 pow/log of the encoding (WGSL's pow is only as exact as exp2(y·log2 x);
    // SwiftShader is 2.2e-4 off at 0.18, i.e. 1.2e-4 relative in radiance). The filter itself adds nothing: a
    // weighted mean of one value is that value.
    const levels = await readLevels(env);
    for (let c = 0; c < 3; c++) expect(Math.abs(levels[0][c] - want[c])).toBeLessThanOrEqual(halfUlp(want[c]) + 3e-4);
    // Every texel of every level holds exactly the value of level 0's first texel.
    for (const level of levels) for (let i = 0; i < level.length; i++) expect(level[i]).toBe(levels[0][i % 3]);
    env.destroy();
  });

  it('encodes an all-black map as logit(0.001) = −6.9068 everywhere, without 0/0', async () => {
    const { env } = await build(
      imageOf(32, 16, () => [0, 0, 0]),
      32,
    );
    for (const level of await readLevels(env)) {
      for (const v of level) expect(Math.abs(v - LOGIT_MIN)).toBeLessThanOrEqual(halfUlp(LOGIT_MIN));
    }
    env.destroy();
  });

  it.each([1e5, 1e6, 3e38, Infinity, NaN])(
    'stays finite and inside [logit 0.001, logit 0.999] with a single-texel sun of %d',
    async (sun) => {
      const { env } = await build(
        imageOf(64, 32, (_, r, c) => (r === 8 && c === 40 ? [sun, sun, sun] : [0.05, 0.05, 0.05])),
        32,
      );
      for (const level of await readLevels(env)) {
        for (const v of level) {
          expect(Number.isFinite(v)).toBe(true);
          expect(v).toBeGreaterThanOrEqual(LOGIT_MIN - halfUlp(LOGIT_MIN));
          expect(v).toBeLessThanOrEqual(LOGIT_MAX + halfUlp(LOGIT_MAX));
        }
      }
      env.destroy();
    },
  );

  it('matches the float64 port of the whole chain within 0.5 % relative RMSE in radiance (32² base)', async () => {
    const image = syntheticEnvironment(96, 48);
    const { env } = await build(image, 32);
    const gpu = await readLevels(env);
    const t0 = performance.now();
    const cpu = referenceEnvironmentCpu(image, 32, env.levels);
    const cpuMs = performance.now() - t0;
    const errors = gpu.map((g, k) => radianceRelRmse(g, cpu[k].data));
    console.log(
      `reference env 32² vs float64 (CPU ${cpuMs.toFixed(0)} ms): relative RMSE per level ${errors.map((e) => `${(e * 100).toFixed(3)} %`).join(', ')}`,
    );
    for (const e of errors) expect(e).toBeLessThan(5e-3);
    env.destroy();
  });

  it('matches float64 at the reference size (128² base) on 48 texels per level (corners, edges, random), and reports the build time', async () => {
    const image = syntheticEnvironment(256, 128);
    await build(image, 128).then(({ env }) => env.destroy()); // warm-up: pipeline compilation
    const times: number[] = [];
    let env: ReferenceEnvironment | null = null;
    for (let i = 0; i < 3; i++) {
      const b = await build(image, 128);
      times.push(b.ms);
      if (env) env.destroy();
      env = b.env;
    }
    const gpu = await readLevels(env!);
    const base: CpuCube[] = [equirectToLogitCube(image, 128)];
    while (base.length < env!.levels.length) base.push(downsampleCube(base[base.length - 1]));
    const rng = mulberry32(11);
    const errors = env!.levels.map((l, k) => {
      const g: number[] = [],
        c: number[] = [];
      // Corners and edge midpoints (where cones cross faces), then random texels.
      const e = l.size - 1,
        h = l.size / 2;
      const texels: [CubeFace, number, number][] = [
        [0, 0, 0],
        [1, e, 0],
        [2, 0, e],
        [3, e, e],
        [4, h, 0],
        [5, 0, h],
        [2, e, h],
        [3, h, e],
      ];
      while (texels.length < 48)
        texels.push([Math.floor(rng() * 6) as CubeFace, Math.floor(rng() * l.size), Math.floor(rng() * l.size)]);
      for (const [face, x, y] of texels) {
        c.push(...ggxFilterTexel(base[k], face, x, y, l.roughness, l.coneCosine));
        const i = ((face * l.size + y) * l.size + x) * 3;
        g.push(gpu[k][i], gpu[k][i + 1], gpu[k][i + 2]);
      }
      return radianceRelRmse(g, c);
    });
    times.sort((a, b) => a - b);
    console.log(
      `reference env 128² GPU build (after onSubmittedWorkDone, 256×128 equirect): median ${times[1].toFixed(0)} ms (runs ${times.map((t) => t.toFixed(0)).join(', ')} ms); ` +
        `relative RMSE on 48 texels per level (corners, edges, random) ${errors.map((e) => `${(e * 100).toFixed(3)} %`).join(', ')}`,
    );
    for (const e of errors) expect(e).toBeLessThan(5e-3);
    env!.destroy();
  }, 120_000);
});

/** Runs sample_reference_env over `dirs` × `roughness` on a mip atlas; returns rgb per (direction, roughness). */
function lookUp(atlas: GPUTextureView, dirs: readonly Vec3[], roughness: readonly number[]): Promise<Float32Array> {
  return lookUpEnvironment(device, {
    include: 'common/reference-env.wgsl',
    call: 'sample_reference_env(atlas, env_sampler, p.xyz, p.w)',
    atlas,
    probes: new Float32Array(dirs.flatMap((d) => roughness.flatMap((r) => [...d, r]))),
  });
}

describe('reference environment lookup (sample_reference_env)', () => {
  it('applies the sigmoid after the interpolation: halfway between logits −4 and 0 gives 0.119, not 0.259', async () => {
    const n = 4;
    const texture = device.createTexture({
      label: 'test.logitCube',
      size: [n, n, 6],
      format: 'rgba16float',
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    const data = new Uint16Array(6 * n * n * 4).fill(toHalf(-4));
    // Face +Z (layer 4): columns 2 and 3 hold logit 0, so direction (0, 0, 1) (fx = 0) lies halfway between
    // the centres of columns 1 (fx = −0.25) and 2 (fx = +0.25).
    for (let y = 0; y < n; y++)
      for (let x = 2; x < n; x++) data.fill(0, ((4 * n + y) * n + x) * 4, ((4 * n + y) * n + x) * 4 + 4);
    device.queue.writeTexture({ texture }, data, { bytesPerRow: n * 8, rowsPerImage: n }, [n, n, 6]);
    const atlas = buildCubeAtlas(device, texture, 'test.logitCube');
    const got = await lookUp(atlas.view, [[0, 0, 1]], [0.08]);
    const lerpThenSigmoid = sigmoid(-2),
      sigmoidThenLerp = (sigmoid(-4) + sigmoid(0)) / 2;
    expect(lerpThenSigmoid).toBeCloseTo(0.1192, 4);
    expect(sigmoidThenLerp).toBeCloseTo(0.259, 3);
    // The filtering weight is exactly ½ (representable at any GPU's weight precision) and the logits −4 and 0 are exact in f16.
    for (const v of got) expect(Math.abs(v - lerpThenSigmoid)).toBeLessThan(1e-5);
    texture.destroy();
    atlas.texture.destroy();
  });

  it('returns finite radiance in (0, 1) at roughness 0, 1 and out of range, in every direction, next to a 1e6 sun', async () => {
    const { env } = await build(
      imageOf(64, 32, (_, r, c) => (r === 4 && c === 10 ? [1e6, 1e6, 1e6] : [0.1, 0.2, 0.3])),
      32,
    );
    const rng = mulberry32(5);
    const dirs: Vec3[] = Array.from({ length: 256 }, () => [2 * rng() - 1, 2 * rng() - 1, 2 * rng() - 1] as Vec3);
    dirs.push([0, 1, 0], [0, -1, 0], [1, 0, 0], [0, 0, -1], equirectPixelDirection(4, 10, 64, 32));
    const got = await lookUp(env.atlas.view, dirs, [0, 1e-6, 0.08, 0.5, 1, -1, 2]);
    for (const v of got) {
      expect(Number.isFinite(v)).toBe(true);
      expect(v).toBeGreaterThan(0);
      expect(v).toBeLessThan(1);
    }
    env.destroy();
  });
});

/** Plans, records and submits the atlas of a cube the test built itself. */
function buildCubeAtlas(device: GPUDevice, cube: GPUTexture, label: string): CubeAtlas {
  const plan = planCubeAtlas(device, cube, label);
  const encoder = device.createCommandEncoder({ label: `${label}.atlasEncoder` });
  plan.encode(encoder);
  device.queue.submit([encoder.finish()]);
  releaseAfterSubmittedWork(device, plan.scratch);
  return plan.atlas;
}
