import { RelightError } from '../errors.ts';

/** WebP header reading, apart from the codec so that a size check does not pull libwebp's wasm into a bundle. */

/** What a WebP's RIFF header says, read without decoding. */
export interface WebpInfo {
  readonly width: number;
  readonly height: number;
  /** VP8L (lossless) bitstream; false for VP8 (lossy), whose bytes are not exact. */
  readonly lossless: boolean;
  readonly animated: boolean;
}

const fourcc = (b: Uint8Array, at: number): string => String.fromCharCode(b[at]!, b[at + 1]!, b[at + 2]!, b[at + 3]!);
const u32 = (b: Uint8Array, at: number): number =>
  (b[at]! | (b[at + 1]! << 8) | (b[at + 2]! << 16) | (b[at + 3]! << 24)) >>> 0;
const u24 = (b: Uint8Array, at: number): number => b[at]! | (b[at + 1]! << 8) | (b[at + 2]! << 16);

/** The error of a WebP that is not what it should be; `name` labels it ("SOG means_l.webp"). */
export function malformed(name: string, what: string): RelightError {
  return new RelightError('format-malformed', `${name}: ${what}`);
}

/**
 * Reads a WebP's dimensions and bitstream kind from its header (RIFF container, then a VP8L, VP8 or VP8X chunk;
 * https://developers.google.com/speed/webp/docs/riff_container), so callers can check the size before anything
 * is allocated for the pixels. `name` labels the messages ("SOG means_l.webp").
 */
export function readWebpInfo(bytes: Uint8Array, name: string): WebpInfo {
  if (bytes.length < 30 || fourcc(bytes, 0) !== 'RIFF' || fourcc(bytes, 8) !== 'WEBP') {
    throw malformed(name, `is not a WebP image (${bytes.length} bytes without a RIFF/WEBP header)`);
  }
  const riffEnd = Math.min(bytes.length, 8 + u32(bytes, 4));
  let width = 0;
  let height = 0;
  let animated = false;
  let extended = false;
  for (let at = 12; at + 8 <= riffEnd; ) {
    const id = fourcc(bytes, at);
    const size = u32(bytes, at + 4);
    const body = at + 8;
    if (body + size > bytes.length) throw malformed(name, `is truncated inside its ${id.trim()} chunk`);
    if (id === 'VP8X') {
      if (size < 10) throw malformed(name, 'has a VP8X chunk too short to hold the canvas size');
      extended = true;
      animated = (bytes[body]! & 0x02) !== 0;
      width = u24(bytes, body + 4) + 1;
      height = u24(bytes, body + 7) + 1;
    } else if (id === 'VP8L') {
      if (size < 5 || bytes[body] !== 0x2f) throw malformed(name, 'has a VP8L chunk without the lossless signature');
      const bits = u32(bytes, body + 1);
      const w = (bits & 0x3fff) + 1;
      const h = ((bits >>> 14) & 0x3fff) + 1;
      if (extended && (w !== width || h !== height)) throw malformed(name, 'has a bitstream sized unlike its canvas');
      return { width: w, height: h, lossless: true, animated };
    } else if (id === 'VP8 ') {
      if (size < 10 || bytes[body + 3] !== 0x9d || bytes[body + 4] !== 0x01 || bytes[body + 5] !== 0x2a) {
        throw malformed(name, 'has a VP8 chunk without the key-frame start code');
      }
      const w = (bytes[body + 6]! | (bytes[body + 7]! << 8)) & 0x3fff;
      const h = (bytes[body + 8]! | (bytes[body + 9]! << 8)) & 0x3fff;
      return { width: extended ? width : w, height: extended ? height : h, lossless: false, animated };
    } else if (id === 'ANMF' && extended) {
      return { width, height, lossless: false, animated: true };
    }
    at = body + size + (size & 1);
  }
  throw malformed(name, 'has no image bitstream (no VP8L or VP8 chunk)');
}
