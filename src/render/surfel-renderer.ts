import { RenderGraph } from './render-graph.ts';
import { GBUFFER_FORMAT, GBufferPass, MATERIAL_TARGETS } from './gbuffer-pass.ts';
import { ReferenceShadePass, type Background, type DebugView } from './shade-pass.ts';
import { StudioShadePass } from './studio-shade-pass.ts';
import { DEFAULT_TONE_MAP, type ToneMap } from './tonemap.ts';
import type { EnvironmentMaps } from '../ibl/environment.ts';
import { cameraMatrices, type CameraMatrices, type PinholeCamera } from './camera.ts';
import type { ShadeFrameHead } from './shade-uniform.ts';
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

/** One frame's inputs plus what is derived from them once per frame. */
interface FrameInputs extends ReferenceRenderInputs {
  readonly matrices: CameraMatrices;
}

type ShadeStep = (encoder: GPUCommandEncoder, target: GPUTextureView, gbuffer: GPUTextureView[], frame: ShadeFrameHead, settings: ReferenceRenderSettings) => void;

export class SurfelRenderer {
  private readonly gbuffer: GBufferPass;
  private readonly shade: ReferenceShadePass | StudioShadePass;
  private readonly graph: RenderGraph<FrameInputs>;
  private readonly mode: EnvironmentMaps['mode'];

  /** The maps decide the mode; their sky (if kept) serves the 'environment' background of reference mode. */
  constructor(device: GPUDevice, splats: SplatBuffers, maps: EnvironmentMaps, outputFormat: GPUTextureFormat) {
    if (splats.kind !== 'ref-gaussian') throw new Error('SurfelRenderer: the scene has no material (IBL shading needs Ref-Gaussian splats)');
    this.gbuffer = new GBufferPass(device, splats);
    this.mode = maps.mode;
    let shadeStep: ShadeStep;
    if (maps.mode === 'reference') {
      const pass = new ReferenceShadePass(device, outputFormat);
      const sky = maps.sky ? maps.sky.createView({ label: 'SurfelRenderer.sky' }) : undefined;
      const inputs = { environment: maps.environment.view, brdfLut: maps.brdfLut, ...(sky ? { sky } : {}) };
      shadeStep = (encoder, target, gbuffer, frame, settings) =>
        pass.encode(encoder, target, { ...inputs, gbuffer }, { ...frame, background: settings.background }, settings.view);
      this.shade = pass;
    } else {
      const pass = new StudioShadePass(device, outputFormat);
      shadeStep = (encoder, target, gbuffer, frame, settings) => pass.encode(encoder, target, { gbuffer, environment: maps.environment, brdfLut: maps.brdfLut }, {
        ...frame,
        background: settings.background === 'environment' ? null : settings.background, // refused in render()
        exposureEv: settings.exposureEv ?? 0, intensity: settings.intensity ?? 1, toneMap: settings.toneMap ?? DEFAULT_TONE_MAP,
      }, settings.view);
      this.shade = pass;
    }
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING;
    const gbufferNames = MATERIAL_TARGETS.map((t) => `gbuffer.${t}`);
    this.graph = new RenderGraph<FrameInputs>(device, {
      label: 'SurfelRenderer',
      imports: ['output'],
      outputs: ['output'],
      passes: [
        {
          name: 'gbuffer',
          transients: Object.fromEntries(gbufferNames.map((n) => [n, { format: GBUFFER_FORMAT, usage }])),
          writes: gbufferNames,
          execute: (encoder, resources, ctx) => {
            const { camera, matrices: m, settings } = ctx.settings;
            this.gbuffer.encode(encoder, gbufferNames.map((n) => resources.view(n)), {
              viewProjection: m.viewProjection, view: m.view, depthFar: settings.depthFar, cameraPosition: camera.eye as [number, number, number], width: ctx.size.width, height: ctx.size.height,
            });
          },
        },
        {
          name: 'shade',
          reads: gbufferNames,
          writes: ['output'],
          execute: (encoder, resources, ctx) => {
            const { camera, orientation, settings, matrices: m } = ctx.settings;
            shadeStep(encoder, resources.view('output'), gbufferNames.map((n) => resources.view(n)), {
              view: m.view, cameraPosition: camera.eye as [number, number, number], focal: m.focal, width: ctx.size.width, height: ctx.size.height,
              environmentRotation: environmentRotation(orientation),
            }, settings);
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
    if (this.mode === 'studio' && inputs.settings.background === 'environment') {
      throw new Error('SurfelRenderer: the sky background is not available in studio mode yet');
    }
    return this.graph.frame({
      settings: { ...inputs, matrices: cameraMatrices(camera, NEAR, FAR) },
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
