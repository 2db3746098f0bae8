// Runs the runtime environment lookups (the WGSL the shading pass will call) over a list of probes on the GPU.
import { readBuffer, runCompute, withErrorScopes } from '../gpu/webgpu-common.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import {
  studioEnvWgslConstants,
  type StudioEnvLodMapping,
  type StudioEnvSpacing,
} from '../../src/ibl/studio-env-levels.ts';

export interface EnvLookup {
  /** The shader file that defines the lookup, e.g. 'common/reference-env.wgsl'. */
  readonly include: string;
  /**
   * WGSL expression of the rgb result, given `atlas` (the environment's mip atlas) and `env_sampler` (a linear, clamped
   * sampler, as the shading passes bind), or `levels` (the cube's 2d-array view, what the precompute reads), the
   * probe `p: vec4f` and `u: vec4f` (the uniform).
   */
  readonly call: string;
  readonly prelude?: string;
  /** The environment's mip atlas (src/ibl/cube-atlas.ts), what the shading passes sample; needed when `call` reads it. */
  readonly atlas?: GPUTextureView;
  /** The cube's 2d-array view of all mips; needed when `call` reads `levels`. */
  readonly levels?: GPUTextureView;
  /** One vec4f per probe (e.g. direction and roughness). */
  readonly probes: Float32Array;
  /** Optional vec4f uniform `u` (e.g. inv_scale in u.x). */
  readonly uniform?: Float32Array;
}

/** rgb per probe. */
export async function lookUpEnvironment(device: GPUDevice, lookup: EnvLookup): Promise<Float32Array> {
  const code = composeWgsl(
    'env-lookup.wgsl',
    {
      ...SHADER_SOURCES,
      'env-lookup.wgsl': `
#include "${lookup.include}"
@group(0) @binding(0) var atlas: texture_2d<f32>;
@group(0) @binding(1) var env_sampler: sampler;
@group(0) @binding(2) var<storage, read> probes: array<vec4f>;
@group(0) @binding(3) var<storage, read_write> out: array<vec4f>;
@group(0) @binding(4) var<uniform> u: vec4f;
@group(0) @binding(5) var levels: texture_2d_array<f32>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x >= arrayLength(&probes)) { return; }
  let p = probes[id.x];
  out[id.x] = vec4f(${lookup.call}, u.w);
}`,
    },
    lookup.prelude ?? '',
  );
  const { probes } = lookup;
  const reads = (name: string) => new RegExp(`\\b${name}\\b`).test(lookup.call);
  const required = (view: GPUTextureView | undefined, name: string): GPUTextureView => {
    if (!view) throw new Error(`lookUpEnvironment: the call reads ${name} but none was given`);
    return view;
  };
  const inBuf = device.createBuffer({
    label: 'lookUpEnvironment.in',
    size: probes.byteLength,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
  });
  const outBuf = device.createBuffer({
    label: 'lookUpEnvironment.out',
    size: probes.byteLength,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
  });
  const uniform = device.createBuffer({
    label: 'lookUpEnvironment.uniform',
    size: 16,
    usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
  });
  device.queue.writeBuffer(inBuf, 0, probes);
  device.queue.writeBuffer(uniform, 0, lookup.uniform ?? new Float32Array(4));
  try {
    await withErrorScopes(device, `lookup ${lookup.include}`, () => {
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
            // Only what the call reads is in the pipeline's layout.
            ...(reads('atlas') ? [{ binding: 0, resource: required(lookup.atlas, 'atlas') }] : []),
            ...(reads('env_sampler')
              ? [
                  {
                    binding: 1,
                    resource: device.createSampler({
                      label: 'lookUpEnvironment.filter',
                      magFilter: 'linear',
                      minFilter: 'linear',
                    }),
                  },
                ]
              : []),
            { binding: 2, resource: { buffer: inBuf } },
            { binding: 3, resource: { buffer: outBuf } },
            { binding: 4, resource: { buffer: uniform } },
            ...(reads('levels') ? [{ binding: 5, resource: required(lookup.levels, 'levels') }] : []),
          ],
        }),
      );
      pass.dispatchWorkgroups(Math.ceil(probes.length / 4 / 64));
      pass.end();
      device.queue.submit([enc.finish()]);
    });
    const raw = new Float32Array(await readBuffer(device, outBuf, probes.byteLength));
    return Float32Array.from({ length: (raw.length / 4) * 3 }, (_, i) => raw[Math.floor(i / 3) * 4 + (i % 3)]);
  } finally {
    inBuf.destroy();
    outBuf.destroy();
    uniform.destroy();
  }
}

/** `studio_env_lod` (shaders/common/studio-env.wgsl) of each roughness, on the GPU. */
export async function studioEnvLodOnGpu(
  device: GPUDevice,
  roughness: readonly number[],
  levelCount?: number,
  spacing?: StudioEnvSpacing,
  mapping?: StudioEnvLodMapping,
): Promise<number[]> {
  const code = composeWgsl(
    'test.wgsl',
    {
      ...SHADER_SOURCES,
      'test.wgsl': `
#include "common/studio-env.wgsl"
@group(0) @binding(0) var<storage, read> rough: array<f32>;
@group(0) @binding(1) var<storage, read_write> lod: array<f32>;
@compute @workgroup_size(16)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x < arrayLength(&rough)) { lod[id.x] = studio_env_lod(rough[id.x]); }
}`,
    },
    studioEnvWgslConstants(levelCount, spacing, mapping),
  );
  const [, lod] = await runCompute(
    device,
    code,
    [
      { binding: 0, type: 'read-only-storage', data: new Float32Array(roughness) },
      { binding: 1, type: 'storage', data: roughness.length * 4 },
    ],
    Math.ceil(roughness.length / 16),
  );
  return [...new Float32Array(lod!)];
}
