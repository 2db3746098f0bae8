// The embeddable element's entry: importing it registers <relight-viewer> (the core, src/index.ts, stays DOM-free).
import { defineRelightViewer } from './relight-viewer.ts';

export {
  RelightViewerElement, defineRelightViewer,
  type RelightViewerErrorDetail, type RelightViewerProgressDetail, type RelightViewerLoadDetail, type RelightViewerEventMap,
} from './relight-viewer.ts';
export { BUNDLED_HDRIS, type BundledHdri } from '../viewer/environment-source.ts';
export type { MaterialOverride } from '../render/shade-uniform.ts';
export type { Orbit } from '../viewer/camera-orbit.ts';

defineRelightViewer();
