/**
 * Every failure the core reports is a RelightError with a stable `code`, so the element can dispatch
 * it, the CLI can map it to an exit status and tests can assert on it without matching message text.
 */
export type RelightErrorCode =
  // PLY header and body
  | 'ply-not-ply'
  | 'ply-missing-end-header'
  | 'ply-unknown-format'
  | 'ply-malformed-header'
  | 'ply-unknown-type'
  | 'ply-list-in-vertex'
  | 'ply-no-vertex-element'
  | 'ply-missing-property'
  | 'ply-bad-sh-count'
  | 'ply-truncated'
  | 'ply-malformed-body'
  | 'ply-too-many-splats'
  | 'ply-empty'
  // splat containers other than PLY (src/loader/formats/): the message names the format
  | 'format-unknown'
  | 'format-unsupported'
  | 'format-unsupported-version'
  | 'format-malformed'
  | 'format-truncated'
  | 'format-too-many-splats'
  | 'format-missing-resource'
  // compression and archives (gzip, zip, zstd) inside those containers
  | 'archive-corrupt'
  | 'archive-too-large'
  // Radiance RGBE (.hdr) header and scanlines
  | 'rgbe-not-rgbe'
  | 'rgbe-malformed-header'
  | 'rgbe-unsupported-format'
  | 'rgbe-missing-resolution'
  | 'rgbe-bad-resolution'
  | 'rgbe-too-large'
  | 'rgbe-truncated'
  | 'rgbe-run-overflow'
  | 'rgbe-bad-scanline'
  // other environment images (src/ibl/environment-decode.ts): LDR photos, gain-map JPEGs, OpenEXR
  | 'image-unknown'
  | 'image-unsupported'
  | 'image-malformed'
  | 'image-too-large'
  | 'gainmap-malformed'
  | 'exr-malformed'
  | 'exr-unsupported'
  | 'exr-truncated'
  | 'exr-too-large'
  // loading in general
  | 'fetch-failed'
  | 'aborted'
  | 'worker-unavailable'
  // an environment (lighting or sky) that could not be used (the scene stays on screen)
  | 'environment-failed'
  // GPU
  | 'webgpu-unavailable'
  | 'device-lost'
  // the GPU refused a stage's work (scene upload, environment build) or ran out of memory for it
  | 'gpu-out-of-memory'
  | 'gpu-validation'
  // a scene whose buffers exceed the device's limits or the page's splat budget (max-splats)
  | 'scene-too-large'
  // load, parse and pack options (LoadOptions, PlyParseOptions, PackOptions)
  | 'bad-option'
  // rendering settings
  | 'bad-camera'
  | 'render-unsupported'
  | 'bad-attribute'
  // a bug, not bad input
  | 'internal';

export class RelightError extends Error {
  readonly code: RelightErrorCode;

  constructor(code: RelightErrorCode, message: string) {
    super(message);
    this.name = 'RelightError';
    this.code = code;
  }
}

export function isRelightError(value: unknown): value is RelightError {
  return value instanceof RelightError;
}
