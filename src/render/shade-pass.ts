import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import {
  backgroundVec4,
  SHADE_FRAME_LAYOUT,
  shadeInputEntries,
  writeShadeFrameHead,
  type ShadeFrameHead,
} from './shade-uniform.ts';
import { writeUniform } from '../gpu/uniform-layout.ts';
import { BindGroupCache } from './bind-group-cache.ts';
import { drawFullscreen } from './fullscreen-draw.ts';
import { gbufferLayoutWgsl, type GBufferLayout } from './gbuffer-pass.ts';

/** What a shading pass can show, in the order of the shaders' `VIEW` override. */
export const DEBUG_VIEWS = [
  'shaded',
  'base',
  'normal',
  'roughness',
  'reflectance',
  'albedo',
  'env',
  'alpha',
  'depth',
] as const;
export type DebugView = (typeof DEBUG_VIEWS)[number];

/** Bytes of the uniform (SHADE_FRAME_LAYOUT: camera basis + position, environment rotation, background, viewport, material override). */
export const SHADE_UNIFORM_BYTES = SHADE_FRAME_LAYOUT.size;

export interface ShadeInputs {
  /** base, normal, albedo, surface (GBufferPass order). */
  readonly gbuffer: readonly GPUTextureView[];
  /** The reference environment's mip atlas (ReferenceEnvironment.atlas.view). */
  readonly environment: GPUTextureView;
  readonly brdfLut: GPUTexture;
  /** The linear equirect, needed when the background is the environment. */
  readonly sky?: GPUTextureView;
}

/** Solid colour in [0, 1] (the reference uses white or black), the environment itself, or transparent. */
export type Background = readonly [number, number, number] | 'environment' | null;

export interface ShadeFrame extends ShadeFrameHead {
  readonly background: Background;
}

/**
 * The fullscreen shading pass of `reference` mode (shaders/render/shade-reference.wgsl): reads the four G-buffer
 * targets, the reference environment's mips and the BRDF LUT, writes display values in [0, 1] to an 8-bit target.
 * One pipeline per debug view (a WGSL override), made on first use.
 */
export class ReferenceShadePass {
  private readonly device: GPUDevice;
  private readonly format: GPUTextureFormat;
  private readonly modules = new Map<'sky' | 'solid', GPUShaderModule>();
  /** Keyed by pipelineKey (a number: no string is built per frame). */
  private readonly pipelines = new Map<number, GPURenderPipeline>();
  private readonly bindGroups = new BindGroupCache();
  private readonly uniform: GPUBuffer;
  /** The uniform's contents, written in place each frame (writeBuffer copies them at once). */
  private readonly uniformData = new ArrayBuffer(SHADE_UNIFORM_BYTES);
  private readonly sampler: GPUSampler;
  private readonly layout: GBufferLayout;

  /** `layout`: the G-buffer layout it decodes (GBufferPass's). */
  constructor(device: GPUDevice, format: GPUTextureFormat, layout: GBufferLayout = 'precise') {
    this.device = device;
    this.format = format;
    this.layout = layout;
    this.uniform = device.createBuffer({
      label: 'ReferenceShadePass.uniform',
      size: SHADE_UNIFORM_BYTES,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    // nvdiffrast's linear + clamp: texel centres at (i + ½)/256.
    this.sampler = device.createSampler({
      label: 'ReferenceShadePass.lutSampler',
      magFilter: 'linear',
      minFilter: 'linear',
    });
  }

  /** The sky variant binds the equirect; the solid one has no such binding at all. */
  private module(background: 'sky' | 'solid'): GPUShaderModule {
    let m = this.modules.get(background);
    if (!m) {
      const layout = gbufferLayoutWgsl(this.layout);
      const sources = {
        ...SHADER_SOURCES,
        ...layout.sources,
        'render/shade-background-select.wgsl': `#include "render/background-${background}.wgsl"\n`,
      };
      m = this.device.createShaderModule({
        label: `ReferenceShadePass.${background}.${this.layout}`,
        code: composeWgsl('render/shade-reference.wgsl', sources, layout.prelude),
      });
      this.modules.set(background, m);
    }
    return m;
  }

  private pipeline(view: DebugView, background: 'sky' | 'solid', materialOverride: boolean): GPURenderPipeline {
    const key = (DEBUG_VIEWS.indexOf(view) * 2 + (background === 'sky' ? 1 : 0)) * 2 + (materialOverride ? 1 : 0);
    let p = this.pipelines.get(key);
    if (!p) {
      const module = this.module(background);
      p = this.device.createRenderPipeline({
        label: `ReferenceShadePass.${view}/${background}${materialOverride ? '/override' : ''}`,
        layout: 'auto',
        vertex: { module, entryPoint: 'vs_fullscreen' },
        fragment: {
          module,
          entryPoint: 'fs_main',
          targets: [{ format: this.format }],
          constants: { VIEW: DEBUG_VIEWS.indexOf(view), MATERIAL_OVERRIDE: materialOverride ? 1 : 0 },
        },
        primitive: { topology: 'triangle-list' },
      });
      this.pipelines.set(key, p);
    }
    return p;
  }

  encode(
    encoder: GPUCommandEncoder,
    target: GPUTextureView,
    inputs: ShadeInputs,
    frame: ShadeFrame,
    view: DebugView = 'shaded',
    timestampWrites?: GPURenderPassTimestampWrites,
  ): void {
    const u = this.uniformData;
    writeShadeFrameHead(u, frame);
    writeUniform(SHADE_FRAME_LAYOUT, u, { background: backgroundVec4(frame.background) });
    this.device.queue.writeBuffer(this.uniform, 0, u);
    const sky = frame.background === 'environment';
    if (sky && !inputs.sky) throw new Error('ReferenceShadePass: the environment background needs the sky texture');
    const pipeline = this.pipeline(view, sky ? 'sky' : 'solid', !!frame.materialOverride);
    const skyView = sky ? inputs.sky! : null;
    const [base, normal, albedo, surface] = inputs.gbuffer;
    const bindGroup = this.bindGroups.get(
      pipeline,
      [base, normal, albedo, surface, inputs.environment, inputs.brdfLut, skyView],
      () =>
        this.device.createBindGroup({
          label: 'ReferenceShadePass.bindGroup',
          layout: pipeline.getBindGroupLayout(0),
          entries: shadeInputEntries(
            inputs.gbuffer,
            inputs.environment,
            inputs.brdfLut,
            this.sampler,
            this.uniform,
            skyView,
          ),
        }),
    );
    drawFullscreen(encoder, `ReferenceShadePass.${view}`, target, pipeline, bindGroup, timestampWrites);
  }

  destroy(): void {
    this.uniform.destroy();
  }
}
