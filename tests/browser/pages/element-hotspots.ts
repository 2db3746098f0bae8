// The element alone (no demo page around it), for tests/browser/element-hotspots.test.ts.
import { defineRelightViewer } from '../../../src/ui/relight-viewer.ts';

defineRelightViewer();
(window as unknown as { __defined: boolean }).__defined = true;
