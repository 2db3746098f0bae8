import { RelightError } from '../../errors.ts';
import { readWebpInfo } from '../../format/webp-info.ts';

/** The compressed LDR image formats an environment may come in (detected by magic bytes). */
export type LdrFormat = 'jpeg' | 'png' | 'webp' | 'avif';

const malformed = (format: LdrFormat, what: string) =>
  new RelightError('image-malformed', `${format.toUpperCase()} environment ${what}`);

function jpegSize(b: Uint8Array): { width: number; height: number } {
  let at = 2;
  while (at + 4 <= b.length) {
    if (b[at] !== 0xff) throw malformed('jpeg', 'has bytes between its markers');
    const marker = b[at + 1]!;
    if (marker === 0xff) {
      at++;
      continue;
    }
    if (marker === 0xd8 || (marker >= 0xd0 && marker <= 0xd7)) {
      at += 2;
      continue;
    }
    const length = (b[at + 2]! << 8) | b[at + 3]!;
    // SOF0…SOF15 carry the frame size; C4 (DHT), C8 (JPG) and CC (DAC) share the range but are not frames.
    if (marker >= 0xc0 && marker <= 0xcf && marker !== 0xc4 && marker !== 0xc8 && marker !== 0xcc) {
      if (at + 9 > b.length) break;
      return { height: (b[at + 5]! << 8) | b[at + 6]!, width: (b[at + 7]! << 8) | b[at + 8]! };
    }
    if (marker === 0xda || length < 2) break;
    at += 2 + length;
  }
  throw malformed('jpeg', 'has no frame header (SOF) before its image data');
}

/**
 * Huffman-coded JPEG (baseline, extended and progressive: what every decoder here reads) spends at least one bit
 * on each 8 × 8 block's DC coefficient, so a file holds at most 512 pixels per byte. A size past that is a header
 * edited to make the decoder allocate a picture the data cannot fill: refused before the allocation.
 */
const JPEG_MAX_PIXELS_PER_BYTE = 512;

function checkJpegDensity(size: { width: number; height: number }, bytes: number): void {
  if (size.width * size.height > bytes * JPEG_MAX_PIXELS_PER_BYTE) {
    throw malformed(
      'jpeg',
      `declares ${size.width} × ${size.height} pixels, more than its ${bytes} bytes can encode (one bit per 8 × 8 block at the least)`,
    );
  }
}

/** Deflate's densest code: a 258-byte match in two bits, so one compressed byte inflates to at most 1032. */
const DEFLATE_MAX_RATIO = 1032;
/** Samples per pixel of each PNG colour type (grey, RGB, palette, grey + alpha, RGBA). */
const PNG_CHANNELS: Readonly<Record<number, number>> = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 };

/**
 * A PNG's scanlines (a filter byte and the packed samples of each row) come out of one zlib stream in its IDAT
 * chunks, which no file can inflate past 1032 times its size: a larger declared picture is a header edited to
 * make the decoder allocate what the data cannot fill, refused before the allocation.
 */
function checkPngDensity(size: { width: number; height: number }, bytes: Uint8Array): void {
  const depth = bytes[24]!;
  const channels = PNG_CHANNELS[bytes[25]!] ?? 1;
  const rowBytes = 1 + Math.ceil((size.width * channels * depth) / 8);
  if (size.height * rowBytes > bytes.length * DEFLATE_MAX_RATIO) {
    throw malformed(
      'png',
      `declares ${size.width} × ${size.height} pixels, more than its ${bytes.length} bytes can inflate to`,
    );
  }
}

function avifSize(b: Uint8Array): { width: number; height: number } {
  // The image spatial extents property ('ispe', ISO/IEC 23008-12): size, 'ispe', version/flags, width, height.
  const end = Math.min(b.length, 1 << 16) - 16;
  for (let i = 4; i < end; i++) {
    if (b[i] === 0x69 && b[i + 1] === 0x73 && b[i + 2] === 0x70 && b[i + 3] === 0x65) {
      const view = new DataView(b.buffer, b.byteOffset + i + 8, 8);
      return { width: view.getUint32(0), height: view.getUint32(4) };
    }
  }
  throw malformed('avif', "has no image size ('ispe') in its first 64 KiB");
}

/** The picture size a file declares, read from its header before anything is decoded. */
export function readLdrSize(bytes: Uint8Array, format: LdrFormat): { width: number; height: number } {
  switch (format) {
    case 'png':
      if (bytes.length < 26) throw malformed('png', 'is too short to hold its IHDR chunk');
      return {
        width: new DataView(bytes.buffer, bytes.byteOffset + 16, 4).getUint32(0),
        height: new DataView(bytes.buffer, bytes.byteOffset + 20, 4).getUint32(0),
      };
    case 'jpeg':
      return jpegSize(bytes);
    case 'webp':
      try {
        return readWebpInfo(bytes, 'WebP environment');
      } catch (e) {
        throw new RelightError('image-malformed', e instanceof Error ? e.message : String(e));
      }
    case 'avif':
      return avifSize(bytes);
  }
}

/** Refuses a declared size above the limit (or an empty one) before pixels are allocated for it. */
export function checkLdrSize(size: { width: number; height: number }, format: LdrFormat, maxPixels: number): void {
  const { width, height } = size;
  if (!(width >= 1 && height >= 1)) throw malformed(format, `declares an empty picture (${width} × ${height})`);
  if (width > maxPixels || height > maxPixels || width * height > maxPixels) {
    throw new RelightError(
      'image-too-large',
      `${format.toUpperCase()} environment is ${width} × ${height} pixels; the limit is ${maxPixels} pixels`,
    );
  }
}

/**
 * Refuses a declared size the file's bytes cannot fill (after checkLdrSize, so a size over the limit says so):
 * PNG and JPEG have densest codes that bound the pixels per byte; WebP and AVIF are left to their decoders.
 */
export function checkLdrDensity(size: { width: number; height: number }, bytes: Uint8Array, format: LdrFormat): void {
  if (format === 'png') checkPngDensity(size, bytes);
  else if (format === 'jpeg') checkJpegDensity(size, bytes.length);
}
