import { RelightError } from '../../errors.ts';
import { MAX_RGBE_HEADER_BYTES, scanRgbeHeader, type RgbeHeader } from './rgbe-header.ts';
import { RgbeScanlineReader } from './rgbe-scanline.ts';
import { rgbeToRadiance } from './rgbe-radiance.ts';
import type { RgbeImage } from './rgbe-image.ts';
import { GrowableBytes } from '../../util/growable-bytes.ts';

export interface RgbeDecodeOptions {
  /**
   * Total file size when known (file length, Content-Length). A header that declares more pixels than any
   * encoding could fit in the file fails as `rgbe-truncated` before anything is allocated for them.
   */
  readonly totalBytes?: number;
  /** Refuse pictures with more pixels than this (default 8192 × 8192). */
  readonly maxPixels?: number;
}

export const DEFAULT_MAX_RGBE_PIXELS = 8192 * 8192;

/** Base-256 digits of n: how many old-style run quads it takes to repeat a pixel n times. */
function runQuads(n: number): number {
  let d = 0;
  for (; n > 0; n = Math.floor(n / 256)) d++;
  return d;
}

/**
 * The fewest bytes any valid encoding of the body can take: the first pixel flat, every other pixel repeated by
 * old-style run quads (which may carry a scanline on from the previous one's last pixel).
 */
function minimumBodyBytes(scanlines: number, length: number): number {
  return 4 + 4 * runQuads(length - 1) + (scanlines - 1) * 4 * runQuads(length);
}

/**
 * Incremental Radiance RGBE decoder: feed it the file in chunks as they arrive (`push`), then `finish()`.
 * Every byte is decoded as it arrives and the scanline reader keeps its place across chunks (at most 3 bytes of a
 * split pixel are held back), so the encoded file is never held and any chunking costs the same. The decoded RGBE
 * quads (4 bytes a pixel) grow as data arrives, so a header that lies about its size costs no more memory than
 * the data actually sent; the float image is made at `finish()`.
 * Bytes after the last scanline are ignored (`done` turns true once it is read).
 */
/** Whether `bytes` hold a blank line (\n\n, or \n\r\n) starting at or after `from`. */
function hasBlankLine(bytes: Uint8Array, from: number): boolean {
  for (let i = bytes.indexOf(0x0a, from); i >= 0 && i + 1 < bytes.length; i = bytes.indexOf(0x0a, i + 1)) {
    if (bytes[i + 1] === 0x0a || (bytes[i + 1] === 0x0d && bytes[i + 2] === 0x0a)) return true;
  }
  return false;
}

export class RgbeStreamDecoder {
  private readonly options: RgbeDecodeOptions;
  private readonly headerBytes = new GrowableBytes();
  /** Whether the header's blank line (\n\n or \n\r\n) has arrived. */
  private blankLineSeen = false;
  private headerInfo: RgbeHeader | null = null;
  private pixels: Uint8Array = new Uint8Array(0);
  private scanline = 0;
  private reader: RgbeScanlineReader | null = null;
  private bytesSeen = 0;

  constructor(options: RgbeDecodeOptions = {}) {
    this.options = options;
  }

  /** The parsed header, once its resolution line has arrived. */
  get header(): RgbeHeader | null {
    return this.headerInfo;
  }

  /** Scanlines decoded so far, in file order. */
  get scanlinesDecoded(): number {
    return this.scanline;
  }

  /** True once the last scanline has been read; later bytes are not needed. */
  get done(): boolean {
    return this.headerInfo !== null && this.scanline === this.headerInfo.scanlines;
  }

  push(chunk: Uint8Array): void {
    this.bytesSeen += chunk.length;
    if (chunk.length === 0 || this.done) return;
    if (!this.headerInfo) {
      const before = this.headerBytes.length;
      let joined = chunk;
      if (before > 0) {
        this.headerBytes.append(chunk);
        joined = this.headerBytes.view();
      }
      // The header ends with a blank line and the resolution line after it: until both have come no scan can
      // finish it, and scanning a header that trickles in small chunks from its start each time is quadratic.
      // The first chunk is scanned at once (a file that is not RGBE fails on its first bytes).
      if (!this.blankLineSeen) this.blankLineSeen = hasBlankLine(joined, Math.max(0, before - 2));
      const worthScanning =
        before === 0 ||
        joined.length >= MAX_RGBE_HEADER_BYTES ||
        (this.blankLineSeen && joined.subarray(before).includes(0x0a));
      const scan = worthScanning ? scanRgbeHeader(joined, false) : null;
      if (!scan) {
        if (before === 0) this.headerBytes.append(chunk);
        return;
      }
      this.headerBytes.clear();
      this.startBody(scan.header, scan.dataOffset);
      chunk = joined.subarray(scan.dataOffset);
    }
    this.consume(chunk);
  }

  finish(): RgbeImage {
    if (!this.headerInfo) {
      const scan = scanRgbeHeader(this.headerBytes.view(), true)!;
      this.headerBytes.clear();
      this.startBody(scan.header, scan.dataOffset);
      // scanRgbeHeader at the end only returns when the resolution line was the file's last bytes.
    }
    const header = this.headerInfo!;
    if (!this.done) {
      throw new RelightError(
        'rgbe-truncated',
        `RGBE file is truncated: it ends in scanline ${this.scanline} of ${header.scanlines} (0-based, file order) after ${this.bytesSeen} bytes`,
      );
    }
    const data = rgbeToRadiance(this.pixels, header);
    this.pixels = new Uint8Array(0);
    return { width: header.width, height: header.height, data, header };
  }

  private startBody(header: RgbeHeader, dataOffset: number): void {
    const pixels = header.width * header.height;
    const max = this.options.maxPixels ?? DEFAULT_MAX_RGBE_PIXELS;
    if (header.width > max || header.height > max || pixels > max) {
      throw new RelightError(
        'rgbe-too-large',
        `RGBE picture declares ${header.width} × ${header.height} pixels; the limit is ${max} pixels`,
      );
    }
    const total = this.options.totalBytes;
    if (total !== undefined) {
      const needed = dataOffset + minimumBodyBytes(header.scanlines, header.scanlineLength);
      if (needed > total) {
        throw new RelightError(
          'rgbe-truncated',
          `RGBE file is truncated: ${header.width} × ${header.height} pixels need at least ${needed} bytes, the file has ${total}`,
        );
      }
    }
    this.headerInfo = header;
    this.reader = new RgbeScanlineReader(header.scanlineLength);
    // A flat body decodes to about its own size: start there (the bytes are on their way anyway), grow if RLE.
    const full = header.scanlines * header.scanlineLength * 4;
    this.pixels = new Uint8Array(Math.min(full, Math.max(1 << 16, total !== undefined ? total - dataOffset : 0)));
  }

  /** Feeds body bytes to the scanline reader, one scanline after another, until they or the picture run out. */
  private consume(chunk: Uint8Array): void {
    const header = this.headerInfo!;
    const reader = this.reader!;
    const lineBytes = header.scanlineLength * 4;
    let pos = 0;
    while (pos < chunk.length && this.scanline < header.scanlines) {
      const outPos = this.scanline * lineBytes;
      this.reserve(outPos + lineBytes);
      pos = reader.read(chunk, pos, chunk.length, this.pixels, outPos, this.scanline);
      if (!reader.complete) break;
      reader.next();
      this.scanline++;
    }
  }

  /** Grows the RGBE buffer geometrically, never beyond the declared picture. */
  private reserve(bytes: number): void {
    if (bytes <= this.pixels.length) return;
    const header = this.headerInfo!;
    const full = header.scanlines * header.scanlineLength * 4;
    const next = new Uint8Array(Math.min(full, Math.max(bytes, 2 * this.pixels.length, 1 << 16)));
    next.set(this.pixels);
    this.pixels = next;
  }
}

/** Decodes a whole file held in memory. */
export function decodeRgbe(bytes: Uint8Array | ArrayBuffer, options: RgbeDecodeOptions = {}): RgbeImage {
  const view = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const decoder = new RgbeStreamDecoder({ totalBytes: view.length, ...options });
  decoder.push(view);
  return decoder.finish();
}
