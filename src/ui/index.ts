// The embeddable element's entry: importing it registers <relight-viewer> (the core, src/index.ts, stays DOM-free).
import { defineRelightViewer } from './relight-viewer.ts';

export {
  RelightViewerElement,
  defineRelightViewer,
  type RelightViewerErrorDetail,
  type RelightViewerProgressDetail,
  type RelightViewerLoadDetail,
  type RelightViewerEventMap,
  type RelightViewerPreviewDetail,
  type RelightViewerErrorType,
  type RelightViewerToBlobOptions,
  type RelightViewerRenderScaleDetail,
  type RelightViewerRenderScaleReason,
} from './relight-viewer.ts';
export type { AttributeProperties as RelightViewerAttributeProperties } from './element-properties.ts';
export { BUNDLED_HDRIS, type BundledHdri, type MaterialOverride, type Orbit } from '../viewer/index.ts';
export { BUNDLED_HDRI_BASE } from './bundled-assets.ts';
defineRelightViewer();
export type { Vector3D } from './scene-queries.ts';
export type { Finger, InteractStoppedSource } from './scripted-interaction.ts';
export type { Path, PathKeyframe } from './keyframe-path.ts';
export type { InteractionPromptStyle } from './interaction-prompt.ts';
