// Page script for tests/browser/element-environment.test.ts: registers the element with the bundled HDRIs served
// from public/hdri/, and records every error event the viewer fires.
import {
  RelightViewerElement,
  defineRelightViewer,
  type RelightViewerErrorDetail,
} from '../../../src/ui/relight-viewer.ts';

RelightViewerElement.hdriBase = '/hdri/';
const errors: RelightViewerErrorDetail[] = [];
(window as unknown as { __errors: typeof errors }).__errors = errors;
const viewer = document.getElementById('viewer')!;
viewer.addEventListener('error', (e) => errors.push((e as unknown as CustomEvent<RelightViewerErrorDetail>).detail));
defineRelightViewer();
(window as unknown as { __defined: boolean }).__defined = true;
