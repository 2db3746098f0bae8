import type { RgbeHeader } from './rgbe-header.ts';

/** A linear HDR image in the layout the IBL code expects. */
export interface HdrImage {
  readonly width: number;
  readonly height: number;
  /**
   * Linear RGB radiance, float32, 3 values per texel, row-major: top row first, left to right, +Y up.
   * Straight from the decoder it may hold NaN / ±Inf / negative values (see `sanitizeRadiance`).
   * Owns its ArrayBuffer (transferable from a worker).
   */
  readonly data: Float32Array;
}

/** A decoded Radiance file: the image plus what its header said. */
export interface RgbeImage extends HdrImage {
  readonly header: RgbeHeader;
}
