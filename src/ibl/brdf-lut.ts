import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';

/**
 * The split-sum BRDF LUT of the reference profile (refgaussian.md §2.4): DFG with height-correlated Smith GGX,
 * α = roughness², row = roughness, column = n·v, texel centres (i + .5)/256; channel 0 = A (scale on F0),
 * channel 1 = B (bias). Built once per device by shaders/ibl/brdf-lut.wgsl.
 *
 * Stored as rg16float: filterable on every WebGPU device (Safari lacks float32-filterable). rg16float is no
 * storage format in core WebGPU, so the shader writes pack2x16float words to a buffer that is copied into it.
 */
export const BRDF_LUT_SIZE = 256;
export const BRDF_LUT_FORMAT: GPUTextureFormat = 'rg16float';
/**
 * Hammersley points per texel. Grazing n·v converges slowly (the integrand peaks at n·h → 0): against a 2^18-point
 * float64 integral, 1024 points leave up to 0.012 absolute error, 4096 up to 0.006 (about 0.001 for n·v ≥ 0.25);
 * tests/ibl/brdf-lut.test.ts measures it.
 */
export const BRDF_LUT_SAMPLES = 4096;

export interface BrdfLutOptions {
  readonly samples?: number;
}

/** Records the LUT build on the device's queue and returns the texture (usable at once; the queue orders it). */
export function createBrdfLut(device: GPUDevice, options: BrdfLutOptions = {}): GPUTexture {
  const samples = options.samples ?? BRDF_LUT_SAMPLES;
  const size = BRDF_LUT_SIZE;
  const code = composeWgsl('ibl/brdf-lut.wgsl', SHADER_SOURCES, `const LUT_SIZE: u32 = ${size}u;\nconst SAMPLE_COUNT: u32 = ${samples}u;`);
  const module = device.createShaderModule({ label: 'BrdfLut.shader', code });
  const pipeline = device.createComputePipeline({ label: 'BrdfLut.pipeline', layout: 'auto', compute: { module, entryPoint: 'main' } });
  const bytesPerRow = size * 4;
  const words = device.createBuffer({ label: 'BrdfLut.words', size: bytesPerRow * size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
  const texture = device.createTexture({
    label: 'BrdfLut.texture',
    size: [size, size],
    format: BRDF_LUT_FORMAT,
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST | GPUTextureUsage.COPY_SRC,
  });
  const bindGroup = device.createBindGroup({ label: 'BrdfLut.bindGroup', layout: pipeline.getBindGroupLayout(0), entries: [{ binding: 0, resource: { buffer: words } }] });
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
