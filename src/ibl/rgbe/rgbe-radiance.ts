import type { RgbeHeader } from './rgbe-header.ts';
import { scanlinePlacement } from './rgbe-orientation.ts';

/**
 * Turns RGBE quads in file order into linear float RGB radiance, (m + 0.5)·2^(e − 136) and exactly 0 for e = 0 as
 * Radiance's own `colr_color` decodes (`src/common/color.c`): top row first, left to right, +Y up, whatever the
 * file's orientation; divided by the header's EXPOSURE product and per-channel COLORCORR product, so values are
 * true radiance. Nothing is clamped or replaced here: an EXPOSURE of 0 gives Inf (and 0/0 = NaN for black), a
 * tiny one can overflow float32 to Inf; `sanitizeRadiance` deals with both.
 */
export function rgbeToRadiance(rgbe: Uint8Array, header: RgbeHeader): Float32Array {
  const { width, height, scanlines, scanlineLength: length, orientation } = header;
  const out = new Float32Array(width * height * 3);
  // scale[c·256 + e] = 2^(e−136) / (EXPOSURE · COLORCORR[c]); zero[c] = 0 / (…), the stored 0 made "true".
  const scale = new Float64Array(3 * 256);
  const zero = new Float64Array(3);
  for (let c = 0; c < 3; c++) {
    const divisor = header.exposure * header.colorCorrection[c];
    zero[c] = 0 / divisor;
    for (let e = 1; e < 256; e++) scale[c * 256 + e] = 2 ** (e - 136) / divisor;
  }
  const identity = header.exposure === 1 && header.colorCorrection.every((c) => c === 1);
  let q = 0;
  for (let s = 0; s < scanlines; s++) {
    const { start, step } = scanlinePlacement(orientation, width, height, s);
    let o = start * 3;
    const o3 = step * 3;
    if (identity) {
      for (let p = 0; p < length; p++, q += 4, o += o3) {
        const e = rgbe[q + 3];
        if (e === 0) {
          out[o] = 0;
          out[o + 1] = 0;
          out[o + 2] = 0;
        } else {
          const f = scale[e];
          out[o] = (rgbe[q] + 0.5) * f;
          out[o + 1] = (rgbe[q + 1] + 0.5) * f;
          out[o + 2] = (rgbe[q + 2] + 0.5) * f;
        }
      }
    } else {
      for (let p = 0; p < length; p++, q += 4, o += o3) {
        const e = rgbe[q + 3];
        if (e === 0) {
          out[o] = zero[0];
          out[o + 1] = zero[1];
          out[o + 2] = zero[2];
        } else {
          out[o] = (rgbe[q] + 0.5) * scale[e];
          out[o + 1] = (rgbe[q + 1] + 0.5) * scale[256 + e];
          out[o + 2] = (rgbe[q + 2] + 0.5) * scale[512 + e];
        }
      }
    }
  }
  return out;
}
