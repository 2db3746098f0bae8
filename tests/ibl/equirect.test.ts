import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { lookUpEnvironment } from './env-lookup.ts';
import { runCompute, readBuffer, withErrorScopes } from '../gpu/webgpu-common.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { equirectDirection, equirectPixelDirection, equirectPixelOf, equirectUv } from '../../src/ibl/equirect.ts';
import {
  cubeFaceCoordinates,
  cubeTexelDirection,
  nvdiffrecTexelArea,
  type CubeFace,
  type Vec3,
} from '../../src/ibl/cube-faces.ts';
import { environmentRotation, mat3ToWgsl, rotateDirection } from '../../src/ibl/environment-rotation.ts';
import { buildReferenceEnvironmentFromImage } from '../../src/ibl/reference-env.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';

let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('equirect'));
});
afterAll(() => device?.destroy());

const compose = (code: string, prelude = '') =>
  composeWgsl('test.wgsl', { ...SHADER_SOURCES, 'test.wgsl': code }, prelude);

function randomDirections(count: number, seed: number): Vec3[] {
  const rng = mulberry32(seed);
  return Array.from({ length: count }, () => {
    const z = 2 * rng() - 1,
      phi = 2 * Math.PI * rng(),
      r = Math.sqrt(1 - z * z);
    return [r * Math.cos(phi), r * Math.sin(phi), z] as Vec3;
  });
}

const close = (a: Vec3, b: Vec3, eps: number) => a.every((x, i) => Math.abs(x - b[i]) < eps);

describe('equirect convention (Ref-Gaussian: u = atan2(x, −z)/2π + ½, v = acos(y)/π)', () => {
  it('puts +X at u = 0.75, −X at u = 0.25, −Z in the centre column, +Y on row 0 and +Z on the u = 0/1 seam', () => {
    expect(equirectUv([1, 0, 0])).toEqual([0.75, 0.5]);
    expect(equirectUv([-1, 0, 0])).toEqual([0.25, 0.5]);
    expect(equirectUv([0, 0, -1])).toEqual([0.5, 0.5]);
    expect(equirectUv([0, 1, 0])[1]).toBe(0);
    expect(equirectUv([0, -1, 0])[1]).toBe(1);
    expect([0, 1]).toContain(equirectUv([0, 0, 1])[0]);
    expect(equirectPixelOf([0, 0, -1], 64, 32)).toEqual({ row: 16, col: 32 });
    expect(close(equirectPixelDirection(0, 47, 64, 32), [0.04901, 0.9988, -0.00241], 1e-4)).toBe(true);
  });

  it('inverts exactly in float64 (direction → uv → direction)', () => {
    for (const d of randomDirections(1000, 1)) {
      const [u, v] = equirectUv(d);
      expect(close(equirectDirection(u, v), d, 1e-12)).toBe(true);
    }
  });

  it('agrees between TS and WGSL (equirect_uv and equirect_direction) to f32 trigonometry precision', async () => {
    const dirs = randomDirections(512, 2).filter((d) => Math.abs(Math.atan2(d[0], -d[2])) < Math.PI - 1e-3); // off the seam
    // Each direction and its float64 uv go in, so each function is checked on its own.
    const input = new Float32Array(dirs.flatMap((d) => [...d, 0, ...equirectUv(d), 0, 0]));
    const code = compose(`
#include "common/equirect.wgsl"
struct Probe { d: vec4f, uv: vec4f }
@group(0) @binding(0) var<storage, read> probes: array<Probe>;
@group(0) @binding(1) var<storage, read_write> uvs: array<vec2f>;
@group(0) @binding(2) var<storage, read_write> back: array<vec4f>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x >= arrayLength(&probes)) { return; }
  uvs[id.x] = equirect_uv(probes[id.x].d.xyz);
  back[id.x] = vec4f(equirect_direction(probes[id.x].uv.xy), 0.0);
}`);
    const [, uvs, back] = await runCompute(
      device,
      code,
      [
        { binding: 0, type: 'read-only-storage', data: input },
        { binding: 1, type: 'storage', data: dirs.length * 8 },
        { binding: 2, type: 'storage', data: dirs.length * 16 },
      ],
      Math.ceil(dirs.length / 64),
    );
    const gUv = new Float32Array(uvs!),
      gBack = new Float32Array(back!);
    let maxUv = 0,
      maxDir = 0;
    dirs.forEach((d, i) => {
      const [u, v] = equirectUv(d);
      maxUv = Math.max(maxUv, Math.abs(gUv[2 * i] - u), Math.abs(gUv[2 * i + 1] - v));
      for (let a = 0; a < 3; a++) maxDir = Math.max(maxDir, Math.abs(gBack[4 * i + a] - d[a]));
    });
    console.log(`equirect TS vs WGSL: max |Δuv| = ${maxUv.toExponential(2)}, max |Δd| = ${maxDir.toExponential(2)}`);
    // 2e-6 in u is 0.0007° (a texel of an 8k map is 0.044°). equirect_direction is bounded by WGSL's sin/cos,
    // which the spec allows an absolute error of 2^-11 on [−π, π] (SwiftShader uses it), so 2 · 2^-11 there.
    expect(maxUv).toBeLessThan(2e-6);
    expect(maxDir).toBeLessThan(2 * 2 ** -11);
  });
});

describe('cube faces (+X, −X, +Y, −Y, +Z, −Z; Ref-Gaussian cube_to_dir = WebGPU cube layers)', () => {
  it('maps texel centres to the reference face formulas, and back', () => {
    // N = 4, texel (x = 0, y = 3): fx = −0.75, fy = 0.75.
    const want: Vec3[] = [
      [1, -0.75, 0.75],
      [-1, -0.75, -0.75],
      [-0.75, 1, 0.75],
      [-0.75, -1, -0.75],
      [-0.75, -0.75, 1],
      [0.75, -0.75, -1],
    ];
    want.forEach((w, face) => {
      const l = Math.hypot(...w);
      expect(close(cubeTexelDirection(face as CubeFace, 0, 3, 4), [w[0] / l, w[1] / l, w[2] / l], 1e-15)).toBe(true);
      const back = cubeFaceCoordinates(w);
      expect(back.face).toBe(face);
      expect(back.fx).toBeCloseTo(-0.75, 14);
      expect(back.fy).toBeCloseTo(0.75, 14);
    });
  });

  it('weights texels with nvdiffrec’s pixel_area, quirks included (N = 4: texel (0, 2) → 0.091523)', () => {
    // H = 2; x = 0: x' = 2, atan(3/2) − atan(1) = 0.197396; y = 2: y' = 0, atan(1/2) − 0 = 0.463648.
    expect(nvdiffrecTexelArea(0, 2, 4)).toBeCloseTo(0.197396 * 0.463648, 6);
    // The quirk: texel 1 (left of centre) gets the extent of x' = 1, like texel 3, not that of x' = 0 like texel 2.
    expect(nvdiffrecTexelArea(1, 2, 4)).toBeCloseTo(nvdiffrecTexelArea(3, 2, 4), 15);
    expect(nvdiffrecTexelArea(1, 2, 4)).not.toBeCloseTo(nvdiffrecTexelArea(2, 2, 4), 3);
  });

  it('agrees between TS and WGSL (cube_texel_direction, cube_texel_area_nvdiffrec) for every texel of a 6×8² cube', async () => {
    const n = 8;
    const code = compose(`
#include "common/cube.wgsl"
@group(0) @binding(0) var<storage, read_write> out: array<vec4f>;
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  out[(id.z * ${n}u + id.y) * ${n}u + id.x] = vec4f(cube_texel_direction(id.z, id.xy, ${n}u), cube_texel_area_nvdiffrec(id.xy, ${n}u));
}`);
    const [out] = await runCompute(device, code, [{ binding: 0, type: 'storage', data: 6 * n * n * 16 }], [1, 1, 6]);
    const g = new Float32Array(out!);
    let max = 0;
    for (let f = 0; f < 6; f++) {
      for (let y = 0; y < n; y++) {
        for (let x = 0; x < n; x++) {
          const d = cubeTexelDirection(f as CubeFace, x, y, n);
          const k = ((f * n + y) * n + x) * 4;
          for (let a = 0; a < 3; a++) max = Math.max(max, Math.abs(g[k + a] - d[a]));
          max = Math.max(max, Math.abs(g[k + 3] - nvdiffrecTexelArea(x, y, n)));
        }
      }
    }
    expect(max).toBeLessThan(1e-6);
  });

  it('is the convention WebGPU samples cube textures with: sampling along texel (face, x, y)’s direction returns that texel', async () => {
    const n = 4;
    const texture = device.createTexture({
      label: 'test.cube',
      size: [n, n, 6],
      format: 'rgba16float',
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    // Texel value = (face, x, y, 1) as halves (small integers are exact).
    const half = (v: number) =>
      v === 0 ? 0 : 0x3c00 + (Math.log2(v) << 10) + (v / 2 ** Math.floor(Math.log2(v)) - 1) * 1024;
    const data = new Uint16Array(6 * n * n * 4);
    for (let f = 0; f < 6; f++)
      for (let y = 0; y < n; y++)
        for (let x = 0; x < n; x++) data.set([half(f), half(x), half(y), 0x3c00], ((f * n + y) * n + x) * 4);
    device.queue.writeTexture({ texture }, data, { bytesPerRow: n * 8, rowsPerImage: n }, [n, n, 6]);
    const dirs = new Float32Array(6 * n * n * 4);
    for (let f = 0; f < 6; f++)
      for (let y = 0; y < n; y++)
        for (let x = 0; x < n; x++)
          dirs.set([...cubeTexelDirection(f as CubeFace, x, y, n), 0], ((f * n + y) * n + x) * 4);
    const code = compose(`
@group(0) @binding(0) var cube: texture_cube<f32>;
@group(0) @binding(1) var samp: sampler;
@group(0) @binding(2) var<storage, read> dirs: array<vec4f>;
@group(0) @binding(3) var<storage, read_write> out: array<vec4f>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x >= arrayLength(&dirs)) { return; }
  out[id.x] = textureSampleLevel(cube, samp, dirs[id.x].xyz, 0.0);
}`);
    const dirBuf = device.createBuffer({
      size: dirs.byteLength,
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
    });
    const outBuf = device.createBuffer({
      size: dirs.byteLength,
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
    });
    device.queue.writeBuffer(dirBuf, 0, dirs);
    await withErrorScopes(device, 'cube sampling', () => {
      const pipeline = device.createComputePipeline({
        layout: 'auto',
        compute: { module: device.createShaderModule({ code }), entryPoint: 'main' },
      });
      const enc = device.createCommandEncoder();
      const pass = enc.beginComputePass();
      pass.setPipeline(pipeline);
      pass.setBindGroup(
        0,
        device.createBindGroup({
          layout: pipeline.getBindGroupLayout(0),
          entries: [
            { binding: 0, resource: texture.createView({ dimension: 'cube' }) },
            { binding: 1, resource: device.createSampler({ magFilter: 'nearest', minFilter: 'nearest' }) },
            { binding: 2, resource: { buffer: dirBuf } },
            { binding: 3, resource: { buffer: outBuf } },
          ],
        }),
      );
      pass.dispatchWorkgroups(Math.ceil((6 * n * n) / 64));
      pass.end();
      device.queue.submit([enc.finish()]);
    });
    const got = new Float32Array(await readBuffer(device, outBuf, dirs.byteLength));
    for (let f = 0; f < 6; f++)
      for (let y = 0; y < n; y++)
        for (let x = 0; x < n; x++) {
          const k = ((f * n + y) * n + x) * 4;
          expect([got[k], got[k + 1], got[k + 2]]).toEqual([f, x, y]);
        }
    texture.destroy();
    dirBuf.destroy();
    outBuf.destroy();
  });
});

describe('environment rotation (world → environment-map lookup)', () => {
  const H = 64,
    W = 128;

  it('in Z-up upright mode sends the probe (0, 0, 1) to the HDR’s top row, at any yaw', () => {
    for (const yaw of [0, 0.7, Math.PI]) {
      const m = environmentRotation({ up: 'z', yaw });
      expect(equirectPixelOf(rotateDirection(m, [0, 0, 1]), W, H).row).toBe(0);
      expect(equirectUv(rotateDirection(m, [0, 0, 1]))[1]).toBeCloseTo(0, 12);
    }
  });

  it('in reference mode (Y-up, yaw 0) is the identity: (0, 0, 1) hits the u = 0/1 seam at v = 0.5', () => {
    const m = environmentRotation({ up: 'y', yaw: 0 });
    expect([...m].map((x) => x + 0)).toEqual([1, 0, 0, 0, 1, 0, 0, 0, 1]); // + 0 turns −0 into 0
    const [u, v] = equirectUv(rotateDirection(m, [0, 0, 1]));
    expect(Math.min(u, 1 - u)).toBeCloseTo(0, 12);
    expect(v).toBeCloseTo(0.5, 12);
  });

  it('turns the environment counter-clockwise about the up axis for a positive yaw', () => {
    // Y-up, yaw +90°: the map's centre column (−Z) moves to world R_y(90°)·(0, 0, −1) = (−1, 0, 0).
    const y90 = environmentRotation({ up: 'y', yaw: Math.PI / 2 });
    const [u, v] = equirectUv(rotateDirection(y90, [-1, 0, 0]));
    expect(u).toBeCloseTo(0.5, 12);
    expect(v).toBeCloseTo(0.5, 12);
    // Z-up, yaw +90°: what world +X saw at yaw 0 is seen at world R_z(90°)·(1, 0, 0) = (0, 1, 0).
    const z0 = environmentRotation({ up: 'z', yaw: 0 }),
      z90 = environmentRotation({ up: 'z', yaw: Math.PI / 2 });
    expect(close(rotateDirection(z90, [0, 1, 0]), rotateDirection(z0, [1, 0, 0]), 1e-12)).toBe(true);
    // and Z-up yaw 0 maps (x, y, z) → (x, z, −y): world −Y (into the screen of a Blender front view) reads the centre column.
    expect(
      close(rotateDirection(z0, [0, -1, 0]), [0, 0, 1], 1e-12) ||
        close(rotateDirection(z0, [0, 1, 0]), [0, 0, -1], 1e-12),
    ).toBe(true);
  });

  it('stands the map upside down for −Y up: world −Y reads row 0, and a positive yaw turns counter-clockwise seen from −Y', () => {
    for (const yaw of [0, 0.7, -2.1]) {
      const m = environmentRotation({ up: '-y', yaw });
      expect(close(rotateDirection(m, [0, -1, 0]), [0, 1, 0], 1e-12)).toBe(true);
      // A rotation: orthonormal columns, determinant +1.
      const cols = [0, 1, 2].map((k) => [m[3 * k], m[3 * k + 1], m[3 * k + 2]] as Vec3);
      const det =
        cols[0][0] * (cols[1][1] * cols[2][2] - cols[2][1] * cols[1][2]) -
        cols[1][0] * (cols[0][1] * cols[2][2] - cols[2][1] * cols[0][2]) +
        cols[2][0] * (cols[0][1] * cols[1][2] - cols[1][1] * cols[0][2]);
      expect(det).toBeCloseTo(1, 12);
    }
    // Counter-clockwise about −Y by 90°: what world +X saw at yaw 0 is seen at R_−y(90°)·(1, 0, 0) = (0, 0, 1).
    const m0 = environmentRotation({ up: '-y', yaw: 0 }),
      m90 = environmentRotation({ up: '-y', yaw: Math.PI / 2 });
    expect(close(rotateDirection(m90, [0, 0, 1]), rotateDirection(m0, [1, 0, 0]), 1e-12)).toBe(true);
  });

  it('is laid out as WGSL mat3x3f (padded columns): M·d in WGSL equals rotateDirection', async () => {
    const m = environmentRotation({ up: 'z', yaw: 0.4 });
    const dirs = randomDirections(64, 3);
    const code = compose(`
@group(0) @binding(0) var<uniform> m: mat3x3f;
@group(0) @binding(1) var<storage, read> dirs: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> out: array<vec4f>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) { out[id.x] = vec4f(m * dirs[id.x].xyz, 0.0); }`);
    const [, , out] = await runCompute(
      device,
      code,
      [
        { binding: 0, type: 'uniform', data: mat3ToWgsl(m) },
        { binding: 1, type: 'read-only-storage', data: new Float32Array(dirs.flatMap((d) => [...d, 0])) },
        { binding: 2, type: 'storage', data: 64 * 16 },
      ],
      1,
    );
    const g = new Float32Array(out!);
    dirs.forEach((d, i) =>
      expect(close([g[4 * i], g[4 * i + 1], g[4 * i + 2]], rotateDirection(m, d), 1e-6)).toBe(true),
    );
  });
});

describe('equirect marker through the reference environment build (GPU)', () => {
  it('is found along equirectDirection(u, v) of the marker, not mirrored in x', async () => {
    const W = 64,
      H = 32;
    const data = new Float32Array(W * H * 3).fill(0.01);
    // A 3×3 bright patch centred on pixel (row 10, col 52): u = 52.5/64 = 0.82, v = 10.5/32 = 0.33 (upper, +X side).
    for (let r = 9; r <= 11; r++) for (let c = 51; c <= 53; c++) data.fill(1, (r * W + c) * 3, (r * W + c) * 3 + 3);
    const image: HdrImage = { width: W, height: H, data };
    const marker = equirectPixelDirection(10, 52, W, H);
    expect(marker[0]).toBeGreaterThan(0.5); // the +X side
    const mirrored: Vec3 = [-marker[0], marker[1], marker[2]];
    const env = await withErrorScopes(device, 'reference env build', () =>
      buildReferenceEnvironmentFromImage(device, image, { baseSize: 32 }),
    );
    const got = await lookUpEnvironment(device, {
      include: 'common/reference-env.wgsl',
      call: 'sample_reference_env(atlas, env_sampler, p.xyz, 0.0)',
      atlas: env.atlas.view,
      probes: new Float32Array([...marker, 0, ...mirrored, 0]),
    });
    // Marker: sRGB(1) clamps to 0.999; background: sRGB(0.01) = 0.0998.
    expect(got[0]).toBeGreaterThan(0.9);
    expect(got[3]).toBeLessThan(0.11);
    env.destroy();
  });
});
