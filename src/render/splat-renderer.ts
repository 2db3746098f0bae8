// What every scene renderer (RelitRenderer for Ref-Gaussian scenes, ColorRenderer for scenes without material)
// takes per frame and what it reports: two passes, gbuffer → shade (splat-pipeline.ts), where the G-buffer depends
// only on the camera, the uploaded order and the depth scale, so changing the debug view, the background, exposure,
// the environment or its rotation re-runs the fullscreen pass alone.
import type { EnvironmentOrientation, Mat3 } from '../ibl/environment-rotation.ts';
import type { CameraMatrices, PinholeCamera } from './camera.ts';
import type { Background, DebugView } from './shade-pass.ts';
import type { MaterialOverride, ShadeFrameHead } from './shade-uniform.ts';
import type { ToneMap } from './tonemap.ts';

/** How a frame is shaded (compared by value: equal settings in a new object are no change). */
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
  /** What the last recorded frame did (passes recorded and kept, G-buffer targets held), for tests and benches. */
  readonly plan: RenderPlan;
  destroy(): void;
}

/** One frame's inputs plus what is derived from them (again only when they change: SplatPipeline). */
export interface FrameInputs extends RenderInputs {
  readonly matrices: CameraMatrices;
  /** World → environment directions (environmentRotation of `orientation`). */
  readonly environmentRotation: Mat3;
}

/** The passes of a frame, in the order they run. */
export type RenderPass = 'gbuffer' | 'shade';

/** What a renderer's last recorded frame did, for tests and benches. */
export interface RenderPlan {
  /** Always gbuffer, then shade. */
  readonly order: readonly RenderPass[];
  /** The passes the last recorded frame recorded. */
  readonly passes: readonly RenderPass[];
  /** The passes whose result it kept from an earlier frame (the G-buffer, when only shading inputs changed). */
  readonly kept: readonly RenderPass[];
  /** The G-buffer targets that exist now, as 'gbuffer.<target>'. */
  readonly transients: ReadonlySet<string>;
}

/** The head of a shading uniform for this frame. */
export function shadeFrameHead(frame: FrameInputs, width: number, height: number): ShadeFrameHead {
  const { camera, settings, matrices: m } = frame;
  return {
    view: m.view,
    cameraPosition: camera.eye,
    focal: m.focal,
    width,
    height,
    environmentRotation: frame.environmentRotation,
    materialOverride: settings.materialOverride ?? null,
  };
}
