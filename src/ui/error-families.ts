import type { RelightErrorCode } from '../viewer/index.ts';

/**
 * What kind of failure each RelightErrorCode is, for the words a shopper reads (shopper-messages.ts) and the
 * `type` of the element's error event (error-types.ts). A Record, so a new code does not compile until it is placed.
 */
export type ErrorFamily =
  /** The splat file is not one we can read, or is damaged. */
  | 'file-unreadable'
  /** The file could not be fetched. */
  | 'network'
  /** The lighting (an environment image) could not be read; the product can stay on screen. */
  | 'environment'
  /** The file or the lighting is larger than a browser tab can hold. */
  | 'too-large'
  /** The graphics device was lost. */
  | 'device-reset'
  /** The browser has no WebGPU (or no canvas context for it). */
  | 'no-webgpu'
  /** A setting the page gave was not valid and was ignored: the page's developer hears of it, not the shopper. */
  | 'setting'
  /** A newer load replaced this one: nothing failed. */
  | 'aborted'
  /** A bug, or something this view cannot draw. */
  | 'internal'
  /** The graphics device had no memory left for the view (a scene upload, or a frame). */
  | 'out-of-memory';

export const ERROR_FAMILY: Readonly<Record<RelightErrorCode, ErrorFamily>> = {
  'ply-not-ply': 'file-unreadable',
  'ply-missing-end-header': 'file-unreadable',
  'ply-unknown-format': 'file-unreadable',
  'ply-malformed-header': 'file-unreadable',
  'ply-unknown-type': 'file-unreadable',
  'ply-list-in-vertex': 'file-unreadable',
  'ply-no-vertex-element': 'file-unreadable',
  'ply-missing-property': 'file-unreadable',
  'ply-bad-sh-count': 'file-unreadable',
  'ply-truncated': 'file-unreadable',
  'ply-malformed-body': 'file-unreadable',
  'ply-too-many-splats': 'too-large',
  'ply-empty': 'file-unreadable',
  'format-unknown': 'file-unreadable',
  'format-unsupported': 'file-unreadable',
  'format-unsupported-version': 'file-unreadable',
  'format-malformed': 'file-unreadable',
  'format-truncated': 'file-unreadable',
  'format-too-many-splats': 'too-large',
  'format-missing-resource': 'network',
  'archive-corrupt': 'file-unreadable',
  'archive-too-large': 'too-large',
  'rgbe-not-rgbe': 'environment',
  'rgbe-malformed-header': 'environment',
  'rgbe-unsupported-format': 'environment',
  'rgbe-missing-resolution': 'environment',
  'rgbe-bad-resolution': 'environment',
  'rgbe-too-large': 'environment',
  'rgbe-truncated': 'environment',
  'rgbe-run-overflow': 'environment',
  'rgbe-bad-scanline': 'environment',
  // Environment pictures other than .hdr (src/ibl/environment-decode.ts): the lighting only, never the scene.
  'image-unknown': 'environment',
  'image-unsupported': 'environment',
  'image-malformed': 'environment',
  'image-too-large': 'environment',
  'gainmap-malformed': 'environment',
  'exr-malformed': 'environment',
  'exr-unsupported': 'environment',
  'exr-truncated': 'environment',
  'exr-too-large': 'environment',
  // The lighting or sky could not be used (src/viewer/environment-source.ts environmentError); the scene stays.
  'environment-failed': 'environment',
  'fetch-failed': 'network',
  aborted: 'aborted',
  'worker-unavailable': 'internal',
  'webgpu-unavailable': 'no-webgpu',
  'device-lost': 'device-reset',
  // A scene upload or a frame the GPU refused (an environment build's is told as environment-failed).
  'gpu-out-of-memory': 'out-of-memory',
  'gpu-validation': 'internal',
  'scene-too-large': 'too-large',
  'bad-option': 'setting',
  'bad-camera': 'setting',
  'render-unsupported': 'internal',
  'bad-attribute': 'setting',
  internal: 'internal',
};

/**
 * The family of one failure. A failure that leaves the scene on screen (not fatal) and is not a setting is the
 * lighting's: the Viewer keeps the product and its previous environment when only a new environment fails.
 */
export function errorFamily(code: RelightErrorCode, fatal: boolean): ErrorFamily {
  const family = ERROR_FAMILY[code];
  if (!fatal && (family === 'file-unreadable' || family === 'network' || family === 'too-large')) return 'environment';
  return family;
}
