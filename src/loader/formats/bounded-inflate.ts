import { Decompress as ZstdStream } from 'fzstd';
import { Inflate } from 'fflate';
import { RelightError, isRelightError } from '../../errors.ts';

/**
 * gzip (RFC 1952) and zstd (RFC 8878) decompression that never lets a stream grow past a caller's cap: the input
 * is fed to the decoder in slices and output is counted as it appears, so a bomb stops once it crosses the cap,
 * not after its whole output exists. Every failure is a RelightError: 'archive-corrupt' (bad or truncated data,
 * sizes that contradict the stream's own header or trailer) or 'archive-too-large' (the cap). Library errors are
 * wrapped, never rethrown.
 */

/** Deflate's densest code: a 258-byte match in two bits, so one input byte yields at most 1032 output bytes. */
const DEFLATE_MAX_RATIO = 1032;
/**
 * Input that may pass without output while deflate data is live: a whole stored block (65,535 bytes and its
 * header) is buffered before any of it comes out. Past that the deflate stream has ended before the trailer, and
 * feeding fflate more would only re-copy the leftover bytes it keeps (quadratic in the padding).
 */
const DEFLATE_IDLE_LIMIT = 128 * 1024;
/** Outputs are held in one typed array, whose length stops at 2³² − 1, also the range of gzip's ISIZE. */
const MAX_OUTPUT = 0xffffffff;

const bytesText = (n: number): string => {
  if (n < 1024) return `${n} bytes`;
  if (n < 1024 * 1024) return `${(n / 1024).toFixed(1)} kB`;
  if (n < 1024 * 1024 * 1024) return `${(n / (1024 * 1024)).toFixed(1)} MB`;
  return `${(n / (1024 * 1024 * 1024)).toFixed(2)} GB`;
};

const corrupt = (what: string, why: string): RelightError => new RelightError('archive-corrupt', `${what}: ${why}`);

const tooLarge = (what: string, maxBytes: number): RelightError =>
  new RelightError('archive-too-large', `${what} decompresses to more than its limit of ${bytesText(maxBytes)}`);

function checkCap(maxBytes: number): number {
  if (!(Number.isInteger(maxBytes) && maxBytes >= 0)) {
    throw new RelightError('bad-option', `a decompression limit must be a non-negative integer, got ${maxBytes}`);
  }
  return Math.min(maxBytes, MAX_OUTPUT);
}

/** An output buffer that starts at a size the stream makes plausible and doubles up to the cap. */
class Output {
  private buffer: Uint8Array;
  length = 0;

  constructor(
    initial: number,
    readonly cap: number,
    private readonly what: string,
  ) {
    this.buffer = new Uint8Array(Math.min(initial, cap));
  }

  /** Appends `chunk`, or throws 'archive-too-large' (copying nothing) when it would cross the cap. */
  append(chunk: Uint8Array): void {
    const end = this.length + chunk.length;
    if (end > this.cap) throw tooLarge(this.what, this.cap);
    if (end > this.buffer.length) {
      const grown = new Uint8Array(Math.min(this.cap, Math.max(end, this.buffer.length * 2, 4096)));
      grown.set(this.buffer.subarray(0, this.length));
      this.buffer = grown;
    }
    this.buffer.set(chunk, this.length);
    this.length = end;
  }

  result(): Uint8Array {
    return this.length === this.buffer.length ? this.buffer : this.buffer.slice(0, this.length);
  }
}

// ---------------------------------------------------------------------------------------------- gzip

const CRC_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    table[n] = c >>> 0;
  }
  return table;
})();

function crc32(bytes: Uint8Array): number {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

/** True when `bytes` start with the gzip magic (1f 8b). */
export function isGzip(bytes: Uint8Array): boolean {
  return bytes.length >= 2 && bytes[0] === 0x1f && bytes[1] === 0x8b;
}

const readU32 = (b: Uint8Array, o: number): number =>
  (b[o] | (b[o + 1] << 8) | (b[o + 2] << 16) | (b[o + 3] << 24)) >>> 0;

/**
 * Offset of the deflate data after a gzip member header (RFC 1952 §2.3), checking what a decoder relies on.
 * `whole`: the bytes are the entire stream, so they must also hold some deflate data and the 8-byte trailer.
 */
function gzipBodyStart(bytes: Uint8Array, what: string, whole: boolean): number {
  if (!isGzip(bytes)) throw corrupt(what, 'not a gzip stream (it does not start with 1f 8b)');
  // Header (10) + the shortest deflate stream (2) + CRC32 and ISIZE (8).
  const least = whole ? 20 : 11;
  if (bytes.length < least) {
    throw corrupt(what, `gzip stream of ${bytes.length} bytes is truncated (at least ${least} needed)`);
  }
  if (bytes[2] !== 8) throw corrupt(what, `gzip compression method ${bytes[2]} is not deflate (8)`);
  const flags = bytes[3];
  if (flags & 0xe0) throw corrupt(what, `gzip header has reserved flag bits set (0x${flags.toString(16)})`);
  let at = 10;
  if (flags & 0x04) at += 2 + (bytes[10] | (bytes[11] << 8)); // FEXTRA
  for (const bit of [0x08, 0x10]) {
    // FNAME, FCOMMENT: zero-terminated
    if (!(flags & bit)) continue;
    while (at < bytes.length && bytes[at] !== 0) at++;
    at++;
  }
  if (flags & 0x02) at += 2; // FHCRC
  if (at + (whole ? 10 : 1) > bytes.length) throw corrupt(what, 'gzip stream ends inside its header (truncated)');
  return at;
}

/**
 * Inflates one gzip member's deflate data in slices into `out`, stopping early once `stopAt` bytes exist.
 * `whole`: the bytes are the entire stream and its trailer is their last 8 bytes (SPZ and similar writers emit
 * a single member), so running out of deflate data is an error; otherwise they may be just the file's start.
 */
function inflateGzip(bytes: Uint8Array, out: Output, stopAt: number, what: string, whole: boolean): void {
  const start = gzipBodyStart(bytes, what, whole);
  const body = bytes.subarray(start, whole ? bytes.length - 8 : bytes.length);
  let stop = false;
  const inflate = new Inflate((chunk) => {
    out.append(chunk);
    if (out.length >= stopAt) stop = true;
  });
  let idle = 0;
  try {
    for (let at = 0; at < body.length && !stop && idle <= DEFLATE_IDLE_LIMIT; ) {
      // Small enough that one slice cannot inflate far past what is still allowed (1032 bytes per input byte).
      const room = Math.max(0, Math.min(stopAt, out.cap) - out.length);
      const slice = Math.max(1024, Math.min(65536, Math.ceil(room / DEFLATE_MAX_RATIO)));
      const end = Math.min(body.length, at + slice);
      const before = out.length;
      inflate.push(body.subarray(at, end), whole && end === body.length);
      idle = out.length === before ? idle + end - at : 0;
      at = end;
    }
  } catch (e) {
    if (isRelightError(e)) throw e;
    const why = e instanceof Error ? e.message : String(e);
    throw corrupt(what, `gzip data is corrupt or truncated (${why})`);
  }
  if (whole && idle > DEFLATE_IDLE_LIMIT) {
    throw corrupt(what, 'gzip deflate data ends well before the trailer (padding, or a second member)');
  }
}

/**
 * The whole decompressed content of a single-member gzip stream, at most `maxBytes` long. Checks the trailer's
 * ISIZE and CRC-32 against what was inflated, so a truncated, padded or altered stream is 'archive-corrupt'.
 * `what` names the stream in messages ("SPZ file").
 */
export function gunzipBounded(bytes: Uint8Array, maxBytes: number, what = 'gzip stream'): Uint8Array {
  const cap = checkCap(maxBytes);
  gzipBodyStart(bytes, what, true);
  const declared = gzipDeclaredSize(bytes);
  const plausible = Math.min(cap, declared, (bytes.length - 18) * DEFLATE_MAX_RATIO);
  const out = new Output(plausible, cap, what);
  // A declared size over the cap is not refused up front: a truncated stream's "trailer" is arbitrary bytes,
  // and inflating (bounded by the cap) tells that apart from a real bomb. Under the cap, one byte past the
  // declared size already proves the stream wrong, so a bomb with a small trailer stops there.
  inflateGzip(bytes, out, declared < cap ? declared + 1 : Infinity, what, true);
  const result = out.result();
  if (result.length !== declared) {
    throw corrupt(
      what,
      `gzip inflates to ${result.length} bytes but its trailer declares ${declared} ` +
        '(truncated, padded or concatenated)',
    );
  }
  const crc = readU32(bytes, bytes.length - 8);
  if (crc32(result) !== crc) throw corrupt(what, 'gzip CRC-32 does not match its content');
  return result;
}

/**
 * The first `length` decompressed bytes of a gzip stream (fewer if it, or the part of it given, is shorter),
 * inflating no more than that takes: enough to read a header inside a compressed file before deciding how much
 * to allow for the rest. `complete`: `bytes` are the whole stream, so ending before `length` bytes is an error
 * unless the trailer follows; otherwise they may be only its start (give a sniffer's prefix a kilobyte or so:
 * a dynamic Huffman table alone can take a few hundred bytes). The trailer is not checked.
 */
export function gunzipPrefix(bytes: Uint8Array, length: number, what = 'gzip stream', complete = false): Uint8Array {
  const out = new Output(length, Infinity, what);
  inflateGzip(bytes, out, length, what, complete);
  return out.result().subarray(0, length);
}

/** The gzip trailer's ISIZE: the declared decompressed size modulo 2³² (a claim, checked by `gunzipBounded`). */
export function gzipDeclaredSize(bytes: Uint8Array): number {
  return bytes.length >= 4 ? readU32(bytes, bytes.length - 4) : 0;
}

// ---------------------------------------------------------------------------------------------- zstd

/** The largest block a zstd frame may hold (RFC 8878 §3.1.1.2.4). */
const ZSTD_BLOCK_MAX = 128 * 1024;
/** A window this size is allowed whatever the cap: an encoder that did not know the content size may ask for it. */
const ZSTD_WINDOW_FREE = 8 * 1024 * 1024;

interface ZstdFrame {
  readonly start: number;
  readonly end: number;
  /** Frame_Content_Size, or -1 when the frame does not declare it. */
  readonly contentSize: number;
  /** The most output its blocks can produce. */
  readonly bound: number;
  readonly skippable: boolean;
}

/**
 * Walks the frames and block headers of a zstd stream without decoding (RFC 8878 §3.1), so truncation is found
 * and the output is bounded before any of it is produced, and no frame can ask the decoder for a huge window.
 */
function zstdFrames(bytes: Uint8Array, cap: number, what: string): ZstdFrame[] {
  const frames: ZstdFrame[] = [];
  const truncated = (where: string): RelightError => corrupt(what, `zstd stream ends inside ${where} (truncated)`);
  let at = 0;
  if (bytes.length === 0) throw corrupt(what, 'zstd stream is empty');
  while (at < bytes.length) {
    if (at + 8 > bytes.length) throw truncated('a frame header');
    const magic = readU32(bytes, at);
    if ((magic & 0xfffffff0) === 0x184d2a50) {
      const size = readU32(bytes, at + 4);
      if (at + 8 + size > bytes.length) throw truncated('a skippable frame');
      frames.push({ start: at, end: at + 8 + size, contentSize: 0, bound: 0, skippable: true });
      at += 8 + size;
      continue;
    }
    if (magic !== 0xfd2fb528) {
      throw corrupt(what, `not a zstd frame at byte ${at} (magic 0x${magic.toString(16).padStart(8, '0')})`);
    }
    const start = at;
    const descriptor = bytes[at + 4];
    if (descriptor & 0x08) throw corrupt(what, 'zstd frame header has its reserved bit set');
    const singleSegment = (descriptor >> 5) & 1;
    const fcsFlag = descriptor >> 6;
    const dictBytes = [0, 1, 2, 4][descriptor & 3];
    const fcsBytes = fcsFlag === 0 ? singleSegment : 1 << fcsFlag;
    at += 5;
    let window = 0;
    if (!singleSegment) {
      const w = bytes[at++];
      const base = 2 ** (10 + (w >> 3));
      window = base + (base / 8) * (w & 7);
    }
    let dictionary = 0;
    for (let i = 0; i < dictBytes; i++) dictionary += bytes[at + i] * 2 ** (8 * i);
    at += dictBytes;
    let contentSize = -1;
    if (fcsBytes > 0) {
      contentSize = 0;
      for (let i = 0; i < fcsBytes; i++) contentSize += bytes[at + i] * 2 ** (8 * i);
      if (fcsBytes === 2) contentSize += 256;
    }
    at += fcsBytes;
    if (at > bytes.length) throw truncated('a frame header');
    if (dictionary !== 0) throw corrupt(what, `zstd frame needs dictionary ${dictionary}, which is not available`);
    if (singleSegment) window = contentSize;
    if (contentSize > cap) throw tooLarge(what, cap);
    // The decoder allocates the window up front; a frame cannot need more history than the output may hold.
    if (window > Math.max(cap, ZSTD_WINDOW_FREE)) {
      throw new RelightError(
        'archive-too-large',
        `${what}: zstd frame asks for a ${bytesText(window)} window, more than the ${bytesText(cap)} it may produce`,
      );
    }
    const blockMax = Math.min(ZSTD_BLOCK_MAX, singleSegment ? Math.max(contentSize, 1) : window);
    let bound = 0;
    for (let last = false; !last; ) {
      if (at + 3 > bytes.length) throw truncated('a block header');
      const header = bytes[at] | (bytes[at + 1] << 8) | (bytes[at + 2] << 16);
      at += 3;
      last = (header & 1) === 1;
      const type = (header >> 1) & 3;
      const size = header >>> 3;
      if (type === 3) throw corrupt(what, 'zstd block has the reserved block type');
      if (size > blockMax) {
        throw corrupt(what, `zstd block of ${size} bytes exceeds the frame's ${blockMax}-byte block maximum`);
      }
      const stored = type === 1 ? 1 : size;
      if (at + stored > bytes.length) throw truncated('a block');
      at += stored;
      bound += type === 2 ? blockMax : size;
    }
    if (descriptor & 0x04) at += 4; // Content_Checksum (fzstd does not verify it)
    if (at > bytes.length) throw truncated('a frame checksum');
    if (contentSize >= 0 && contentSize > bound) {
      throw corrupt(what, `zstd frame declares ${contentSize} bytes but its blocks hold at most ${bound}`);
    }
    frames.push({ start, end: at, contentSize, bound: contentSize >= 0 ? contentSize : bound, skippable: false });
  }
  return frames;
}

/**
 * The most bytes a zstd stream can decompress to, from its frame and block headers alone (no decoding); throws
 * 'archive-corrupt' for a stream whose structure is broken or truncated ('archive-too-large' past 4 GB). Lets a
 * reader compare a declared count with the compressed bytes before allocating for it.
 */
export function zstdMaxDecompressedSize(bytes: Uint8Array): number {
  return zstdFrames(bytes, MAX_OUTPUT, 'zstd stream').reduce((sum, f) => sum + f.bound, 0);
}

/**
 * The whole decompressed content of a zstd stream (one or more frames), at most `maxBytes` long. Each frame that
 * declares its content size must decompress to exactly that.
 */
export function zstdDecompressBounded(bytes: Uint8Array, maxBytes: number, what = 'zstd stream'): Uint8Array {
  const cap = checkCap(maxBytes);
  const frames = zstdFrames(bytes, cap, what);
  // Start at the declared sizes (each checked against its blocks and the cap) when every frame has one.
  const declared = frames.every((f) => f.skippable || f.contentSize >= 0);
  const initial = frames.reduce((sum, f) => sum + (declared ? f.contentSize : f.bound), 0);
  const out = new Output(declared ? initial : Math.min(initial, 1024 * 1024), cap, what);
  for (const frame of frames) {
    if (frame.skippable) continue;
    const before = out.length;
    try {
      const stream = new ZstdStream((chunk) => out.append(chunk));
      stream.push(bytes.subarray(frame.start, frame.end), true);
    } catch (e) {
      if (isRelightError(e)) throw e;
      const why = e instanceof Error ? e.message : String(e);
      throw corrupt(what, `zstd data is corrupt (${why})`);
    }
    const produced = out.length - before;
    if (frame.contentSize >= 0 && produced !== frame.contentSize) {
      throw corrupt(what, `zstd frame decompresses to ${produced} bytes but declares ${frame.contentSize}`);
    }
  }
  return out.result();
}
