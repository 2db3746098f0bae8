import { RelightError } from '../errors.ts';
import { environmentRotation, type EnvironmentOrientation } from '../ibl/environment-rotation.ts';
import { cameraMatrices, type CameraMatrices, type PinholeCamera } from './camera.ts';
import type { GBufferPass } from './gbuffer-pass.ts';
import type { RenderGraphPass, RenderGraphPlan } from './render-graph.ts';
import type { Background, DebugView } from './shade-pass.ts';
import type { MaterialOverride, ShadeFrameHead } from './shade-uniform.ts';
import type { ToneMap } from './tonemap.ts';

/**
 * What every scene renderer (RelitRenderer for Ref-Gaussian scenes, ColorRenderer for scenes without material)
 * takes per frame and how it decides what to redo: a render graph of two passes, gbuffer → shade, where the
 * G-buffer depends only on the camera, the uploaded order and the depth scale, so changing the debug view, the
 * background, exposure, the environment or its rotation re-runs the fullscreen pass alone.
 */
export interface RenderSettings {
  readonly view: DebugView;
  /** Solid colour in [0, 1] (the reference uses white or black), 'environment' (needs the sky texture), or null. */
  readonly background: Background;
  /** The G-buffer stores depth / depthFar, which the depth view shows. */
  readonly depthFar: number;
  /** Studio mode: exposure in stops (default 0), environment intensity (default 1), tone map (default PBR Neutral). */
  readonly exposureEv?: number;
  readonly intensity?: number;
  readonly toneMap?: ToneMap;
  /** "Use trained material" off: uniform reflectance and roughness (Ref-Gaussian scenes). Absent or null = trained. */
  readonly materialOverride?: MaterialOverride | null;
}

export interface RenderInputs {
  readonly camera: PinholeCamera;
  readonly orientation: EnvironmentOrientation;
  readonly settings: RenderSettings;
  /** Bump when a new order was uploaded. */
  readonly orderVersion: number;
  readonly output: GPUTexture;
}

export interface SplatRenderer {
  /** Renders into `inputs.output` if anything changed; returns whether work was submitted. */
  render(inputs: RenderInputs): boolean;
  /** The graph's plan (passes run and kept, transients held), for tests and benches. */
  readonly plan: RenderGraphPlan;
  destroy(): void;
}

/** One frame's inputs plus what is derived from them once per frame. */
export interface FrameInputs extends RenderInputs {
  readonly matrices: CameraMatrices;
}

/** Clip planes for the G-buffer's projection: only x and y of clip space are used (the passes ignore clip depth). */
const NEAR = 0.01, FAR = 1e4;

/** The version keys the G-buffer pass depends on; the shading pass writes the output and runs in every executed frame. */
export const GBUFFER_DEPENDS_ON = ['camera', 'order', 'depthFar'] as const;

/**
 * The graph frame for `inputs`: version keys compare by value (a new but equal camera or settings object is no
 * change), so callers may build their inputs afresh every animation frame.
 */
export function frameOf(inputs: RenderInputs, extra: Readonly<Record<string, unknown>> = {}) {
  const { camera, orientation, settings } = inputs;
  if (inputs.output.width !== camera.width || inputs.output.height !== camera.height) {
    throw new RelightError('internal', `output is ${inputs.output.width}×${inputs.output.height}, camera ${camera.width}×${camera.height}`);
  }
  const frame: FrameInputs = { ...inputs, matrices: cameraMatrices(camera, NEAR, FAR) };
  return {
    settings: frame,
    size: { width: camera.width, height: camera.height },
    version: {
      camera: JSON.stringify([camera.eye, camera.target, camera.up, camera.fovyDeg]),
      order: inputs.orderVersion,
      depthFar: settings.depthFar,
      orientation: `${orientation.up}/${orientation.yaw}`,
      shading: JSON.stringify([settings.view, settings.background, settings.exposureEv, settings.intensity, settings.toneMap, settings.materialOverride]),
      output: inputs.output,
      ...extra,
    },
    imports: { output: inputs.output },
  };
}

/**
 * The G-buffer pass as a graph node: writes the transients `gbuffer.<target>` (its `writes`, in target order), one
 * per target of `pass` in its layout's format (pass.formats), and depends on GBUFFER_DEPENDS_ON.
 */
export function gbufferGraphPass(pass: GBufferPass): RenderGraphPass<FrameInputs> & { readonly writes: readonly string[] } {
  const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING;
  const names = pass.targets.map((t) => `gbuffer.${t}`);
  return {
    name: 'gbuffer',
    transients: Object.fromEntries(pass.formats.map((format, i) => [names[i], { format, usage }])),
    writes: names,
    dependsOn: GBUFFER_DEPENDS_ON,
    execute: (encoder, resources, ctx) => {
      const { camera, matrices: m, settings } = ctx.settings;
      pass.encode(encoder, names.map((n) => resources.view(n)), {
        viewProjection: m.viewProjection, view: m.view, depthFar: settings.depthFar, cameraPosition: camera.eye,
        width: ctx.size.width, height: ctx.size.height, focal: m.focal,
      });
    },
  };
}

/** The head of a shading uniform for this frame. */
export function shadeFrameHead(frame: FrameInputs, width: number, height: number): ShadeFrameHead {
  const { camera, orientation, settings, matrices: m } = frame;
  return {
    view: m.view, cameraPosition: camera.eye, focal: m.focal, width, height,
    environmentRotation: environmentRotation(orientation),
    materialOverride: settings.materialOverride ?? null,
  };
}
