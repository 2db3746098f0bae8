import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { readBuffer, withErrorScopes } from '../gpu/webgpu-common.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import { cubeAtlasSize, cubeAtlasTileOrigin } from '../../src/ibl/cube-atlas.ts';
import { buildStudioEnvironment, type StudioEnvironment } from '../../src/ibl/studio-env.ts';
import { buildReferenceEnvironmentFromImage, type ReferenceEnvironment } from '../../src/ibl/reference-env.ts';
import { studioEnvWgslConstants } from '../../src/ibl/studio-env-levels.ts';
import type { HdrImage } from '../../src/ibl/rgbe-image.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

/**
 * The shading passes read the environment from a bordered 2D atlas (src/ibl/cube-atlas.ts, common/cube-atlas.wgsl)
 * with hardware bilinear samples; the precompute reads the cube with the seamless textureLoad path
 * (common/cube-load.wgsl). The two must agree everywhere, at face edges and corners above all.
 */

describe('cube atlas layout', () => {
  it('places every face of every level in its own tile, rows stacked without gaps, inside the atlas', () => {
    for (const [base, levels] of [[256, 5], [128, 4], [32, 4], [32, 6], [4, 1], [1, 1]] as const) {
      const { width, height } = cubeAtlasSize(base, levels);
      expect(width).toBe(6 * (base + 2));
      let y = 0;
      const cells = new Uint8Array(width * (height + 1));
      for (let level = 0; level < levels; level++) {
        const tile = (base >> level) + 2;
        for (let face = 0; face < 6; face++) {
          const [x0, y0] = cubeAtlasTileOrigin(base, level, face);
          expect([x0, y0]).toEqual([face * tile, y]);
          expect(x0 + tile).toBeLessThanOrEqual(width);
          for (let j = 0; j < tile; j++) for (let i = 0; i < tile; i++) {
            const cell = (y0 + j) * width + x0 + i;
            cells[cell]++;
          }
        }
        y += tile;
      }
      expect(height).toBe(y);
      expect(cells.every((c) => c <= 1)).toBe(true);
    }
  });

  it('rejects a base that is not a power of two, or too small for its levels', () => {
    expect(() => cubeAtlasSize(48, 3)).toThrow(RangeError);
    expect(() => cubeAtlasSize(4, 4)).toThrow(RangeError);
    expect(() => cubeAtlasSize(0, 1)).toThrow(RangeError);
  });
});

/** A map with sharp features everywhere: checker cells of very different radiance, a hot spot, colour. */
function busyMap(width: number, height: number): HdrImage {
  const random = mulberry32(17);
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < height; r++) for (let c = 0; c < width; c++) {
    const cell = ((r >> 2) + (c >> 2)) & 1;
    const v = (cell ? 4 : 0.05) * (0.5 + random());
    data.set([v, v * 0.6, v * (0.3 + random())], (r * width + c) * 3);
  }
  data.set([300, 200, 100], ((height >> 2) * width + (width >> 3)) * 3);
  return { width, height, data };
}

/** Directions on and around every face edge and corner (where the border texels matter), plus random ones. */
function probeDirections(): number[][] {
  const random = mulberry32(3);
  const dirs: number[][] = [];
  for (let k = 0; k < 400; k++) dirs.push([2 * random() - 1, 2 * random() - 1, 2 * random() - 1]);
  for (const e of [0, 1e-4, 0.01, 0.03, 0.08]) {
    for (const s of [1, -1]) for (const t of [-0.9, -0.3, 0.2, 0.7]) {
      dirs.push([s, s * (1 - e), t], [s * (1 - e), t, s], [t, s, s * (1 - e)]);
    }
    for (const sx of [1, -1]) for (const sy of [1, -1]) for (const sz of [1, -1]) dirs.push([sx, sy * (1 - e), sz * (1 - 2 * e)]);
  }
  return dirs;
}

const ROUGHNESS = [0, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1];

describe('cube atlas lookups against the seamless textureLoad path (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  let studio: StudioEnvironment;
  let reference: ReferenceEnvironment;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('cube-atlas'));
    const map = busyMap(128, 64);
    studio = await withErrorScopes(device, 'studio build', () => buildStudioEnvironment(device, map, { baseSize: 32, levelCount: 4, samples: 16, integrateFrom: 2, integrateSourceSize: 16 }));
    reference = await withErrorScopes(device, 'reference build', () => buildReferenceEnvironmentFromImage(device, map, { baseSize: 32 }));
  }, 120_000);
  afterAll(() => {
    studio?.destroy();
    reference?.destroy();
    device?.destroy();
  });

  /** For each probe (direction, roughness): [atlas lookup rgb, exact lookup rgb]. */
  async function both(include: string, atlasCall: string, exactCall: string, prelude: string, atlas: GPUTextureView, cube: GPUTextureView, u: Float32Array) {
    const dirs = probeDirections();
    const probes = new Float32Array(dirs.flatMap((d) => ROUGHNESS.flatMap((r) => [...d, r])));
    const code = composeWgsl('atlas-test.wgsl', { ...SHADER_SOURCES, 'atlas-test.wgsl': `
#include "${include}"
@group(0) @binding(0) var atlas: texture_2d<f32>;
@group(0) @binding(1) var env_sampler: sampler;
@group(0) @binding(2) var levels: texture_2d_array<f32>;
@group(0) @binding(3) var<storage, read> probes: array<vec4f>;
@group(0) @binding(4) var<storage, read_write> out: array<vec4f>;
@group(0) @binding(5) var<uniform> u: vec4f;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x >= arrayLength(&probes)) { return; }
  let p = probes[id.x];
  let d = normalize(p.xyz);
  out[2u * id.x] = vec4f(${atlasCall}, 0.0);
  out[2u * id.x + 1u] = vec4f(${exactCall}, 0.0);
}` }, prelude);
    const inBuf = device.createBuffer({ size: probes.byteLength, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
    const outBuf = device.createBuffer({ size: probes.byteLength * 2, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
    const uBuf = device.createBuffer({ size: 16, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    device.queue.writeBuffer(inBuf, 0, probes);
    device.queue.writeBuffer(uBuf, 0, u);
    const usesUniform = /\bu\./.test(atlasCall + exactCall);
    await withErrorScopes(device, 'atlas lookups', () => {
      const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module: device.createShaderModule({ code }), entryPoint: 'main' } });
      const encoder = device.createCommandEncoder();
      const pass = encoder.beginComputePass();
      pass.setPipeline(pipeline);
      pass.setBindGroup(0, device.createBindGroup({
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: atlas },
          // What the shading passes bind: linear min/mag, clamp-to-edge.
          { binding: 1, resource: device.createSampler({ magFilter: 'linear', minFilter: 'linear' }) },
          { binding: 2, resource: cube },
          { binding: 3, resource: { buffer: inBuf } },
          { binding: 4, resource: { buffer: outBuf } },
          ...(usesUniform ? [{ binding: 5, resource: { buffer: uBuf } }] : []),
        ],
      }));
      pass.dispatchWorkgroups(Math.ceil(probes.length / 4 / 64));
      pass.end();
      device.queue.submit([encoder.finish()]);
    });
    const raw = new Float32Array(await readBuffer(device, outBuf, probes.byteLength * 2));
    inBuf.destroy(); outBuf.destroy(); uBuf.destroy();
    return raw;
  }

  /** Largest |atlas − exact| over all probes and channels, relative to the largest exact value. */
  function worst(raw: Float32Array): { maxDiff: number; maxValue: number } {
    let maxDiff = 0, maxValue = 0;
    for (let i = 0; i < raw.length; i += 8) {
      for (let c = 0; c < 3; c++) {
        maxDiff = Math.max(maxDiff, Math.abs(raw[i + c] - raw[i + 4 + c]));
        maxValue = Math.max(maxValue, Math.abs(raw[i + 4 + c]));
      }
    }
    return { maxDiff, maxValue };
  }

  it('studio: sample_studio_env on the atlas is cube_load_trilinear on the cube, at edges, corners and every roughness', async () => {
    const raw = await both('common/studio-env.wgsl',
      'sample_studio_env(atlas, env_sampler, d, p.w, u.x)',
      'cube_load_trilinear(levels, d, studio_env_lod(p.w)) * u.x',
      studioEnvWgslConstants(studio.levels.length), studio.atlas.view, studio.texture.createView({ dimension: '2d-array' }), Float32Array.of(1 / studio.scale, 0, 0, 0));
    const { maxDiff, maxValue } = worst(raw);
    console.log(`studio atlas vs textureLoad: max |Δ| ${maxDiff.toExponential(2)} of max value ${maxValue.toFixed(2)} over ${raw.length / 8} lookups`);
    expect(maxValue).toBeGreaterThan(1);
    // 8-bit filtering weights (the least a GPU may use) would allow |Δ| up to 1/512 of the largest neighbour step.
    expect(maxDiff / maxValue).toBeLessThan(1 / 512);
  });

  it('reference: sample_reference_env on the atlas is sigmoid(cube_load_trilinear) on the cube, at edges, corners and every roughness', async () => {
    const raw = await both('common/reference-env.wgsl',
      'sample_reference_env(atlas, env_sampler, d, p.w)',
      'sigmoid(cube_load_trilinear(levels, d, reference_env_mip(p.w)))',
      '', reference.atlas.view, reference.texture.createView({ dimension: '2d-array' }), new Float32Array(4));
    const { maxDiff } = worst(raw);
    console.log(`reference atlas vs textureLoad: max |Δ| ${maxDiff.toExponential(2)} (display values in (0, 1)) over ${raw.length / 8} lookups`);
    expect(maxDiff).toBeLessThan(1 / 512);
  });
});
