import { RelightError } from '../errors.ts';
import { halfFromFloatBits } from '../loader/half.ts';
import type { HdrImage } from './rgbe-image.ts';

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

/**
 * The equirect on the GPU: rgba16float (filterable everywhere), texel (col, row) = image pixel (col, row) × `scale`,
 * row 0 at the top, alpha 1. Values are made finite and non-negative on the way (WGSL may assume no NaN/Inf), and
 * clamped to the f16 range; for the reference profile (scale 1) that is lossless, since everything ≥ 1 encodes to
 * the same 0.999; the studio sky passes its environment's power-of-two scale, which keeps every value below 32768.
 */
export function createEquirectTexture(device: GPUDevice, image: HdrImage, scale = 1): GPUTexture {
  const { width, height } = image;
  const max = device.limits.maxTextureDimension2D;
  if (width > max || height > max) {
    throw new RelightError('rgbe-too-large', `equirect ${width}×${height} exceeds this device's texture limit of ${max}`);
  }
  let bits = new Uint32Array(image.data.buffer, image.data.byteOffset, width * height * 3);
  if (scale !== 1) {
    const scaled = Float32Array.from(image.data.subarray(0, width * height * 3), (v) => v * scale); // a power of two: exact
    bits = new Uint32Array(scaled.buffer);
  }
  const halves = new Uint16Array(width * height * 4);
  encodeEquirectTexels(bits, halves, width * height);
  const texture = device.createTexture({
    label: 'EquirectTexture.texture',
    size: [width, height],
    format: 'rgba16float',
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
  });
  device.queue.writeTexture({ texture }, halves, { bytesPerRow: width * EQUIRECT_TEXEL_BYTES, rowsPerImage: height }, [width, height]);
  return texture;
}
