import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { splatLayoutWgsl } from '../format/splat-layout.ts';
import { writeUniform, type UniformLayout } from '../gpu/uniform-layout.ts';
import type { SplatBuffers } from './splat-buffers.ts';

/** The G-buffer's targets, in attachment order (a colour scene has only `base`). */
export type GBufferTarget = 'base' | 'normal' | 'albedo' | 'surface';
export type GBufferLayout = 'precise' | 'compact';
export const GBUFFER_LAYOUTS: readonly GBufferLayout[] = ['precise', 'compact'];
export const GBUFFER_LAYOUT_FORMATS: Readonly<
  Record<GBufferLayout, Readonly<Record<GBufferTarget, GPUTextureFormat>>>
> = {
  precise: { base: 'rgba16float', normal: 'rgba16float', albedo: 'rgb10a2unorm', surface: 'rgb10a2unorm' },
  compact: { base: 'rgb10a2unorm', normal: 'rgb10a2unorm', albedo: 'rgb10a2unorm', surface: 'rgb10a2unorm' },
};
/** The precise layout's formats, which are also the colour path's (its base target alone). */
export const GBUFFER_FORMATS = GBUFFER_LAYOUT_FORMATS.precise;
/**
 * The compact layout stores Σw·base / GBUFFER_BASE_RANGE: base colours (SH + 0.5, unbounded above) sum to at most this
 * per pixel before they clamp: a capture's base colours pass 1 (guitar.ply's stay under 2: bench/README.md, draw);
 * the step is 2/1023.
 */
export const GBUFFER_BASE_RANGE = 2;
/** Which layouts keep Σw·depth (the depth debug view's only input). */
export const GBUFFER_HAS_DEPTH: Readonly<Record<GBufferLayout, boolean>> = { precise: true, compact: false };

/** WGSL sources selecting a layout's encode/decode (render/gbuffer-layout-select.wgsl) and its prelude constants. */
export function gbufferLayoutWgsl(layout: GBufferLayout): {
  readonly sources: Readonly<Record<string, string>>;
  readonly prelude: string;
} {
  return {
    sources: { 'render/gbuffer-layout-select.wgsl': `#include "render/gbuffer-layout-${layout}.wgsl"\n` },
    prelude: `const GBUFFER_BASE_RANGE: f32 = ${GBUFFER_BASE_RANGE.toFixed(1)};\n`,
  };
}
export const MATERIAL_TARGETS: readonly GBufferTarget[] = ['base', 'normal', 'albedo', 'surface'];
export const COLOR_TARGETS: readonly GBufferTarget[] = ['base'];
/** The reference's near cull: centres and hits nearer than this (view depth) are skipped. */
export const SURFEL_NEAR = 0.2;
/** Frame (shaders/render/gbuffer-common.wgsl): view_proj, view, camera + drawn count, viewport + 1/far + focal. */
export const GBUFFER_FRAME_LAYOUT: UniformLayout<'viewProj' | 'view' | 'camera' | 'viewport'> = {
  struct: 'Frame',
  shader: 'render/gbuffer-common.wgsl',
  size: 160,
  fields: {
    viewProj: { offset: 0, type: 'mat4x4f' },
    view: { offset: 64, type: 'mat4x4f' },
    camera: { offset: 128, type: 'vec4f' },
    viewport: { offset: 144, type: 'vec4f' },
  },
};
export const GBUFFER_FRAME_BYTES = GBUFFER_FRAME_LAYOUT.size;
/**
 * Splat quads per instance (gbuffer-common.wgsl's quad_vertex): one instance of 4 vertices per splat spends most of
 * SwiftShader's vertex time on per-instance overhead. 128 quads = 512 vertices, indexable by u16.
 */
export const QUADS_PER_INSTANCE = 128;
/** Two triangles per quad over its corners 0–3 (corner bits: x = bit 0, y = bit 1). */
const QUAD_INDICES = Uint16Array.from(
  { length: QUADS_PER_INSTANCE * 6 },
  (_, i) => 4 * Math.floor(i / 6) + [0, 1, 2, 2, 1, 3][i % 6],
);

export interface GBufferFrame {
  readonly viewProjection: Float32Array;
  readonly view: Float32Array;
  readonly cameraPosition: readonly [number, number, number];
  readonly width: number;
  readonly height: number;
  /** Focal length in pixels (the EWA projection's Jacobian; unused by surfels). */
  readonly focal: number;
  /**
   * The surface target stores Σw·depth/depthFar as 10-bit unorm: depths past depthFar saturate (the depth debug
   * view is the only reader).
   */
  readonly depthFar: number;
}

const BLEND: GPUBlendState = {
  color: { srcFactor: 'one', dstFactor: 'one-minus-src-alpha', operation: 'add' },
  alpha: { srcFactor: 'one', dstFactor: 'one-minus-src-alpha', operation: 'add' },
};

/**
 * The G-buffer pass: premultiplied "over" blending of every visible splat, back to front, into the targets of a
 * layout. The relit (material) targets hold the reference's unnormalised sums Σw·x (w = α·T) of base colour, normal,
 * albedo, reflectance, roughness and α, in one of two layouts (shaders/render/gbuffer-layout-<layout>.wgsl encodes
 * and decodes them, for this pass and the shading passes alike):
 *   precise  base, normal rgba16float (each with α); albedo, surface (refl, rough, depth/far) rgb10a2unorm: 24 B/px
 *   compact  all four rgb10a2unorm: base / GBUFFER_BASE_RANGE, (n + 1)/2, albedo, (refl, rough, α); no depth: 16 B/px
 * Every target blends with the fragment's own α (src = one, dst = one − src_alpha), which comes from the shader
 * output whatever the target stores, so the 2-bit alpha of the unorm targets is never read. Albedo and surface were
 * rgba16float: 10-bit unorm sums (each blend step rounded to 1/2046) cost 24 instead of 32 B per pixel of memory,
 * and bandwidth is the draw's physical limit (bench/README.md, draw: the G-buffer's time before and after).
 * (Against maxColorAttachmentBytesPerSample an rgb10a2unorm target still counts 8 B, webgpu-safari.md: 4 × 8 = 32,
 * the default limit exactly.) The precise layout keeps the normal in f16: a mirror shows the reflection direction's
 * 10-bit step; the compact layout makes that trade for a third less memory and bandwidth (bench/README.md, draw:
 * "G-buffer layouts: error against time" gives both sides).
 * Surfels (2DGS, Ref-Gaussian) are intersected exactly (shaders/render/gbuffer-surfel.wgsl), 3D Gaussians (3DGS)
 * splatted with EWA (gbuffer-ewa.wgsl). Scenes without material (2DGS, 3DGS) get the base target alone, in f16
 * whatever the layout. One pipeline per (kind, SH degree, layout): the SH stream is bound only when the scene has
 * one, the material targets only when it has material; no per-pixel branch on what the scene lacks.
 */
export class GBufferPass {
  readonly targets: readonly GBufferTarget[];
  /** The material targets' layout (a scene without material has the precise layout's base target). */
  readonly layout: GBufferLayout;
  readonly formats: readonly GPUTextureFormat[];
  private readonly device: GPUDevice;
  private readonly splats: SplatBuffers;
  private readonly pipeline: GPURenderPipeline;
  private readonly frameBuffer: GPUBuffer;
  /** The frame uniform's contents, written in place each frame (writeBuffer copies them at once). */
  private readonly frameData = new ArrayBuffer(GBUFFER_FRAME_BYTES);
  private readonly quadIndices: GPUBuffer;
  private readonly bindGroup: GPUBindGroup;

  constructor(device: GPUDevice, splats: SplatBuffers, layout: GBufferLayout = 'precise') {
    this.device = device;
    this.splats = splats;
    const material = splats.kind === 'ref-gaussian';
    this.targets = material ? MATERIAL_TARGETS : COLOR_TARGETS;
    this.layout = material ? layout : 'precise';
    this.formats = this.targets.map((t) => GBUFFER_LAYOUT_FORMATS[this.layout][t]);
    const layoutWgsl = gbufferLayoutWgsl(this.layout);
    const sources = {
      ...SHADER_SOURCES,
      ...layoutWgsl.sources,
      'render/gbuffer-sh-select.wgsl':
        splats.shDegree > 0 ? '#include "render/gbuffer-sh.wgsl"\n' : '#include "render/gbuffer-no-sh.wgsl"\n',
    };
    const prelude = `${splatLayoutWgsl(splats.kind, splats.shDegree)}const SURFEL_NEAR: f32 = ${SURFEL_NEAR};\nconst QUADS_PER_INSTANCE: u32 = ${QUADS_PER_INSTANCE}u;\n${layoutWgsl.prelude}`;
    const shader = splats.kind === '3dgs' ? 'render/gbuffer-ewa.wgsl' : 'render/gbuffer-surfel.wgsl';
    const label = `GBufferPass.${splats.kind}.sh${splats.shDegree}${material ? `.${this.layout}` : ''}`;
    const module = device.createShaderModule({ label, code: composeWgsl(shader, sources, prelude) });
    this.pipeline = device.createRenderPipeline({
      label,
      layout: 'auto',
      vertex: { module, entryPoint: 'vs_main' },
      fragment: {
        module,
        entryPoint: material ? 'fs_material' : 'fs_color',
        targets: this.formats.map((format) => ({ format, blend: BLEND })),
      },
      primitive: { topology: 'triangle-list' },
    });
    this.quadIndices = device.createBuffer({
      label: 'GBufferPass.quadIndices',
      size: QUAD_INDICES.byteLength,
      usage: GPUBufferUsage.INDEX | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(this.quadIndices, 0, QUAD_INDICES);
    this.frameBuffer = device.createBuffer({
      label: 'GBufferPass.frame',
      size: GBUFFER_FRAME_BYTES,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    const entries: GPUBindGroupEntry[] = [
      { binding: 0, resource: { buffer: splats.records } },
      { binding: 1, resource: { buffer: splats.quantization } },
      { binding: 2, resource: { buffer: splats.order } },
      { binding: 3, resource: { buffer: this.frameBuffer } },
    ];
    if (splats.shRest) entries.push({ binding: 4, resource: { buffer: splats.shRest } });
    this.bindGroup = device.createBindGroup({
      label: 'GBufferPass.bindGroup',
      layout: this.pipeline.getBindGroupLayout(0),
      entries,
    });
  }

  /** Writes the frame uniform and records the pass into `encoder`, clearing the targets (views in `targets` order). */
  encode(
    encoder: GPUCommandEncoder,
    views: readonly GPUTextureView[],
    frame: GBufferFrame,
    timestampWrites?: GPURenderPassTimestampWrites,
  ): void {
    if (views.length !== this.targets.length)
      throw new Error(`GBufferPass: ${views.length} target views for ${this.targets.length} targets`);
    const u = this.frameData;
    const F = GBUFFER_FRAME_LAYOUT.fields;
    writeUniform(GBUFFER_FRAME_LAYOUT, u, {
      viewProj: frame.viewProjection,
      view: frame.view,
      camera: frame.cameraPosition,
      viewport: [frame.width, frame.height, 1 / frame.depthFar, frame.focal],
    });
    // camera.w holds the bits of the u32 count of splats to draw.
    new Uint32Array(u, F.camera.offset + 12, 1)[0] = this.splats.visibleCount;
    this.device.queue.writeBuffer(this.frameBuffer, 0, u);
    const pass = encoder.beginRenderPass({
      label: 'GBufferPass',
      ...(timestampWrites ? { timestampWrites } : {}),
      colorAttachments: views.map((view) => ({
        view,
        loadOp: 'clear',
        storeOp: 'store',
        clearValue: { r: 0, g: 0, b: 0, a: 0 },
      })),
    });
    if (this.splats.visibleCount > 0) {
      pass.setPipeline(this.pipeline);
      pass.setBindGroup(0, this.bindGroup);
      pass.setIndexBuffer(this.quadIndices, 'uint16');
      pass.drawIndexed(QUAD_INDICES.length, Math.ceil(this.splats.visibleCount / QUADS_PER_INSTANCE));
    }
    pass.end();
  }

  destroy(): void {
    this.quadIndices.destroy();
    this.frameBuffer.destroy();
  }
}
