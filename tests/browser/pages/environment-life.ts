// Page script for tests/browser/element-environment.test.ts: registers the element with the bundled HDRIs served
// from public/hdri/, and records every error event the viewer fires.
import { RelightViewerElement, defineRelightViewer } from '../../../src/ui/relight-viewer.ts';

RelightViewerElement.hdriBase = '/hdri/';
const errors: { code: string; message: string }[] = [];
(window as unknown as { __errors: typeof errors }).__errors = errors;
const viewer = document.getElementById('viewer')!;
viewer.addEventListener('error', (e) =>
  errors.push((e as unknown as CustomEvent<{ code: string; message: string }>).detail),
);
defineRelightViewer();
(window as unknown as { __defined: boolean }).__defined = true;
