// The embeddable element's entry: importing it registers <relight-viewer> (the core, src/index.ts, stays DOM-free).
import { BUNDLED_HDRI_BASE } from './bundled-assets.ts';
import { defineRelightViewer, RelightViewerElement } from './relight-viewer.ts';

export {
  RelightViewerElement, defineRelightViewer,
  type RelightViewerErrorDetail, type RelightViewerProgressDetail, type RelightViewerLoadDetail, type RelightViewerEventMap,
} from './relight-viewer.ts';
export { BUNDLED_HDRIS, type BundledHdri } from '../viewer/environment-source.ts';
export type { MaterialOverride } from '../render/shade-uniform.ts';
export type { Orbit } from '../viewer/camera-orbit.ts';
export { BUNDLED_HDRI_BASE } from './bundled-assets.ts';

// Bundled names resolve beside the module, not the page, until the element's own default says so
// (`static hdriBase = BUNDLED_HDRI_BASE` in relight-viewer.ts).
RelightViewerElement.hdriBase = BUNDLED_HDRI_BASE;
defineRelightViewer();
