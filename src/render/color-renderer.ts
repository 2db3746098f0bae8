import { RenderGraph } from './render-graph.ts';
import { GBufferPass } from './gbuffer-pass.ts';
import { CompositePass } from './composite-pass.ts';
import type { SplatBuffers } from './splat-buffers.ts';
import { RelightError } from '../errors.ts';
import { frameOf, gbufferGraphPass, shadeFrameHead, type FrameInputs, type RenderInputs, type SplatRenderer } from './splat-renderer.ts';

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
  private readonly graph: RenderGraph<FrameInputs>;
  private sky: GPUTextureView | undefined;
  private skyVersion = 0;

  constructor(device: GPUDevice, splats: SplatBuffers, outputFormat: GPUTextureFormat, options: ColorRendererOptions = {}) {
    if (splats.kind === 'ref-gaussian') throw new RelightError('render-unsupported', 'Ref-Gaussian scenes render relit (RelitRenderer)');
    this.gbuffer = new GBufferPass(device, splats);
    this.composite = new CompositePass(device, outputFormat);
    this.sky = options.sky ? options.sky.createView({ label: 'ColorRenderer.sky' }) : undefined;
    const gbufferNode = gbufferGraphPass(this.gbuffer);
    const names = gbufferNode.writes;
    this.graph = new RenderGraph<FrameInputs>(device, {
      label: 'ColorRenderer',
      imports: ['output'],
      outputs: ['output'],
      passes: [
        gbufferNode,
        {
          name: 'shade',
          reads: names,
          writes: ['output'],
          execute: (encoder, resources, ctx) => {
            const frame = ctx.settings;
            this.composite.encode(encoder, resources.view('output'), { color: resources.view(names[0]), ...(this.sky ? { sky: this.sky } : {}) }, {
              ...shadeFrameHead(frame, ctx.size.width, ctx.size.height), background: frame.settings.background,
            }, frame.settings.view);
          },
        },
      ],
    });
  }

  get plan() {
    return this.graph.plan;
  }

  /** The sky equirect for the 'environment' background from the next frame on (the caller owns it), or null. */
  setSky(sky: GPUTexture | null): void {
    this.sky = sky ? sky.createView({ label: 'ColorRenderer.sky' }) : undefined;
    this.skyVersion++;
  }

  render(inputs: RenderInputs): boolean {
    return this.graph.frame(frameOf(inputs, { environment: this.skyVersion }));
  }

  destroy(): void {
    this.graph.dispose();
    this.gbuffer.destroy();
    this.composite.destroy();
  }
}
