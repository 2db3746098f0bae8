import { RenderGraph } from './render-graph.ts';
import { GBUFFER_FORMAT, GBufferPass, MATERIAL_TARGETS } from './gbuffer-pass.ts';
import { ReferenceShadePass } from './shade-pass.ts';
import { StudioShadePass } from './studio-shade-pass.ts';
import { DEFAULT_TONE_MAP } from './tonemap.ts';
import type { EnvironmentMaps } from '../ibl/environment.ts';
import type { SplatBuffers } from './splat-buffers.ts';
import { RelightError } from '../errors.ts';
import { frameOf, gbufferGraphPass, shadeFrameHead, type FrameInputs, type RenderInputs, type SplatRenderer } from './splat-renderer.ts';

/**
 * A Ref-Gaussian scene relit in the shading mode of its environment maps (`reference` or `studio`), as a render
 * graph of two passes: gbuffer (surfels → 4 × rgba16float transients) → shade (fullscreen, → the output texture).
 * The depth-sorted order is uploaded to `splats` by the caller (SplatBuffers.setOrder) and bumps `orderVersion`.
 * Nothing is recorded when nothing changed; only the shading pass runs when only shading inputs changed
 * (splat-renderer.ts).
 */
type ShadeStep = (encoder: GPUCommandEncoder, target: GPUTextureView, gbuffer: GPUTextureView[], frame: FrameInputs, width: number, height: number) => void;

export class RelitRenderer implements SplatRenderer {
  private readonly gbuffer: GBufferPass;
  private readonly shade: ReferenceShadePass | StudioShadePass;
  private readonly graph: RenderGraph<FrameInputs>;

  /** The maps decide the mode; their sky (if kept) serves the 'environment' background. */
  constructor(device: GPUDevice, splats: SplatBuffers, maps: EnvironmentMaps, outputFormat: GPUTextureFormat) {
    if (splats.kind !== 'ref-gaussian') throw new RelightError('render-unsupported', `relit rendering needs Ref-Gaussian splats (material); this scene is ${splats.kind}`);
    this.gbuffer = new GBufferPass(device, splats);
    const sky = maps.sky ? maps.sky.createView({ label: 'RelitRenderer.sky' }) : undefined;
    const needSky = (frame: FrameInputs): void => {
      if (frame.settings.background === 'environment' && !sky) {
        throw new RelightError('render-unsupported', 'the environment background needs maps built with { sky: true }');
      }
    };
    let shadeStep: ShadeStep;
    if (maps.mode === 'reference') {
      const pass = new ReferenceShadePass(device, outputFormat);
      const inputs = { environment: maps.environment.view, brdfLut: maps.brdfLut, ...(sky ? { sky } : {}) };
      shadeStep = (encoder, target, gbuffer, frame, width, height) => {
        needSky(frame);
        pass.encode(encoder, target, { ...inputs, gbuffer }, { ...shadeFrameHead(frame, width, height), background: frame.settings.background }, frame.settings.view);
      };
      this.shade = pass;
    } else {
      const pass = new StudioShadePass(device, outputFormat);
      const inputs = { environment: maps.environment, brdfLut: maps.brdfLut, ...(sky ? { sky } : {}) };
      shadeStep = (encoder, target, gbuffer, frame, width, height) => {
        needSky(frame);
        const s = frame.settings;
        pass.encode(encoder, target, { ...inputs, gbuffer }, {
          ...shadeFrameHead(frame, width, height),
          background: s.background, exposureEv: s.exposureEv ?? 0, intensity: s.intensity ?? 1, toneMap: s.toneMap ?? DEFAULT_TONE_MAP,
        }, s.view);
      };
      this.shade = pass;
    }
    const gbufferNames = MATERIAL_TARGETS.map((t) => `gbuffer.${t}`);
    this.graph = new RenderGraph<FrameInputs>(device, {
      label: 'RelitRenderer',
      imports: ['output'],
      outputs: ['output'],
      passes: [
        gbufferGraphPass(this.gbuffer, gbufferNames, GBUFFER_FORMAT),
        {
          name: 'shade',
          reads: gbufferNames,
          writes: ['output'],
          execute: (encoder, resources, ctx) =>
            shadeStep(encoder, resources.view('output'), gbufferNames.map((n) => resources.view(n)), ctx.settings, ctx.size.width, ctx.size.height),
        },
      ],
    });
  }

  get plan() {
    return this.graph.plan;
  }

  render(inputs: RenderInputs): boolean {
    return this.graph.frame(frameOf(inputs));
  }

  destroy(): void {
    this.graph.dispose();
    this.gbuffer.destroy();
    this.shade.destroy();
  }
}
