import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';

/** Side of the LUT in texels (n·v across, roughness down). */
export const BRDF_LUT_SIZE = 256;
export const BRDF_LUT_FORMAT: GPUTextureFormat = 'rg16float';
/**
 * Hammersley points per texel. Grazing n·v converges slowly (the integrand peaks at n·h → 0), so the columns with
 * n·v < 0.25 take BRDF_LUT_GRAZING_SAMPLES, the rest BRDF_LUT_SAMPLES: the extra cost goes to the part of the table
 * that silhouettes and grazing reflections read (bench/README.md, ibl: the errors of each count).
 * tests/ibl/brdf-lut.test.ts measures it on the GPU.
 */
export const BRDF_LUT_SAMPLES = 4096;
export const BRDF_LUT_GRAZING_SAMPLES = 16384;
/** Columns 0 … BRDF_LUT_GRAZING_COLUMNS − 1 (n·v < 0.25) take the grazing sample count. */
export const BRDF_LUT_GRAZING_COLUMNS = 64;

/** Points used for LUT column `col` (the estimator the GPU evaluates there). */
export function brdfLutSamples(
  col: number,
  samples = BRDF_LUT_SAMPLES,
  grazingSamples = BRDF_LUT_GRAZING_SAMPLES,
): number {
  return col < BRDF_LUT_GRAZING_COLUMNS ? grazingSamples : samples;
}

export interface BrdfLutOptions {
  readonly samples?: number;
  readonly grazingSamples?: number;
}

/**
 * The split-sum BRDF LUT of the reference profile (refgaussian.md §2.4): DFG with height-correlated Smith GGX,
 * α = roughness², row = roughness, column = n·v, texel centres (i + .5)/256; channel 0 = A (scale on F0),
 * channel 1 = B (bias). Built once per device by shaders/ibl/brdf-lut.wgsl.
 *
 * Stored as rg16float: filterable on every WebGPU device (Safari lacks float32-filterable). rg16float is no
 * storage format in core WebGPU, so the shader writes pack2x16float words to a buffer that is copied into it.
 *
 * Records the LUT build on the device's queue and returns the texture (usable at once; the queue orders it).
 */
export function createBrdfLut(device: GPUDevice, options: BrdfLutOptions = {}): GPUTexture {
  const samples = options.samples ?? BRDF_LUT_SAMPLES;
  const grazing = options.grazingSamples ?? BRDF_LUT_GRAZING_SAMPLES;
  const size = BRDF_LUT_SIZE;
  const prelude = [
    `const LUT_SIZE: u32 = ${size}u;`,
    `const SAMPLE_COUNT: u32 = ${samples}u;`,
    `const GRAZING_SAMPLE_COUNT: u32 = ${grazing}u;`,
    `const GRAZING_COLUMNS: u32 = ${BRDF_LUT_GRAZING_COLUMNS}u;`,
  ].join('\n');
  const code = composeWgsl('ibl/brdf-lut.wgsl', SHADER_SOURCES, prelude);
  const module = device.createShaderModule({ label: 'BrdfLut.shader', code });
  const pipeline = device.createComputePipeline({
    label: 'BrdfLut.pipeline',
    layout: 'auto',
    compute: { module, entryPoint: 'main' },
  });
  const bytesPerRow = size * 4;
  const words = device.createBuffer({
    label: 'BrdfLut.words',
    size: bytesPerRow * size,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
  });
  const texture = device.createTexture({
    label: 'BrdfLut.texture',
    size: [size, size],
    format: BRDF_LUT_FORMAT,
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST | GPUTextureUsage.COPY_SRC,
  });
  const bindGroup = device.createBindGroup({
    label: 'BrdfLut.bindGroup',
    layout: pipeline.getBindGroupLayout(0),
    entries: [{ binding: 0, resource: { buffer: words } }],
  });
  const encoder = device.createCommandEncoder({ label: 'BrdfLut.encoder' });
  const pass = encoder.beginComputePass({ label: 'BrdfLut.pass' });
  pass.setPipeline(pipeline);
  pass.setBindGroup(0, bindGroup);
  pass.dispatchWorkgroups(Math.ceil(size / 8), Math.ceil(size / 8));
  pass.end();
  encoder.copyBufferToTexture({ buffer: words, bytesPerRow }, { texture }, [size, size]);
  device.queue.submit([encoder.finish()]);
  releaseAfterSubmittedWork(device, [words]);
  return texture;
}

const lutPerDevice = new WeakMap<GPUDevice, GPUTexture>();

/** The device's shared LUT, built on first use. */
export function brdfLutFor(device: GPUDevice): GPUTexture {
  let lut = lutPerDevice.get(device);
  if (!lut) {
    lut = createBrdfLut(device);
    lutPerDevice.set(device, lut);
  }
  return lut;
}
