import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import type { Mat3 } from '../ibl/environment-rotation.ts';

/**
 * The fullscreen shading pass of `reference` mode (shaders/render/shade-reference.wgsl): reads the four G-buffer
 * targets, the reference environment's mips and the BRDF LUT, writes display values in [0, 1] to an 8-bit target.
 * One pipeline per debug view (a WGSL override), made on first use.
 */
export const DEBUG_VIEWS = ['shaded', 'base', 'normal', 'roughness', 'reflectance', 'albedo', 'env', 'alpha', 'depth'] as const;
export type DebugView = (typeof DEBUG_VIEWS)[number];

/** Uniform: 9 vec4f (camera basis + position, environment rotation, background, viewport). */
export const SHADE_UNIFORM_BYTES = 9 * 16;

export interface ShadeInputs {
  /** base, normal, albedo, surface (GBufferPass order). */
  readonly gbuffer: readonly GPUTextureView[];
  /** The reference environment's 2d-array view of all mips. */
  readonly environment: GPUTextureView;
  readonly brdfLut: GPUTexture;
}

export interface ShadeFrame {
  /** World → camera (gl-matrix lookAt, column-major). */
  readonly view: Float32Array;
  readonly cameraPosition: readonly [number, number, number];
  readonly focal: number;
  readonly width: number;
  readonly height: number;
  /** World → environment directions (environmentRotation). */
  readonly environmentRotation: Mat3;
  /** Solid background (reference: white or black), or null for transparent. */
  readonly background: readonly [number, number, number] | null;
  /** The depth view shows depth/far. */
  readonly far: number;
}

export class ReferenceShadePass {
  private readonly device: GPUDevice;
  private readonly format: GPUTextureFormat;
  private readonly module: GPUShaderModule;
  private readonly pipelines = new Map<DebugView, GPURenderPipeline>();
  private readonly uniform: GPUBuffer;
  private readonly sampler: GPUSampler;

  constructor(device: GPUDevice, format: GPUTextureFormat) {
    this.device = device;
    this.format = format;
    this.module = device.createShaderModule({ label: 'ReferenceShadePass', code: composeWgsl('render/shade-reference.wgsl', SHADER_SOURCES) });
    this.uniform = device.createBuffer({ label: 'ReferenceShadePass.uniform', size: SHADE_UNIFORM_BYTES, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    // nvdiffrast's linear + clamp: texel centres at (i + ½)/256.
    this.sampler = device.createSampler({ label: 'ReferenceShadePass.lutSampler', magFilter: 'linear', minFilter: 'linear' });
  }

  private pipeline(view: DebugView): GPURenderPipeline {
    let p = this.pipelines.get(view);
    if (!p) {
      p = this.device.createRenderPipeline({
        label: `ReferenceShadePass.${view}`,
        layout: 'auto',
        vertex: { module: this.module, entryPoint: 'vs_fullscreen' },
        fragment: { module: this.module, entryPoint: 'fs_main', targets: [{ format: this.format }], constants: { VIEW: DEBUG_VIEWS.indexOf(view) } },
        primitive: { topology: 'triangle-list' },
      });
      this.pipelines.set(view, p);
    }
    return p;
  }

  encode(encoder: GPUCommandEncoder, target: GPUTextureView, inputs: ShadeInputs, frame: ShadeFrame, view: DebugView = 'shaded'): void {
    const v = frame.view;
    // The camera → world rotation is the transpose of the view matrix's rotation (column-major: row k = v[k], v[4+k], v[8+k]).
    const u = new Float32Array(SHADE_UNIFORM_BYTES / 4);
    u.set([v[0], v[4], v[8], 0], 0);
    u.set([v[1], v[5], v[9], 0], 4);
    u.set([v[2], v[6], v[10], 0], 8);
    u.set([...frame.cameraPosition, 0], 12);
    const m = frame.environmentRotation;
    u.set([m[0], m[1], m[2], 0], 16);
    u.set([m[3], m[4], m[5], 0], 20);
    u.set([m[6], m[7], m[8], 0], 24);
    u.set(frame.background ? [...frame.background, 1] : [0, 0, 0, 0], 28);
    u.set([frame.width, frame.height, frame.focal, 1 / frame.far], 32);
    this.device.queue.writeBuffer(this.uniform, 0, u);
    const pipeline = this.pipeline(view);
    const [base, normal, albedo, surface] = inputs.gbuffer;
    const bindGroup = this.device.createBindGroup({
      label: 'ReferenceShadePass.bindGroup',
      layout: pipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: base },
        { binding: 1, resource: normal },
        { binding: 2, resource: albedo },
        { binding: 3, resource: surface },
        { binding: 4, resource: inputs.environment },
        { binding: 5, resource: inputs.brdfLut.createView({ label: 'ReferenceShadePass.lut' }) },
        { binding: 6, resource: this.sampler },
        { binding: 7, resource: { buffer: this.uniform } },
      ],
    });
    const pass = encoder.beginRenderPass({ label: `ReferenceShadePass.${view}`, colorAttachments: [{ view: target, loadOp: 'clear', storeOp: 'store', clearValue: { r: 0, g: 0, b: 0, a: 0 } }] });
    pass.setPipeline(pipeline);
    pass.setBindGroup(0, bindGroup);
    pass.draw(3);
    pass.end();
  }

  destroy(): void {
    this.uniform.destroy();
  }
}
