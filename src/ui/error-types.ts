import type { RelightErrorCode } from '../viewer/index.ts';
import { errorFamily, type ErrorFamily } from './error-families.ts';

/**
 * The `type` of the element's error event. model-viewer's where the meaning is the same (loadfailure: the model or
 * its environment could not be loaded; webglcontextlost: the graphics context was lost, here the WebGPU device),
 * ours where model-viewer has none: webgpuunavailable (model-viewer falls back to nothing; we need WebGPU),
 * invalidsetting (model-viewer only warns in the console) and renderfailure (a failure while drawing).
 */
export type RelightViewerErrorType =
  | 'loadfailure'
  | 'webglcontextlost'
  | 'webgpuunavailable'
  | 'invalidsetting'
  | 'renderfailure';

const TYPE_OF: Readonly<Record<ErrorFamily, RelightViewerErrorType>> = {
  'file-unreadable': 'loadfailure',
  network: 'loadfailure',
  environment: 'loadfailure',
  'too-large': 'loadfailure',
  'device-reset': 'webglcontextlost',
  'no-webgpu': 'webgpuunavailable',
  setting: 'invalidsetting',
  aborted: 'loadfailure',
  internal: 'renderfailure',
  'out-of-memory': 'loadfailure',
};

export function errorType(code: RelightErrorCode, fatal: boolean): RelightViewerErrorType {
  return TYPE_OF[errorFamily(code, fatal)];
}
