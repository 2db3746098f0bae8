import { RelightError } from '../errors.ts';
import { chunksOf, fetchSource, type ByteSource } from '../util/byte-source.ts';
import { concatChunks } from '../util/bytes.ts';
import { isExr } from './exr/exr-magic.ts';
import { linearizeLdr, type LdrLinearizeOptions } from './ldr/ldr-linearize.ts';
import { decodeLdrPixels, type LdrPixels } from './ldr/ldr-pixels.ts';
import type { LdrFormat } from './ldr/ldr-size.ts';
import { DEFAULT_MAX_RGBE_PIXELS } from './rgbe/rgbe-decoder.ts';
import type { HdrImage } from './rgbe/rgbe-image.ts';
import { decodeRgbeSource } from './rgbe/rgbe-source.ts';

/**
 * Bytes or a URL → a linear HdrImage, whatever the format: detected from the first bytes, never from a file
 * extension (a URL may have none, a page's bytes have no name).
 */

export type EnvironmentFormat = 'rgbe' | 'exr' | 'gainmap-jpeg' | LdrFormat;

export interface EnvironmentDecodeOptions extends LdrLinearizeOptions {
  /** Refuse pictures with more pixels than this (default 8192 × 8192, as for .hdr). */
  readonly maxPixels?: number;
  readonly signal?: AbortSignal;
  /** The fetch's credentials mode for a URL (with-credentials: 'include'); the browser's default otherwise. */
  readonly credentials?: RequestCredentials;
}

/** A decoded environment and the format it was found to be. */
export interface DecodedEnvironment extends HdrImage {
  readonly format: EnvironmentFormat;
}

const ascii = (b: Uint8Array, at: number, n: number) => String.fromCharCode(...b.subarray(at, at + n));

/**
 * The format the magic bytes say (a gain-map JPEG reads as 'jpeg' here: only its MPF index tells it apart), or null.
 * Radiance files start "#?" (RADIANCE, RGBE), OpenEXR with 76 2f 31 01, JPEG with the SOI marker ff d8 ff, PNG with
 * its 8-byte signature, WebP with RIFF…WEBP, AVIF with an ISO-BMFF 'ftyp' box naming the avif or avis brand.
 */
export function detectEnvironmentFormat(b: Uint8Array): Exclude<EnvironmentFormat, 'gainmap-jpeg'> | null {
  if (b.length >= 2 && b[0] === 0x23 && b[1] === 0x3f) return 'rgbe';
  if (isExr(b)) return 'exr';
  if (b.length >= 3 && b[0] === 0xff && b[1] === 0xd8 && b[2] === 0xff) return 'jpeg';
  if (b.length >= 8 && ascii(b, 0, 8) === '\x89PNG\r\n\x1a\n') return 'png';
  if (b.length >= 12 && ascii(b, 0, 4) === 'RIFF' && ascii(b, 8, 4) === 'WEBP') return 'webp';
  if (b.length >= 16 && ascii(b, 4, 4) === 'ftyp') {
    const size = new DataView(b.buffer, b.byteOffset, 4).getUint32(0);
    const brands: string[] = [];
    for (let at = 8; at + 4 <= Math.min(size, b.length, 256); at += 4) brands.push(ascii(b, at, 4));
    if (brands.includes('avif') || brands.includes('avis')) return 'avif';
  }
  return null;
}

function unknown(b: Uint8Array): RelightError {
  const head = Array.from(b.subarray(0, 8), (v) => v.toString(16).padStart(2, '0')).join(' ');
  return new RelightError(
    'image-unknown',
    `not an environment image this viewer reads (Radiance .hdr, OpenEXR, JPEG, gain-map JPEG, PNG, WebP, AVIF); it starts ${head || '(empty)'}`,
  );
}

/** Decodes a whole file held in memory. */
export async function decodeEnvironmentBytes(
  bytes: Uint8Array,
  options: EnvironmentDecodeOptions = {},
): Promise<DecodedEnvironment> {
  const maxPixels = options.maxPixels ?? DEFAULT_MAX_RGBE_PIXELS;
  const format = detectEnvironmentFormat(bytes);
  switch (format) {
    case null:
      throw unknown(bytes);
    case 'rgbe':
      return { ...(await decodeRgbeSource(sourceOf(bytes), { maxPixels })), format };
    case 'exr': {
      // The EXR and gain-map readers load only for their files: a page lit by an .hdr never downloads them.
      const { decodeExr } = await import('./exr/exr-decoder.ts');
      return { ...decodeExr(bytes, { maxPixels }), format };
    }
    case 'jpeg': {
      const { findGainMap } = await import('./gainmap/gainmap-container.ts');
      const gainMap = findGainMap(bytes);
      if (gainMap) {
        const { applyGainMap } = await import('./gainmap/gainmap-apply.ts');
        const base = rgb8(await decodeLdrPixels(gainMap.base, 'jpeg', maxPixels));
        const map = rgb8(await decodeLdrPixels(gainMap.gainMap, 'jpeg', maxPixels));
        return { ...applyGainMap(base, map, gainMap.metadata), format: 'gainmap-jpeg' };
      }
      break;
    }
  }
  const pixels = await decodeLdrPixels(bytes, format, maxPixels);
  const data = linearizeLdr(pixels.data, pixels.width, pixels.height, pixels.channels, options);
  return { width: pixels.width, height: pixels.height, data, format };
}

/** JPEGs decode to 8 bits in every decoder used here. */
function rgb8(p: LdrPixels): LdrPixels & { data: Uint8Array | Uint8ClampedArray } {
  if (p.data instanceof Uint16Array) throw new RelightError('internal', 'a JPEG decoded to 16-bit samples');
  return p as LdrPixels & { data: Uint8Array | Uint8ClampedArray };
}

function sourceOf(bytes: Uint8Array): ByteSource {
  return { totalBytes: bytes.length, chunks: chunksOf(bytes) };
}

/**
 * Fetches and decodes an environment URL. A Radiance file streams through the incremental decoder as it arrives;
 * any other format is collected first (its decoders need the whole file).
 */
export async function fetchEnvironment(
  url: string,
  options: EnvironmentDecodeOptions = {},
): Promise<DecodedEnvironment> {
  const { signal, credentials } = options;
  const source = await fetchSource(url, { ...(signal ? { signal } : {}), ...(credentials ? { credentials } : {}) });
  const iterator = source.chunks[Symbol.asyncIterator]();
  const first = await iterator.next();
  const head: Uint8Array = first.done ? new Uint8Array(0) : first.value;
  // The first chunk again, then the rest of the body. A decoder that stops early (an .hdr's last scanline came)
  // stops the body's own iterator too, so fetchSource reads a short tail to the end instead of leaving it unread
  // (a body left unread is dropped with the request, logged as net::ERR_ABORTED).
  const rest: AsyncIterable<Uint8Array> = {
    async *[Symbol.asyncIterator]() {
      try {
        if (head.length) yield head;
        for (let r = await iterator.next(); !r.done; r = await iterator.next()) yield r.value;
      } finally {
        await iterator.return?.();
      }
    },
  };
  if (head.length >= 2 && head[0] === 0x23 && head[1] === 0x3f) {
    const image = await decodeRgbeSource(
      { totalBytes: source.totalBytes, chunks: rest },
      { maxPixels: options.maxPixels ?? DEFAULT_MAX_RGBE_PIXELS, ...(signal ? { signal } : {}) },
    );
    return { ...image, format: 'rgbe' };
  }
  // The largest plausible file for the pixel limit: uncompressed float RGBA OpenEXR, 16 bytes a pixel.
  const maxBytes = (options.maxPixels ?? DEFAULT_MAX_RGBE_PIXELS) * 16 + (1 << 20);
  const chunks: Uint8Array[] = [];
  let total = 0;
  for await (const chunk of rest) {
    if (signal?.aborted) throw new RelightError('aborted', 'load cancelled by a newer request');
    total += chunk.length;
    if (total > maxBytes) {
      throw new RelightError(
        'image-too-large',
        `environment "${url}" is over ${maxBytes} bytes, more than its pixel limit needs`,
      );
    }
    chunks.push(chunk);
  }
  return decodeEnvironmentBytes(concatChunks(chunks), options);
}
