// The Viewer's public API: what the element (src/ui), the demo and other hosts may import from the core.
export {
  Viewer,
  type ViewerConfig,
  type ViewerEventMap,
  type ViewerListener,
  type ViewerSource,
  type ViewerState,
  type ViewerErrorDetail,
  type ViewerProgressDetail,
  type ViewerLoadDetail,
  type ViewerGpu,
} from './viewer.ts';
export {
  DEFAULT_OPTIONS,
  OPTION_ATTRIBUTES,
  checkOptions,
  parseOption,
  type TextOption,
  type ViewerOptions,
  lightingImage,
} from './options.ts';
export { BUNDLED_HDRIS, type BundledHdri } from './environment-source.ts';
export type { Orbit } from './camera-orbit.ts';
export { DEBUG_VIEWS, type DebugView } from '../render/shade-pass.ts';
export { decodeRgbe } from '../ibl/rgbe/rgbe-decoder.ts';
export type { MaterialOverride } from '../render/shade-uniform.ts';
export type { UpAxis } from '../format/up-axis.ts';
export { RelightError, isRelightError, type RelightErrorCode } from '../errors.ts';
export {
  DEFAULT_HOTSPOT_NORMAL,
  DEFAULT_HOTSPOT_POSITION,
  OCCLUSION_TOLERANCE,
  facesCamera,
  hotspotVisible,
  occludedAt,
  parseHotspotVector,
  projectPoint,
  type ProjectedPoint,
} from './hotspot-geometry.ts';
export { framingOf, type Vec3 } from './camera-orbit.ts';
export type { PinholeCamera } from '../render/camera.ts';
export {
  RenderScaleController,
  DEFAULT_MINIMUM_SCALE,
  LOWEST_MINIMUM_SCALE,
  TARGET_FRAME_MS,
  clampMinimumScale,
  type RenderScaleChange,
  type RenderScaleReason,
} from './render-scale.ts';
export type { SceneExtent } from './scene-extent.ts';
export { describeView } from './view-name.ts';
export type { RenderSuspectDetail } from './render-suspect.ts';
export type { SplatBudget } from './splat-budget.ts';
