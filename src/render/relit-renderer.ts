import { GBUFFER_HAS_DEPTH, GBufferPass, type GBufferLayout } from './gbuffer-pass.ts';
import { ReferenceShadePass } from './shade-pass.ts';
import { StudioShadePass } from './studio-shade-pass.ts';
import { DEFAULT_TONE_MAP } from './tonemap.ts';
import type { EnvironmentMaps } from '../ibl/environment.ts';
import type { SplatBuffers } from './splat-buffers.ts';
import { RelightError } from '../errors.ts';
import { SplatPipeline } from './splat-pipeline.ts';
import type { DrawnGBuffer } from './gbuffer-probe.ts';
import {
  shadeFrameHead,
  type FrameInputs,
  type RenderInputs,
  type RenderPlan,
  type SplatRenderer,
} from './splat-renderer.ts';

export interface RelitRendererOptions {
  /** Default 'precise'. 'compact' has no depth, so the depth debug view fails with 'render-unsupported'. */
  readonly gbuffer?: GBufferLayout;
  /**
   * The sky for the 'environment' background when it is not the maps' own (a skybox separate from the lighting):
   * an equirect like `maps.sky`, in the maps' scale (studio: × their environment's scale). Default: `maps.sky`.
   */
  readonly sky?: GPUTexture | null;
}

/**
 * A Ref-Gaussian scene relit in the shading mode of its environment maps (`reference` or `studio`), in two passes
 * (splat-pipeline.ts): gbuffer (surfels → 4 targets, gbuffer-pass.ts) → shade (fullscreen, → the output texture).
 * The depth-sorted order is uploaded to `splats` by the caller (SplatBuffers.setOrder) and bumps `orderVersion`.
 * Nothing is recorded when nothing changed; only the shading pass runs when only shading inputs changed
 * (splat-pipeline.ts), a new environment included: setEnvironment swaps the maps (and the mode with them) and keeps
 * the G-buffer. Each mode's shading pass is made on first use and kept, so switching back costs no compilation.
 * The G-buffer's layout (`precise`, 24 B per pixel, or `compact`, 16 B: gbuffer-pass.ts) is fixed per renderer.
 */
export class RelitRenderer implements SplatRenderer {
  private readonly device: GPUDevice;
  private readonly format: GPUTextureFormat;
  private readonly gbuffer: GBufferPass;
  private readonly pipeline: SplatPipeline;
  private maps: EnvironmentMaps;
  private sky: GPUTextureView | undefined;
  private skyTexture: GPUTexture | null = null;
  private referencePass: ReferenceShadePass | null = null;
  private studioPass: StudioShadePass | null = null;

  /** The maps decide the mode; their sky (if kept) serves the 'environment' background. */
  constructor(
    device: GPUDevice,
    splats: SplatBuffers,
    maps: EnvironmentMaps,
    outputFormat: GPUTextureFormat,
    options: RelitRendererOptions = {},
  ) {
    if (splats.kind !== 'ref-gaussian')
      throw new RelightError(
        'render-unsupported',
        `relit rendering needs Ref-Gaussian splats (material); this scene is ${splats.kind}`,
      );
    this.device = device;
    this.format = outputFormat;
    this.gbuffer = new GBufferPass(device, splats, options.gbuffer ?? 'precise');
    this.maps = maps;
    this.useSky(options.sky ?? maps.sky);
    this.pipeline = new SplatPipeline(device, this.gbuffer, 'RelitRenderer', (encoder, output, gbuffer, frame) =>
      this.shade(encoder, output, gbuffer, frame),
    );
  }

  get plan(): RenderPlan {
    return this.pipeline.plan;
  }

  /**
   * Shades with `maps` from the next frame on (which re-runs the shading pass only), the background sky being `sky`
   * (see RelitRendererOptions.sky; default the maps' own). The caller owns both.
   */
  setEnvironment(maps: EnvironmentMaps, sky: GPUTexture | null = maps.sky): void {
    if (maps === this.maps && sky === this.skyTexture) return;
    this.maps = maps;
    this.useSky(sky);
    this.pipeline.shadingChanged();
  }

  private useSky(sky: GPUTexture | null): void {
    this.skyTexture = sky;
    this.sky = sky ? sky.createView({ label: 'RelitRenderer.sky' }) : undefined;
  }

  render(inputs: RenderInputs): boolean {
    return this.pipeline.record(inputs);
  }

  /** The G-buffer the last frame drew, for reading pixels back (null before the first frame). */
  get drawnGBuffer(): DrawnGBuffer | null {
    const drawn = this.pipeline.drawnGBuffer;
    return drawn ? { ...drawn, layout: this.gbuffer.layout } : null;
  }

  destroy(): void {
    this.pipeline.destroy();
    this.gbuffer.destroy();
    this.referencePass?.destroy();
    this.studioPass?.destroy();
  }

  private shade(
    encoder: GPUCommandEncoder,
    target: GPUTextureView,
    gbuffer: readonly GPUTextureView[],
    frame: FrameInputs,
  ): void {
    const s = frame.settings;
    const { width, height } = frame.camera;
    const layout = this.gbuffer.layout;
    if (s.view === 'depth' && !GBUFFER_HAS_DEPTH[layout]) {
      throw new RelightError(
        'render-unsupported',
        `the depth view needs the precise G-buffer; this renderer's is ${layout}`,
      );
    }
    if (s.background === 'environment' && !this.sky) {
      throw new RelightError('render-unsupported', 'the environment background needs maps built with { sky: true }');
    }
    const sky = this.sky ? { sky: this.sky } : {};
    const maps = this.maps;
    if (maps.mode === 'reference') {
      this.referencePass ??= new ReferenceShadePass(this.device, this.format, layout);
      this.referencePass.encode(
        encoder,
        target,
        { environment: maps.environment.atlas.view, brdfLut: maps.brdfLut, gbuffer, ...sky },
        {
          ...shadeFrameHead(frame, width, height),
          background: s.background,
        },
        s.view,
      );
    } else {
      this.studioPass ??= new StudioShadePass(this.device, this.format, layout);
      this.studioPass.encode(
        encoder,
        target,
        { environment: maps.environment, brdfLut: maps.brdfLut, gbuffer, ...sky },
        {
          ...shadeFrameHead(frame, width, height),
          background: s.background,
          exposureEv: s.exposureEv ?? 0,
          intensity: s.intensity ?? 1,
          toneMap: s.toneMap ?? DEFAULT_TONE_MAP,
        },
        s.view,
      );
    }
  }
}
