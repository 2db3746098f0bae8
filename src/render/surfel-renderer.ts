import { RenderGraph } from './render-graph.ts';
import { GBUFFER_FORMAT, GBufferPass, MATERIAL_TARGETS } from './gbuffer-pass.ts';
import { ReferenceShadePass, type Background, type DebugView } from './shade-pass.ts';
import { StudioShadePass } from './studio-shade-pass.ts';
import { DEFAULT_TONE_MAP, type ToneMap } from './tonemap.ts';
import type { EnvironmentMaps } from '../ibl/environment.ts';
import { cameraMatrices, type PinholeCamera } from './camera.ts';
import type { SplatBuffers } from './splat-buffers.ts';
import { environmentRotation, type EnvironmentOrientation } from '../ibl/environment-rotation.ts';

/**
 * A Ref-Gaussian scene in the shading mode of its environment maps (`reference` or `studio`), as a render graph of
 * two passes: gbuffer (surfels → 4 × rgba16float transients) → shade (fullscreen, → the output texture).
 * The depth-sorted order is uploaded to `splats` by the caller (SplatBuffers.setOrder) and bumps `orderVersion`.
 * Nothing is recorded when camera, environment orientation, settings, order and size are all unchanged.
 */
export interface ReferenceRenderSettings {
  readonly view: DebugView;
  /** Solid colour in [0, 1] (the reference uses white or black), 'environment' (needs the sky texture), or null. */
  readonly background: Background;
  /** The G-buffer stores depth / depthFar, which the depth view shows. */
  readonly depthFar: number;
  /** Studio mode: exposure in stops (default 0), environment intensity (default 1), tone map (default PBR Neutral). */
  readonly exposureEv?: number;
  readonly intensity?: number;
  readonly toneMap?: ToneMap;
}

export interface ReferenceRenderInputs {
  readonly camera: PinholeCamera;
  readonly orientation: EnvironmentOrientation;
  readonly settings: ReferenceRenderSettings;
  /** Bump when a new order was uploaded. */
  readonly orderVersion: number;
  readonly output: GPUTexture;
}

/** Clip planes for the G-buffer's projection: only x and y of clip space are used (the pass ignores clip depth). */
const NEAR = 0.01, FAR = 1e4;

export class SurfelRenderer {
  private readonly gbuffer: GBufferPass;
  private readonly shade: ReferenceShadePass | StudioShadePass;
  private readonly graph: RenderGraph<ReferenceRenderInputs>;
  private readonly sky: GPUTextureView | undefined;

  /** The maps decide the mode; their sky (if kept) serves the 'environment' background of reference mode. */
  constructor(device: GPUDevice, splats: SplatBuffers, maps: EnvironmentMaps, outputFormat: GPUTextureFormat) {
    if (splats.kind !== 'ref-gaussian') throw new Error('SurfelRenderer: the scene has no material (IBL shading needs Ref-Gaussian splats)');
    this.gbuffer = new GBufferPass(device, splats);
    this.shade = maps.mode === 'reference' ? new ReferenceShadePass(device, outputFormat) : new StudioShadePass(device, outputFormat);
    this.sky = maps.sky ? maps.sky.createView({ label: 'SurfelRenderer.sky' }) : undefined;
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING;
    const gbufferNames = MATERIAL_TARGETS.map((t) => `gbuffer.${t}`);
    this.graph = new RenderGraph<ReferenceRenderInputs>(device, {
      label: 'SurfelRenderer',
      imports: ['output'],
      outputs: ['output'],
      passes: [
        {
          name: 'gbuffer',
          transients: Object.fromEntries(gbufferNames.map((n) => [n, { format: GBUFFER_FORMAT, usage }])),
          writes: gbufferNames,
          execute: (encoder, resources, ctx) => {
            const { camera } = ctx.settings;
            const m = cameraMatrices(camera, NEAR, FAR);
            this.gbuffer.encode(encoder, gbufferNames.map((n) => resources.view(n)), {
              viewProjection: m.viewProjection, view: m.view, depthFar: ctx.settings.settings.depthFar, cameraPosition: camera.eye as [number, number, number], width: ctx.size.width, height: ctx.size.height,
            });
          },
        },
        {
          name: 'shade',
          reads: gbufferNames,
          writes: ['output'],
          execute: (encoder, resources, ctx) => {
            const { camera, orientation, settings } = ctx.settings;
            const m = cameraMatrices(camera, NEAR, FAR);
            const gbuffer = gbufferNames.map((n) => resources.view(n));
            const frame = {
              view: m.view, cameraPosition: camera.eye as [number, number, number], focal: m.focal, width: ctx.size.width, height: ctx.size.height,
              environmentRotation: environmentRotation(orientation),
            };
            const target = resources.view('output');
            if (maps.mode === 'reference' && this.shade instanceof ReferenceShadePass) {
              this.shade.encode(encoder, target, { gbuffer, environment: maps.environment.view, brdfLut: maps.brdfLut, ...(this.sky ? { sky: this.sky } : {}) },
                { ...frame, background: settings.background }, settings.view);
            } else if (maps.mode === 'studio' && this.shade instanceof StudioShadePass) {
              if (settings.background === 'environment') throw new Error('SurfelRenderer: the sky background is not available in studio mode yet');
              this.shade.encode(encoder, target, { gbuffer, environment: maps.environment, brdfLut: maps.brdfLut }, {
                ...frame, background: settings.background, exposureEv: settings.exposureEv ?? 0, intensity: settings.intensity ?? 1, toneMap: settings.toneMap ?? DEFAULT_TONE_MAP,
              }, settings.view);
            }
          },
        },
      ],
    });
  }

  /** The graph's compiled plan (passes run, transients held), for tests and benches. */
  get plan() {
    return this.graph.plan;
  }

  /** Renders into `inputs.output` if anything changed; returns whether work was submitted. */
  render(inputs: ReferenceRenderInputs): boolean {
    const { camera } = inputs;
    if (inputs.output.width !== camera.width || inputs.output.height !== camera.height) {
      throw new Error(`SurfelRenderer: output is ${inputs.output.width}×${inputs.output.height}, camera ${camera.width}×${camera.height}`);
    }
    return this.graph.frame({
      settings: inputs,
      size: { width: camera.width, height: camera.height },
      version: { camera, orientation: inputs.orientation, settings: inputs.settings, order: inputs.orderVersion, output: inputs.output },
      imports: { output: inputs.output },
    });
  }

  destroy(): void {
    this.graph.dispose();
    this.gbuffer.destroy();
    this.shade.destroy();
  }
}
