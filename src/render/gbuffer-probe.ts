import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { RelightError } from '../errors.ts';
import { GBUFFER_HAS_DEPTH, gbufferLayoutWgsl, type GBufferLayout } from './gbuffer-pass.ts';
import type { PinholeCamera } from './camera.ts';

/** The relit G-buffer a frame drew, as a probe reads it: its targets, layout, and the camera and depth scale it was drawn with. */
export interface DrawnGBuffer {
  readonly views: readonly GPUTextureView[];
  readonly layout: GBufferLayout;
  readonly camera: PinholeCamera;
  /** The surface target holds Σw·depth / depthFar. */
  readonly depthFar: number;
}

/** One pixel of the G-buffer: coverage α, Σw·depth (view depth, world units; null in a layout without depth) and Σw·n. */
export interface GBufferPixel {
  readonly alpha: number;
  readonly depthSum: number | null;
  readonly normalSum: readonly [number, number, number];
}

/** A pixel index to read (column, row from the top), clamped into the targets by the probe. */
export interface ProbePixel {
  readonly x: number;
  readonly y: number;
}

const FLOATS_PER_PIXEL = 8;
const WORKGROUP = 64;

/**
 * Reads a few pixels of a drawn relit G-buffer back to the CPU: a compute pass decodes them with the layout's own
 * WGSL (shaders/render/gbuffer-probe.wgsl) into a small buffer, copied to a mappable one and read with mapAsync,
 * so the frame never waits for it (the answer comes a frame or more later). One pipeline per layout, made on first
 * use; the buffers are made per read (a few hundred bytes).
 */
export class GBufferProbe {
  readonly device: GPUDevice;
  private readonly pipelines = new Map<GBufferLayout, GPUComputePipeline>();

  constructor(device: GPUDevice) {
    this.device = device;
  }

  /** Records and submits the read of `pixels` from `gbuffer` now; resolves with one sample per pixel, in order. */
  async read(gbuffer: DrawnGBuffer, pixels: readonly ProbePixel[]): Promise<GBufferPixel[]> {
    if (gbuffer.views.length !== 4) throw new RelightError('internal', 'GBufferProbe: a relit G-buffer has 4 targets');
    if (pixels.length === 0) return [];
    const device = this.device;
    const { width, height } = gbuffer.camera;
    const indices = new Uint32Array(pixels.length * 2);
    pixels.forEach((p, i) => {
      indices[2 * i] = clampIndex(p.x, width);
      indices[2 * i + 1] = clampIndex(p.y, height);
    });
    const outBytes = pixels.length * FLOATS_PER_PIXEL * 4;
    const input = device.createBuffer({
      label: 'GBufferProbe.pixels',
      size: indices.byteLength,
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
    });
    const output = device.createBuffer({
      label: 'GBufferProbe.samples',
      size: outBytes,
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
    });
    const staging = device.createBuffer({
      label: 'GBufferProbe.staging',
      size: outBytes,
      usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
    });
    try {
      device.queue.writeBuffer(input, 0, indices);
      const pipeline = this.pipeline(gbuffer.layout);
      const bindGroup = device.createBindGroup({
        label: 'GBufferProbe.bindGroup',
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          ...gbuffer.views.map((view, binding) => ({ binding, resource: view })),
          { binding: 4, resource: { buffer: input } },
          { binding: 5, resource: { buffer: output } },
        ],
      });
      const encoder = device.createCommandEncoder({ label: 'GBufferProbe' });
      const pass = encoder.beginComputePass({ label: 'GBufferProbe' });
      pass.setPipeline(pipeline);
      pass.setBindGroup(0, bindGroup);
      pass.dispatchWorkgroups(Math.ceil(pixels.length / WORKGROUP));
      pass.end();
      encoder.copyBufferToBuffer(output, 0, staging, 0, outBytes);
      device.queue.submit([encoder.finish()]);
      await staging.mapAsync(GPUMapMode.READ);
      const f = new Float32Array(staging.getMappedRange().slice(0));
      staging.unmap();
      const hasDepth = GBUFFER_HAS_DEPTH[gbuffer.layout];
      return pixels.map((_, i) => {
        const o = i * FLOATS_PER_PIXEL;
        return {
          alpha: f[o],
          depthSum: hasDepth ? f[o + 1] * gbuffer.depthFar : null,
          normalSum: [f[o + 4], f[o + 5], f[o + 6]] as const,
        };
      });
    } finally {
      input.destroy();
      output.destroy();
      staging.destroy();
    }
  }

  private pipeline(layout: GBufferLayout): GPUComputePipeline {
    let p = this.pipelines.get(layout);
    if (!p) {
      const wgsl = gbufferLayoutWgsl(layout);
      const module = this.device.createShaderModule({
        label: `GBufferProbe.${layout}`,
        code: composeWgsl('render/gbuffer-probe.wgsl', { ...SHADER_SOURCES, ...wgsl.sources }, wgsl.prelude),
      });
      p = this.device.createComputePipeline({
        label: `GBufferProbe.${layout}`,
        layout: 'auto',
        compute: { module, entryPoint: 'probe' },
      });
      this.pipelines.set(layout, p);
    }
    return p;
  }
}

function clampIndex(v: number, size: number): number {
  return Math.min(size - 1, Math.max(0, Math.floor(v)));
}
