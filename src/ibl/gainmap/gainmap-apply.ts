import type { HdrImage } from '../rgbe/rgbe-image.ts';
import { srgbTable } from '../ldr/ldr-linearize.ts';
import type { GainMapMetadata } from './gainmap-container.ts';

/** Decoded 8-bit pixels: RGB or RGBA interleaved. */
export interface Rgba8 {
  readonly width: number;
  readonly height: number;
  readonly channels: 3 | 4;
  readonly data: Uint8Array | Uint8ClampedArray;
}

/**
 * The HDR rendition of a gain-map image at full HDR capacity (weight 1; Adobe Gain Map spec 1.0, "Applying the
 * gain map"; ISO 21496-1 is the same math):
 *
 *   recovery = g^(1/Gamma), g the gain map's code value / 255 (not linearised)
 *   log2 boost = GainMapMin·(1 − recovery) + GainMapMax·recovery
 *   HDR = (SDR + OffsetSDR)·2^boost − OffsetHDR, SDR the base's linear value (sRGB EOTF)
 *
 * A base that is already the HDR rendition (BaseRenditionIsHDR) is returned linearised as it is. A gain map smaller
 * than the base is sampled bilinearly at the base's pixel centres; a grey one applies to all three channels.
 * Results below zero are clamped to 0.
 */
export function applyGainMap(base: Rgba8, gainMap: Rgba8, meta: GainMapMetadata): HdrImage {
  const { width, height } = base;
  const eotf = srgbTable(8);
  const out = new Float32Array(width * height * 3);
  if (meta.baseRenditionIsHdr) {
    for (let i = 0; i < width * height; i++) {
      for (let c = 0; c < 3; c++) out[i * 3 + c] = eotf[base.data[i * base.channels + c]!]!;
    }
    return { width, height, data: out };
  }
  // log2 boost per channel for every gain-map code value.
  const boost = [0, 1, 2].map((c) => {
    const table = new Float32Array(256);
    for (let v = 0; v < 256; v++) {
      const recovery = (v / 255) ** (1 / meta.gamma[c]!);
      table[v] = meta.gainMapMin[c]! * (1 - recovery) + meta.gainMapMax[c]! * recovery;
    }
    return table;
  });
  const gw = gainMap.width,
    gh = gainMap.height,
    gc = gainMap.channels;
  const g = gainMap.data;
  for (let y = 0; y < height; y++) {
    const fy = Math.min(Math.max(((y + 0.5) * gh) / height - 0.5, 0), gh - 1);
    const y0 = Math.floor(fy),
      y1 = Math.min(y0 + 1, gh - 1),
      ty = fy - y0;
    for (let x = 0; x < width; x++) {
      const fx = Math.min(Math.max(((x + 0.5) * gw) / width - 0.5, 0), gw - 1);
      const x0 = Math.floor(fx),
        x1 = Math.min(x0 + 1, gw - 1),
        tx = fx - x0;
      const i = y * width + x;
      for (let c = 0; c < 3; c++) {
        // A grey gain map (decoded as equal R, G, B) gives the same boost to every channel; so does this read.
        const t = boost[c]!;
        const at = (xx: number, yy: number) => t[g[(yy * gw + xx) * gc + c]!]!;
        const logBoost =
          (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) + (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
        const sdr = eotf[base.data[i * base.channels + c]!]!;
        out[i * 3 + c] = Math.max(0, (sdr + meta.offsetSdr[c]!) * 2 ** logBoost - meta.offsetHdr[c]!);
      }
    }
  }
  return { width, height, data: out };
}
