import { composeWgsl } from '../../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../gpu/shader-sources.ts';
import { packUniform } from '../../gpu/uniform-layout.ts';
import { STUDIO_LOOKUP_PROBE_PARAMS_LAYOUT } from '../precompute-uniforms.ts';
import { STUDIO_ENV_MIRROR_BINDING, studioEnvMirrorSources, studioEnvWgslConstants } from '../studio-env-levels.ts';
import type { StudioEnvironment } from '../studio-env.ts';
import type { Vec3 } from '../cube-faces.ts';

/** One read of the studio lookup: along `direction` (any length) at perceptual roughness `roughness`. */
export interface StudioLookupQuery {
  readonly direction: Vec3;
  readonly roughness: number;
}

const pipelines = new WeakMap<GPUDevice, Map<string, GPUComputePipeline>>();

function probePipeline(device: GPUDevice, env: StudioEnvironment): GPUComputePipeline {
  let cache = pipelines.get(device);
  if (!cache) pipelines.set(device, (cache = new Map()));
  const prelude = studioEnvWgslConstants(
    env.levels.length,
    env.spacing,
    env.lodMapping,
    env.levels.map((l) => l.size),
    env.levelBlend,
    env.levelsPerOctave,
    env.mirrorSource,
  );
  let p = cache.get(prelude);
  if (!p) {
    const code = composeWgsl(
      'ibl/studio-lookup-probe.wgsl',
      { ...SHADER_SOURCES, ...studioEnvMirrorSources(env.mirrorSource) },
      prelude,
    );
    p = device.createComputePipeline({
      label: 'StudioLookupProbe',
      layout: 'auto',
      compute: { module: device.createShaderModule({ label: 'StudioLookupProbe', code }), entryPoint: 'main' },
    });
    cache.set(prelude, p);
  }
  return p;
}

/**
 * What the studio shading pass reads for each query: `sample_studio_env` (shaders/common/studio-env.wgsl) run on
 * the GPU over the environment's atlas, with the shading pass's sampler (linear min/mag, clamp to edge:
 * src/render/studio-shade-pass.ts), unscaled radiance out. Returns rgb per query, in float32 as the GPU computed it.
 */
export async function probeStudioLookup(
  device: GPUDevice,
  env: StudioEnvironment,
  queries: readonly StudioLookupQuery[],
): Promise<Float32Array> {
  const n = queries.length;
  const out = new Float32Array(3 * n);
  if (n === 0) return out;
  const packed = new Float32Array(4 * n);
  queries.forEach((q, i) => packed.set([...q.direction, q.roughness], 4 * i));
  const bytes = 16 * n;
  const queryBuffer = device.createBuffer({
    label: 'StudioLookupProbe.queries',
    size: bytes,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
  });
  const resultBuffer = device.createBuffer({
    label: 'StudioLookupProbe.radiance',
    size: bytes,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
  });
  const staging = device.createBuffer({
    label: 'StudioLookupProbe.staging',
    size: bytes,
    usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
  });
  const params = device.createBuffer({
    label: 'StudioLookupProbe.params',
    size: 16,
    usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
  });
  try {
    device.queue.writeBuffer(queryBuffer, 0, packed);
    device.queue.writeBuffer(
      params,
      0,
      packUniform(STUDIO_LOOKUP_PROBE_PARAMS_LAYOUT, { count: n, invScale: 1 / env.scale }, 16),
    );
    const pipeline = probePipeline(device, env);
    const sampler = device.createSampler({
      label: 'StudioLookupProbe.sampler',
      magFilter: 'linear',
      minFilter: 'linear',
    });
    const encoder = device.createCommandEncoder({ label: 'StudioLookupProbe.encoder' });
    const pass = encoder.beginComputePass({ label: 'StudioLookupProbe' });
    pass.setPipeline(pipeline);
    pass.setBindGroup(
      0,
      device.createBindGroup({
        label: 'StudioLookupProbe.bindGroup',
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: env.atlas.view },
          { binding: 1, resource: sampler },
          { binding: 2, resource: { buffer: queryBuffer } },
          { binding: 3, resource: { buffer: resultBuffer } },
          { binding: 4, resource: { buffer: params } },
          ...(env.mirrorTexture
            ? [{ binding: STUDIO_ENV_MIRROR_BINDING, resource: env.mirrorTexture.createView({ label: 'mirror' }) }]
            : []),
        ],
      }),
    );
    pass.dispatchWorkgroups(Math.ceil(n / 64));
    pass.end();
    encoder.copyBufferToBuffer(resultBuffer, 0, staging, 0, bytes);
    device.queue.submit([encoder.finish()]);
    await staging.mapAsync(GPUMapMode.READ);
    const rgba = new Float32Array(staging.getMappedRange().slice(0));
    staging.unmap();
    for (let i = 0; i < n; i++) out.set(rgba.subarray(4 * i, 4 * i + 3), 3 * i);
    return out;
  } finally {
    for (const b of [queryBuffer, resultBuffer, staging, params]) b.destroy();
  }
}
