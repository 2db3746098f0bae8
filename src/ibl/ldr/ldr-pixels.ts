import { RelightError } from '../../errors.ts';
import { checkLdrDensity, checkLdrSize, readLdrSize, type LdrFormat } from './ldr-size.ts';

/** Decoded code values: RGB or RGBA interleaved, 8 bits (16 for a 16-bit PNG in Node). */
export interface LdrPixels {
  readonly width: number;
  readonly height: number;
  readonly channels: 3 | 4;
  readonly data: Uint8Array | Uint8ClampedArray | Uint16Array;
}

/** Where the browser's own decoders are: a page or a worker with createImageBitmap and OffscreenCanvas. */
export function hasBrowserImageDecoder(): boolean {
  return typeof createImageBitmap === 'function' && typeof OffscreenCanvas === 'function';
}

/**
 * Decodes a JPEG / PNG / WebP / AVIF to code values, after checking its declared size against `maxPixels`.
 * In a browser (or its worker) the browser decodes it, with colour-space conversion off and no premultiplication,
 * so the file's own sRGB bytes come back. Elsewhere (Node: the CLI, Dawn tests) maintained JS/wasm decoders do:
 * fast-png, jpeg-js, @jsquash/webp; Node has no AVIF decoder here, so AVIF fails as `image-unsupported`.
 */
export async function decodeLdrPixels(bytes: Uint8Array, format: LdrFormat, maxPixels: number): Promise<LdrPixels> {
  const size = readLdrSize(bytes, format);
  checkLdrSize(size, format, maxPixels);
  checkLdrDensity(size, bytes, format);
  return hasBrowserImageDecoder() ? decodeInBrowser(bytes, format, maxPixels) : decodeInNode(bytes, format, maxPixels);
}

async function decodeInBrowser(bytes: Uint8Array, format: LdrFormat, maxPixels: number): Promise<LdrPixels> {
  let bitmap: ImageBitmap;
  try {
    bitmap = await createImageBitmap(new Blob([bytes as Uint8Array<ArrayBuffer>]), {
      colorSpaceConversion: 'none',
      premultiplyAlpha: 'none',
    });
  } catch (e) {
    throw new RelightError(
      format === 'avif' ? 'image-unsupported' : 'image-malformed',
      `this browser could not decode the ${format.toUpperCase()} environment${format === 'avif' ? ' (it may not support AVIF)' : ''}: ${e instanceof Error ? e.message : String(e)}`,
    );
  }
  try {
    const { width, height } = bitmap;
    checkLdrSize({ width, height }, format, maxPixels);
    const canvas = new OffscreenCanvas(width, height);
    const context = canvas.getContext('2d', { colorSpace: 'srgb', willReadFrequently: true });
    if (!context) throw new RelightError('image-unsupported', 'this browser has no 2D OffscreenCanvas to read images');
    context.drawImage(bitmap, 0, 0);
    return { width, height, channels: 4, data: context.getImageData(0, 0, width, height).data };
  } finally {
    bitmap.close();
  }
}

async function decodeInNode(bytes: Uint8Array, format: LdrFormat, maxPixels: number): Promise<LdrPixels> {
  const fail = (e: unknown): never => {
    if (e instanceof RelightError) throw e;
    throw new RelightError(
      'image-malformed',
      `${format.toUpperCase()} environment could not be decoded: ${e instanceof Error ? e.message : String(e)}`,
    );
  };
  switch (format) {
    case 'png': {
      const { decode, convertIndexedToRgb } = await import('fast-png');
      try {
        const png = decode(bytes);
        if (png.palette)
          return {
            width: png.width,
            height: png.height,
            channels: png.palette[0]!.length === 4 ? 4 : 3,
            data: convertIndexedToRgb(png) as Uint8Array,
          };
        if (png.depth < 8)
          throw new RelightError('image-unsupported', `PNG environments of ${png.depth}-bit grey are not supported`);
        return { width: png.width, height: png.height, ...expandGrey(png.data, png.channels) };
      } catch (e) {
        return fail(e);
      }
    }
    case 'jpeg': {
      const { decode } = await import('jpeg-js');
      try {
        const jpeg = decode(bytes, {
          useTArray: true,
          formatAsRGBA: false,
          maxResolutionInMP: maxPixels / 1e6,
          maxMemoryUsageInMB: Math.max(512, (maxPixels * 8) / 2 ** 20),
        });
        return { width: jpeg.width, height: jpeg.height, channels: 3, data: jpeg.data };
      } catch (e) {
        return fail(e);
      }
    }
    case 'webp': {
      const { decodeWebp } = await import('../../format/webp-decode.ts');
      try {
        const webp = await decodeWebp(bytes, 'WebP environment', maxPixels);
        return { width: webp.width, height: webp.height, channels: 4, data: webp.data };
      } catch (e) {
        const message = e instanceof Error ? e.message : String(e);
        const code =
          e instanceof RelightError && e.code === 'format-unsupported' ? 'image-unsupported' : 'image-malformed';
        throw new RelightError(code, message);
      }
    }
    case 'avif':
      throw new RelightError(
        'image-unsupported',
        'AVIF environments are decoded by the browser; outside one (Node, the CLI) there is no AVIF decoder: convert it to PNG, WebP or JPEG',
      );
  }
}

/** Grey and grey + alpha PNGs → RGB; RGB and RGBA pass through. */
function expandGrey(
  data: Uint8Array | Uint8ClampedArray | Uint16Array,
  channels: number,
): { channels: 3 | 4; data: Uint8Array | Uint8ClampedArray | Uint16Array } {
  if (channels === 3 || channels === 4) return { channels, data };
  const n = data.length / channels;
  const out = data instanceof Uint16Array ? new Uint16Array(n * 3) : new Uint8Array(n * 3);
  for (let i = 0; i < n; i++) out[i * 3] = out[i * 3 + 1] = out[i * 3 + 2] = data[i * channels]!;
  return { channels: 3, data: out };
}
