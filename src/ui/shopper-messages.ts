import type { RelightErrorCode } from '../viewer/index.ts';
import { errorFamily, type ErrorFamily } from './error-families.ts';

/**
 * What the element shows a shopper over the view when something fails: plain words, one sentence or two, never a
 * code or a technical term (the code and the technical message go to the `error` event, for the page's developer).
 * null: nothing to show (a bad setting is the page's to fix; a replaced load is no failure).
 */
const WORDING: Readonly<Record<ErrorFamily, { readonly stopped: string | null; readonly goingOn: string | null }>> = {
  'file-unreadable': {
    stopped: "This 3D view can't be shown: its file is damaged or in a form this viewer can't read.",
    goingOn: "This 3D view can't be shown: its file is damaged or in a form this viewer can't read.",
  },
  network: {
    stopped: "The 3D view couldn't be loaded. Check your connection, then reload the page.",
    goingOn: "The 3D view couldn't be loaded. Check your connection, then reload the page.",
  },
  environment: {
    stopped: "The lighting for this 3D view couldn't be loaded.",
    goingOn: "The new lighting couldn't be loaded, so the product is shown in the lighting it had.",
  },
  'too-large': {
    stopped: 'This 3D view is too large for this device to show.',
    goingOn: 'This 3D view is too large for this device to show.',
  },
  'device-reset': {
    stopped: 'The display was reset again, so the 3D view stopped. Reload the page to see it.',
    goingOn: 'The display was reset. The 3D view is coming back…',
  },
  'no-webgpu': {
    stopped: "This browser can't show this 3D view. A recent version of Chrome, Edge or Safari can.",
    goingOn: "This browser can't show this 3D view. A recent version of Chrome, Edge or Safari can.",
  },
  setting: { stopped: null, goingOn: null },
  aborted: { stopped: null, goingOn: null },
  internal: {
    stopped: 'Something went wrong while showing this 3D view. Reloading the page may help.',
    goingOn: 'Something went wrong while showing this 3D view. Reloading the page may help.',
  },
  'out-of-memory': {
    stopped: 'This device ran out of memory for this 3D view. Closing other tabs or apps may help.',
    goingOn: 'This device is running out of memory for this 3D view. Closing other tabs or apps may help.',
  },
};

/** The shopper's sentence for a failure (`fatal`: the view stopped), or null to show none. */
export function shopperMessage(code: RelightErrorCode, fatal: boolean): string | null {
  const wording = WORDING[errorFamily(code, fatal)];
  return fatal ? wording.stopped : wording.goingOn;
}
