import { RelightError } from '../errors.ts';
import { halfFromFloatBits } from '../util/half.ts';
import type { HdrImage } from './rgbe/rgbe-image.ts';

/** Half bits of one float32 (given as bits) as radiance: negatives, −0 and NaN → 0, above 65504 (and +Inf) → 65504. */
function radianceHalf(bits: number): number {
  if (bits >>> 31) return 0;
  if ((bits & 0x7f800000) === 0x7f800000 && (bits & 0x7fffff) !== 0) return 0;
  return halfFromFloatBits(bits);
}

/** Bytes of one equirect texel (rgba16float). */
export const EQUIRECT_TEXEL_BYTES = 8;

/** `count` rgb float32 pixels (as bits) → rgba16float texels (alpha 1), as createEquirectTexture stores them. */
export function encodeEquirectTexels(bits: Uint32Array, out: Uint16Array, count: number): void {
  for (let t = 0, s = 0, d = 0; t < count; t++, s += 3, d += 4) {
    out[d] = radianceHalf(bits[s]);
    out[d + 1] = radianceHalf(bits[s + 1]);
    out[d + 2] = radianceHalf(bits[s + 2]);
    out[d + 3] = 0x3c00; // 1.0
  }
}

/** Texels encoded and uploaded at a time: the staging for an 8192×4096 map is 8 MB, not the whole map's 268 MB. */
export const EQUIRECT_UPLOAD_CHUNK_TEXELS = 1 << 20;

/**
 * The equirect on the GPU: rgba16float (filterable everywhere), texel (col, row) = image pixel (col, row) × `scale`,
 * row 0 at the top, alpha 1. Values are made finite and non-negative on the way (WGSL may assume no NaN/Inf), and
 * clamped to the f16 range; for the reference profile (scale 1) that is lossless, since everything ≥ 1 encodes to
 * the same 0.999; the studio sky passes its environment's power-of-two scale, which keeps every value below 32768.
 * Rows are scaled, encoded and written a chunk at a time (`chunkTexels`, whole rows), so the upload holds no copy of
 * the map.
 */
export function createEquirectTexture(
  device: GPUDevice,
  image: HdrImage,
  scale = 1,
  chunkTexels = EQUIRECT_UPLOAD_CHUNK_TEXELS,
): GPUTexture {
  const { width, height } = image;
  const max = device.limits.maxTextureDimension2D;
  if (width > max || height > max) {
    throw new RelightError(
      'rgbe-too-large',
      `equirect ${width}×${height} exceeds this device's texture limit of ${max}`,
    );
  }
  const texture = device.createTexture({
    label: 'EquirectTexture.texture',
    size: [width, height],
    format: 'rgba16float',
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
  });
  const rowsPerChunk = Math.max(1, Math.min(height, Math.floor(chunkTexels / width)));
  const halves = new Uint16Array(rowsPerChunk * width * 4);
  const scaled = scale !== 1 ? new Float32Array(rowsPerChunk * width * 3) : null;
  for (let row = 0; row < height; row += rowsPerChunk) {
    const rows = Math.min(rowsPerChunk, height - row);
    const texels = rows * width;
    const pixels = image.data.subarray(row * width * 3, (row * width + texels) * 3);
    let bits: Uint32Array;
    if (scaled) {
      for (let i = 0; i < pixels.length; i++) scaled[i] = pixels[i] * scale; // a power of two: exact
      bits = new Uint32Array(scaled.buffer, 0, texels * 3);
    } else {
      bits = new Uint32Array(pixels.buffer, pixels.byteOffset, texels * 3);
    }
    encodeEquirectTexels(bits, halves, texels);
    device.queue.writeTexture(
      { texture, origin: [0, row] },
      halves.subarray(0, texels * 4),
      { bytesPerRow: width * EQUIRECT_TEXEL_BYTES, rowsPerImage: rows },
      [width, rows],
    );
  }
  return texture;
}
