import { createEquirectTexture } from './equirect-texture.ts';
import type { HdrImage } from './rgbe/rgbe-image.ts';
import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';
import { planCubeAtlas, type CubeAtlas } from './cube-atlas.ts';
import { packUniform } from '../gpu/uniform-layout.ts';
import {
  LOGIT_DOWNSAMPLE_PARAMS_LAYOUT,
  LOGIT_ENCODE_PARAMS_LAYOUT,
  LOGIT_FILTER_PARAMS_LAYOUT,
} from './precompute-uniforms.ts';
import {
  REFERENCE_ENV_BASE_SIZE,
  REFERENCE_ENV_LEVEL_COUNT,
  referenceEnvLevels,
  type ReferenceEnvLevel,
} from './reference-env-levels.ts';

/**
 * The `reference` environment profile: Ref-Gaussian's EnvLight built from an equirect on the GPU
 * (refgaussian.md §3, EnvLight.load's relight path):
 *
 *   equirect (linear) → sRGB OETF → clamp [0.001, 0.999] → logit → 128² cube (bilinear over logits, u and v
 *   wrap as nvdiffrast's default boundary: within half a row of a pole the top row blends with the bottom one)
 *   → 2×2 average mips in logit space down to 16² → level k GGX-filtered at its own size (roughness 0.08, 0.29,
 *   0.5, 1.0; brute-force cone filter) → rgba16float cube with 4 mips, holding logits.
 *
 * Look it up with `sample_reference_env` (shaders/common/reference-env.wgsl): sigmoid after trilinear filtering.
 * The unfiltered chain lives in an f32 storage buffer, so only the final result is rounded to f16.
 */
export interface ReferenceEnvironment {
  /** Cube texture (6 layers), rgba16float, one mip per level, logits in rgb. */
  readonly texture: GPUTexture;
  /** The same mips as a bordered 2D atlas, what `sample_reference_env` reads (src/ibl/cube-atlas.ts). */
  readonly atlas: CubeAtlas;
  readonly levels: readonly ReferenceEnvLevel[];
  destroy(): void;
}

export interface ReferenceEnvironmentOptions {
  /** Face size of level 0 (default 128, the reference's); smaller sizes are for tests. */
  readonly baseSize?: number;
}

export const REFERENCE_ENV_FORMAT: GPUTextureFormat = 'rgba16float';

interface Pipelines {
  readonly encode: GPUComputePipeline;
  readonly downsample: GPUComputePipeline;
  readonly filter: GPUComputePipeline;
}

const pipelinesPerDevice = new WeakMap<GPUDevice, Pipelines>();

function pipelinesFor(device: GPUDevice): Pipelines {
  let p = pipelinesPerDevice.get(device);
  if (!p) {
    const make = (name: string, file: string) =>
      device.createComputePipeline({
        label: `ReferenceEnvironment.${name}`,
        layout: 'auto',
        compute: {
          module: device.createShaderModule({
            label: `ReferenceEnvironment.${name}`,
            code: composeWgsl(file, SHADER_SOURCES),
          }),
          entryPoint: 'main',
        },
      });
    p = {
      encode: make('encode', 'ibl/equirect-to-logit-cube.wgsl'),
      downsample: make('downsample', 'ibl/logit-cube-downsample.wgsl'),
      filter: make('filter', 'ibl/logit-cube-ggx-filter.wgsl'),
    };
    pipelinesPerDevice.set(device, p);
  }
  return p;
}

/**
 * Records the whole build on the device's queue and returns the result (usable at once; the queue orders it).
 * `equirect` is a float texture (see createEquirectTexture) whose texel (col, row) is the image pixel, row 0 = +Y.
 */
export function buildReferenceEnvironment(
  device: GPUDevice,
  equirect: GPUTexture,
  options: ReferenceEnvironmentOptions = {},
): ReferenceEnvironment {
  const baseSize = options.baseSize ?? REFERENCE_ENV_BASE_SIZE;
  const levels = referenceEnvLevels(baseSize, REFERENCE_ENV_LEVEL_COUNT);
  const pipelines = pipelinesFor(device);
  const offsets: number[] = [];
  let texels = 0;
  for (const l of levels) {
    offsets.push(texels);
    texels += 6 * l.size * l.size;
  }
  const chain = device.createBuffer({
    label: 'ReferenceEnvironment.logitChain',
    size: texels * 16,
    usage: GPUBufferUsage.STORAGE,
  });
  const texture = device.createTexture({
    label: 'ReferenceEnvironment.texture',
    size: [baseSize, baseSize, 6],
    format: REFERENCE_ENV_FORMAT,
    mipLevelCount: levels.length,
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.STORAGE_BINDING | GPUTextureUsage.COPY_SRC,
  });
  const uniforms: GPUBuffer[] = [];
  const uniform = (name: string, words: ArrayBuffer): GPUBuffer => {
    const b = device.createBuffer({
      label: `ReferenceEnvironment.${name}`,
      size: 16,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(b, 0, words);
    uniforms.push(b);
    return b;
  };

  const encoder = device.createCommandEncoder({ label: 'ReferenceEnvironment.encoder' });
  const dispatch = (
    pass: GPUComputePassEncoder,
    pipeline: GPUComputePipeline,
    entries: GPUBindGroupEntry[],
    size: number,
  ) => {
    pass.setPipeline(pipeline);
    pass.setBindGroup(
      0,
      device.createBindGroup({ label: `${pipeline.label}.bindGroup`, layout: pipeline.getBindGroupLayout(0), entries }),
    );
    pass.dispatchWorkgroups(Math.ceil(size / 8), Math.ceil(size / 8), 6);
  };
  const pass = encoder.beginComputePass({ label: 'ReferenceEnvironment.pass' });
  dispatch(
    pass,
    pipelines.encode,
    [
      { binding: 0, resource: equirect.createView({ label: 'ReferenceEnvironment.equirectView' }) },
      { binding: 1, resource: { buffer: chain } },
      {
        binding: 2,
        resource: {
          buffer: uniform(
            'encodeParams',
            packUniform(LOGIT_ENCODE_PARAMS_LAYOUT, { size: baseSize, dstOffset: 0 }, 16),
          ),
        },
      },
    ],
    baseSize,
  );
  for (let k = 1; k < levels.length; k++) {
    dispatch(
      pass,
      pipelines.downsample,
      [
        { binding: 0, resource: { buffer: chain } },
        {
          binding: 1,
          resource: {
            buffer: uniform(
              `downsampleParams${k}`,
              packUniform(
                LOGIT_DOWNSAMPLE_PARAMS_LAYOUT,
                { size: levels[k].size, srcOffset: offsets[k - 1], dstOffset: offsets[k] },
                16,
              ),
            ),
          },
        },
      ],
      levels[k].size,
    );
  }
  for (const l of levels) {
    const params = packUniform(
      LOGIT_FILTER_PARAMS_LAYOUT,
      { size: l.size, srcOffset: offsets[l.level], alphaSq: l.roughness ** 4, coneCosine: l.coneCosine },
      16,
    );
    dispatch(
      pass,
      pipelines.filter,
      [
        { binding: 0, resource: { buffer: chain } },
        {
          binding: 1,
          resource: texture.createView({
            label: `ReferenceEnvironment.level${l.level}`,
            dimension: '2d-array',
            baseMipLevel: l.level,
            mipLevelCount: 1,
          }),
        },
        { binding: 2, resource: { buffer: uniform(`filterParams${l.level}`, params) } },
      ],
      l.size,
    );
  }
  pass.end();
  const atlas = planCubeAtlas(device, texture, 'ReferenceEnvironment');
  atlas.encode(encoder);
  device.queue.submit([encoder.finish()]);
  releaseAfterSubmittedWork(device, [chain, ...uniforms, ...atlas.scratch]);

  return {
    texture,
    atlas: atlas.atlas,
    levels,
    destroy: () => {
      texture.destroy();
      atlas.atlas.texture.destroy();
    },
  };
}

/** Uploads `image` (createEquirectTexture), builds from it and lets the upload go once the build is recorded. */
export function buildReferenceEnvironmentFromImage(
  device: GPUDevice,
  image: HdrImage,
  options: ReferenceEnvironmentOptions = {},
): ReferenceEnvironment {
  const equirect = createEquirectTexture(device, image);
  try {
    return buildReferenceEnvironment(device, equirect, options);
  } finally {
    releaseAfterSubmittedWork(device, [equirect]);
  }
}
