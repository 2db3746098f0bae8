import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { splatLayoutWgsl } from '../../src/format/splat-layout.ts';
import type { SplatBuffers } from '../../src/render/splat-buffers.ts';
import { TEST_SHADER_SOURCES } from './test-shader-sources.ts';

/** Entry file of the preview shader (tests/shaders/point-preview.wgsl). */
const POINT_PREVIEW_SHADER = 'tests/point-preview.wgsl';

/** Byte size of PreviewUniforms in tests/shaders/point-preview.wgsl: mat4x4f + vec4f. */
const UNIFORM_BYTES = 64 + 16;

export interface PointPreviewOptions {
  /** Side of each point's square in pixels (default 2.5). */
  readonly pointSize?: number;
  /** Colour the target is cleared to; premultiplied, as the target stores it (default opaque dark grey). */
  readonly clearColor?: GPUColorDict;
}

export interface ViewportSize {
  readonly width: number;
  readonly height: number;
}

/**
 * Test view of a loaded scene (the loader-worker browser test): each splat centre as a small screen-space square in its decoded colour,
 * drawn back to front from the scene's sorted `order` buffer with premultiplied alpha blending.
 * DOM-free: give it any colour target (a canvas texture, an offscreen texture).
 *
 * `encode` writes the view-projection into one uniform buffer, so encode at most once per queue
 * submission (the demo submits one command buffer per frame).
 */
export class PointPreviewPass {
  readonly pipeline: GPURenderPipeline;
  /** Premultiplied clear colour of the target. */
  clearColor: GPUColorDict;
  /** Point size in pixels. */
  pointSize: number;
  private readonly device: GPUDevice;
  private readonly buffers: SplatBuffers;
  private readonly uniforms: GPUBuffer;
  private readonly bindGroup: GPUBindGroup;
  private readonly staging = new Float32Array(UNIFORM_BYTES / 4);

  constructor(device: GPUDevice, format: GPUTextureFormat, buffers: SplatBuffers, options: PointPreviewOptions = {}) {
    this.device = device;
    this.buffers = buffers;
    this.pointSize = options.pointSize ?? 2.5;
    this.clearColor = options.clearColor ?? { r: 0.09, g: 0.095, b: 0.105, a: 1 };
    const code = composeWgsl(
      POINT_PREVIEW_SHADER,
      TEST_SHADER_SOURCES,
      splatLayoutWgsl(buffers.kind, buffers.shDegree),
    );
    const module = device.createShaderModule({ label: 'PointPreviewPass', code });
    const layout = device.createBindGroupLayout({
      label: 'PointPreviewPass',
      entries: [
        { binding: 0, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 1, visibility: GPUShaderStage.VERTEX, buffer: { type: 'uniform' } },
        { binding: 2, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 3, visibility: GPUShaderStage.VERTEX, buffer: { type: 'uniform' } },
      ],
    });
    const premultipliedOver: GPUBlendComponent = {
      srcFactor: 'one',
      dstFactor: 'one-minus-src-alpha',
      operation: 'add',
    };
    this.pipeline = device.createRenderPipeline({
      label: 'PointPreviewPass',
      layout: device.createPipelineLayout({ label: 'PointPreviewPass', bindGroupLayouts: [layout] }),
      vertex: { module, entryPoint: 'vs_main' },
      fragment: {
        module,
        entryPoint: 'fs_main',
        targets: [{ format, blend: { color: premultipliedOver, alpha: premultipliedOver } }],
      },
      primitive: { topology: 'triangle-strip' },
    });
    this.uniforms = device.createBuffer({
      label: 'PointPreviewPass.uniforms',
      size: UNIFORM_BYTES,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    this.bindGroup = device.createBindGroup({
      label: 'PointPreviewPass',
      layout,
      entries: [
        { binding: 0, resource: { buffer: buffers.records } },
        { binding: 1, resource: { buffer: buffers.quantization } },
        { binding: 2, resource: { buffer: buffers.order } },
        { binding: 3, resource: { buffer: this.uniforms } },
      ],
    });
  }

  /**
   * Like the constructor, but reports shader and pipeline validation errors as a rejected promise
   * instead of an uncaptured device error.
   */
  static async create(
    device: GPUDevice,
    format: GPUTextureFormat,
    buffers: SplatBuffers,
    options: PointPreviewOptions = {},
  ): Promise<PointPreviewPass> {
    device.pushErrorScope('validation');
    let pass: PointPreviewPass | null = null;
    let thrown: unknown = null;
    try {
      pass = new PointPreviewPass(device, format, buffers, options);
    } catch (e) {
      thrown = e;
    }
    const error = await device.popErrorScope();
    if (thrown !== null) throw thrown;
    if (error) {
      pass?.destroy();
      throw new Error(`PointPreviewPass: ${error.message}`);
    }
    return pass!;
  }

  /**
   * Clears `targetView` and draws the `visibleCount` splats of the order buffer.
   * `viewProj`: column-major clip-from-world matrix with WebGPU's [0, 1] depth range (gl-matrix
   * `perspectiveZO`); `viewport`: the target's size in pixels (a texture view does not know it).
   */
  encode(
    encoder: GPUCommandEncoder,
    targetView: GPUTextureView,
    viewProj: ArrayLike<number>,
    viewport: ViewportSize,
  ): void {
    const u = this.staging;
    for (let i = 0; i < 16; i++) u[i] = viewProj[i];
    u[16] = viewport.width;
    u[17] = viewport.height;
    u[18] = this.pointSize;
    u[19] = 0;
    this.device.queue.writeBuffer(this.uniforms, 0, u);
    const pass = encoder.beginRenderPass({
      label: 'PointPreviewPass',
      colorAttachments: [{ view: targetView, clearValue: this.clearColor, loadOp: 'clear', storeOp: 'store' }],
    });
    const count = Math.min(this.buffers.visibleCount, this.buffers.count);
    if (count > 0) {
      pass.setPipeline(this.pipeline);
      pass.setBindGroup(0, this.bindGroup);
      pass.draw(4, count);
    }
    pass.end();
  }

  destroy(): void {
    this.uniforms.destroy();
  }
}
