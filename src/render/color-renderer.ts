import { GBufferPass } from './gbuffer-pass.ts';
import { CompositePass } from './composite-pass.ts';
import type { SplatBuffers } from './splat-buffers.ts';
import { RelightError } from '../errors.ts';
import { SplatPipeline } from './splat-pipeline.ts';
import { shadeFrameHead, type RenderInputs, type RenderPlan, type SplatRenderer } from './splat-renderer.ts';

export interface ColorRendererOptions {
  /** The linear equirect (createEquirectTexture) for the 'environment' background; nothing else of the environment is used. */
  readonly sky?: GPUTexture | null;
}

/**
 * A scene without material (plain 3DGS, or 2DGS) as it was captured: gbuffer (one rgba16float colour target: EWA
 * for 3D Gaussians, the exact intersection for surfels) → composite (fullscreen, colour over the background). No
 * IBL maps, no material targets, no lighting: what the scene does not have is not built.
 */
export class ColorRenderer implements SplatRenderer {
  private readonly gbuffer: GBufferPass;
  private readonly composite: CompositePass;
  private readonly pipeline: SplatPipeline;
  private sky: GPUTextureView | undefined;

  constructor(
    device: GPUDevice,
    splats: SplatBuffers,
    outputFormat: GPUTextureFormat,
    options: ColorRendererOptions = {},
  ) {
    if (splats.kind === 'ref-gaussian')
      throw new RelightError('render-unsupported', 'Ref-Gaussian scenes render relit (RelitRenderer)');
    this.gbuffer = new GBufferPass(device, splats);
    this.composite = new CompositePass(device, outputFormat);
    this.sky = options.sky ? options.sky.createView({ label: 'ColorRenderer.sky' }) : undefined;
    this.pipeline = new SplatPipeline(device, this.gbuffer, 'ColorRenderer', (encoder, output, [color], frame) => {
      const { background, view } = frame.settings;
      this.composite.encode(
        encoder,
        output,
        { color, ...(this.sky ? { sky: this.sky } : {}) },
        {
          ...shadeFrameHead(frame, frame.camera.width, frame.camera.height),
          background,
        },
        view,
      );
    });
  }

  get plan(): RenderPlan {
    return this.pipeline.plan;
  }

  /** The sky equirect for the 'environment' background from the next frame on (the caller owns it), or null. */
  setSky(sky: GPUTexture | null): void {
    this.sky = sky ? sky.createView({ label: 'ColorRenderer.sky' }) : undefined;
    this.pipeline.shadingChanged();
  }

  render(inputs: RenderInputs): boolean {
    return this.pipeline.record(inputs);
  }

  destroy(): void {
    this.pipeline.destroy();
    this.gbuffer.destroy();
    this.composite.destroy();
  }
}
