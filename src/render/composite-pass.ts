import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { RelightError } from '../errors.ts';
import { backgroundVec4, SHADE_FRAME_LAYOUT, writeShadeFrameHead, type ShadeFrameHead } from './shade-uniform.ts';
import { writeUniform } from '../gpu/uniform-layout.ts';
import { BindGroupCache } from './bind-group-cache.ts';
import { drawFullscreen } from './fullscreen-draw.ts';
import { DEBUG_VIEWS, SHADE_UNIFORM_BYTES, type Background, type DebugView } from './shade-pass.ts';

/** The debug views a scene without material can show. */
export const COLOR_DEBUG_VIEWS: readonly DebugView[] = ['shaded', 'base', 'alpha'];

export interface CompositeInputs {
  readonly color: GPUTextureView;
  /** The linear equirect, needed when the background is the environment (drawn as the reference draws its sky). */
  readonly sky?: GPUTextureView;
}

/**
 * The fullscreen pass of scenes without material (shaders/render/composite-color.wgsl): the G-buffer's colour
 * target over the background (solid, the sky, or transparent), no lighting, no IBL maps. One pipeline per
 * (debug view, background kind), made on first use; its bind group is made again only when the colour target or
 * the sky is another object than last frame's.
 */
export class CompositePass {
  private readonly device: GPUDevice;
  private readonly format: GPUTextureFormat;
  /** Keyed by view index × 2 + sky (no string is built per frame). */
  private readonly pipelines = new Map<number, GPURenderPipeline>();
  private readonly bindGroups = new BindGroupCache();
  private readonly uniform: GPUBuffer;
  /** The uniform's contents, written in place each frame (writeBuffer copies them at once). */
  private readonly uniformData = new ArrayBuffer(SHADE_UNIFORM_BYTES);

  constructor(device: GPUDevice, format: GPUTextureFormat) {
    this.device = device;
    this.format = format;
    this.uniform = device.createBuffer({
      label: 'CompositePass.uniform',
      size: SHADE_UNIFORM_BYTES,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
  }

  private pipeline(view: DebugView, background: 'sky' | 'solid'): GPURenderPipeline {
    const key = DEBUG_VIEWS.indexOf(view) * 2 + (background === 'sky' ? 1 : 0);
    let p = this.pipelines.get(key);
    if (!p) {
      const sources = {
        ...SHADER_SOURCES,
        'render/shade-background-select.wgsl': `#include "render/background-${background}.wgsl"\n`,
      };
      const module = this.device.createShaderModule({
        label: `CompositePass.${background}`,
        code: composeWgsl('render/composite-color.wgsl', sources),
      });
      p = this.device.createRenderPipeline({
        label: `CompositePass.${view}/${background}`,
        layout: 'auto',
        vertex: { module, entryPoint: 'vs_fullscreen' },
        fragment: {
          module,
          entryPoint: 'fs_main',
          targets: [{ format: this.format }],
          constants: { VIEW: DEBUG_VIEWS.indexOf(view) },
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
    inputs: CompositeInputs,
    frame: ShadeFrameHead & { readonly background: Background },
    view: DebugView,
    timestampWrites?: GPURenderPassTimestampWrites,
  ): void {
    if (!COLOR_DEBUG_VIEWS.includes(view)) {
      throw new RelightError(
        'render-unsupported',
        `the ${view} view needs material; a scene without it shows ${COLOR_DEBUG_VIEWS.join(', ')}`,
      );
    }
    const sky = frame.background === 'environment';
    if (sky && !inputs.sky)
      throw new RelightError('render-unsupported', 'the environment background needs the sky texture');
    const u = this.uniformData;
    writeShadeFrameHead(u, frame.materialOverride ? { ...frame, materialOverride: null } : frame);
    writeUniform(SHADE_FRAME_LAYOUT, u, { background: backgroundVec4(frame.background) });
    this.device.queue.writeBuffer(this.uniform, 0, u);
    const pipeline = this.pipeline(view, sky ? 'sky' : 'solid');
    const skyView = sky ? inputs.sky! : null;
    const bindGroup = this.bindGroups.get(pipeline, [inputs.color, skyView], () =>
      this.device.createBindGroup({
        label: 'CompositePass.bindGroup',
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: inputs.color },
          { binding: 7, resource: { buffer: this.uniform } },
          ...(skyView ? [{ binding: 8, resource: skyView }] : []),
        ],
      }),
    );
    drawFullscreen(encoder, `CompositePass.${view}`, target, pipeline, bindGroup, timestampWrites);
  }

  destroy(): void {
    this.uniform.destroy();
  }
}
