import { isExr } from './exr-magic.ts';
import { unzlibSync } from 'fflate';
import { RelightError } from '../../errors.ts';
import { fromHalf } from '../../util/half.ts';
import type { HdrImage } from '../rgbe/rgbe-image.ts';

/**
 * OpenEXR reader for the files HDRI sites publish: single-part scanline images, NO_COMPRESSION, RLE, ZIPS or ZIP
 * (zlib through fflate), HALF or FLOAT R, G, B (A and other channels skipped; a lone Y is read as grey).
 * Layout and codecs per https://openexr.com/en/latest/OpenEXRFileLayout.html. No small, maintained decoder
 * without a renderer attached exists on npm (three's EXRLoader needs three), so this covers the common subset;
 * PIZ, PXR24, B44 and DWA, tiled, deep and multi-part files fail as `exr-unsupported` naming what they are.
 * Non-finite and negative samples come back as stored; `sanitizeRadiance` replaces them before any GPU upload.
 */

export const DEFAULT_MAX_EXR_PIXELS = 8192 * 8192;

export interface ExrDecodeOptions {
  /** Refuse pictures with more pixels than this (default 8192 × 8192). */
  readonly maxPixels?: number;
}

const COMPRESSIONS = ['NO_COMPRESSION', 'RLE', 'ZIPS', 'ZIP', 'PIZ', 'PXR24', 'B44', 'B44A', 'DWAA', 'DWAB', 'HTJ2K'];
/** Scanlines per chunk of the compressions read here. */
const LINES_PER_BLOCK: Readonly<Record<number, number>> = { 0: 1, 1: 1, 2: 1, 3: 16 };
const PIXEL_BYTES = [4, 2, 4];

interface ExrChannel {
  readonly name: string;
  readonly type: 0 | 1 | 2;
  readonly xSampling: number;
  readonly ySampling: number;
}

interface ExrHeader {
  readonly channels: readonly ExrChannel[];
  readonly compression: number;
  readonly xMin: number;
  readonly yMin: number;
  readonly width: number;
  readonly height: number;
  /** Offset of the chunk offset table. */
  readonly tableOffset: number;
}

const malformed = (what: string) => new RelightError('exr-malformed', `OpenEXR file ${what}`);
const truncated = (what: string) => new RelightError('exr-truncated', `OpenEXR file is truncated: ${what}`);

function cString(bytes: Uint8Array, at: number, limit: number, what: string): [string, number] {
  const end = Math.min(bytes.length, at + limit + 1);
  for (let i = at; i < end; i++) {
    if (bytes[i] === 0) return [String.fromCharCode(...bytes.subarray(at, i)), i + 1];
  }
  if (end === bytes.length) throw truncated(`the header ends inside ${what}`);
  throw malformed(`has ${what} longer than ${limit} characters`);
}

function readChannels(view: DataView, bytes: Uint8Array, at: number, end: number): ExrChannel[] {
  const channels: ExrChannel[] = [];
  while (at < end && bytes[at] !== 0) {
    const [name, next] = cString(bytes, at, 255, 'a channel name');
    if (next + 16 > end) throw malformed('has a channel list cut short');
    const type = view.getInt32(next, true);
    if (type < 0 || type > 2) throw malformed(`has channel "${name}" of unknown pixel type ${type}`);
    channels.push({
      name,
      type: type as 0 | 1 | 2,
      xSampling: view.getInt32(next + 8, true),
      ySampling: view.getInt32(next + 12, true),
    });
    at = next + 16;
  }
  return channels;
}

function readHeader(bytes: Uint8Array, maxPixels: number): ExrHeader {
  if (!isExr(bytes)) throw new RelightError('image-unknown', 'not an OpenEXR file (no magic number)');
  if (bytes.length < 8) throw truncated('no version field');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const version = bytes[4]!;
  const flags = view.getUint32(4, true) >>> 8;
  if (version !== 2) throw new RelightError('exr-unsupported', `OpenEXR version ${version} is not supported (only 2)`);
  if (flags & 0x02) throw new RelightError('exr-unsupported', 'tiled OpenEXR files are not supported (scanline only)');
  if (flags & 0x08) throw new RelightError('exr-unsupported', 'deep OpenEXR files are not supported');
  if (flags & 0x10) throw new RelightError('exr-unsupported', 'multi-part OpenEXR files are not supported');
  let at = 8;
  let channels: ExrChannel[] | null = null;
  let compression = -1;
  let box: [number, number, number, number] | null = null;
  for (;;) {
    if (at >= bytes.length) throw truncated('the header has no end');
    if (bytes[at] === 0) {
      at++;
      break;
    }
    const [name, afterName] = cString(bytes, at, 255, 'an attribute name');
    const [type, afterType] = cString(bytes, afterName, 255, 'an attribute type');
    if (afterType + 4 > bytes.length) throw truncated(`the header ends in attribute "${name}"`);
    const size = view.getInt32(afterType, true);
    const value = afterType + 4;
    if (size < 0) throw malformed(`has attribute "${name}" of negative size`);
    if (value + size > bytes.length) throw truncated(`the header ends in attribute "${name}"`);
    if (name === 'channels' && type === 'chlist') channels = readChannels(view, bytes, value, value + size);
    else if (name === 'compression' && type === 'compression' && size >= 1) compression = bytes[value]!;
    else if (name === 'dataWindow' && type === 'box2i' && size >= 16) {
      box = [0, 4, 8, 12].map((o) => view.getInt32(value + o, true)) as [number, number, number, number];
    } else if (name === 'tiles') {
      throw new RelightError('exr-unsupported', 'tiled OpenEXR files are not supported (scanline only)');
    }
    at = value + size;
  }
  if (!channels || channels.length === 0) throw malformed('has no channel list');
  if (compression < 0) throw malformed('has no compression attribute');
  if (!box) throw malformed('has no data window');
  if (!(compression in LINES_PER_BLOCK)) {
    const name = COMPRESSIONS[compression] ?? `#${compression}`;
    throw new RelightError(
      'exr-unsupported',
      `OpenEXR compression ${name} is not supported (NO_COMPRESSION, RLE, ZIPS and ZIP are); re-save the file with ZIP`,
    );
  }
  for (const c of channels) {
    if (c.xSampling !== 1 || c.ySampling !== 1) {
      throw new RelightError(
        'exr-unsupported',
        `OpenEXR channel "${c.name}" is subsampled; only full-resolution channels are supported`,
      );
    }
  }
  const width = box[2] - box[0] + 1;
  const height = box[3] - box[1] + 1;
  if (!(width >= 1 && height >= 1)) throw malformed(`has an empty data window (${width} × ${height})`);
  if (width > maxPixels || height > maxPixels || width * height > maxPixels) {
    throw new RelightError(
      'exr-too-large',
      `OpenEXR picture is ${width} × ${height} pixels; the limit is ${maxPixels} pixels`,
    );
  }
  // The samples the window needs, against the most its bytes can hold: stored as they are, by RLE (128 copies of
  // a byte in 2) or by zlib (1032 bytes a byte). More is a header edited to make the reader allocate a picture the
  // file cannot fill: refused before the allocation.
  const sampleBytes = width * height * channels.reduce((n, c) => n + (c.type === 1 ? 2 : 4), 0);
  const most = bytes.length * (compression === 0 ? 1 : compression === 1 ? 64 : 1032);
  if (sampleBytes > most) {
    throw truncated(
      `its ${width} × ${height} window of ${channels.length} channels needs ${sampleBytes} bytes of samples, more than its ${bytes.length} bytes can hold as ${COMPRESSIONS[compression]}`,
    );
  }
  return { channels, compression, xMin: box[0], yMin: box[1], width, height, tableOffset: at };
}

/** OpenEXR's RLE: a signed count byte, then count + 1 copies of one byte (count ≥ 0) or −count literal bytes. */
function rleDecode(src: Uint8Array, out: Uint8Array): number {
  let i = 0,
    o = 0;
  while (i < src.length) {
    const count = (src[i]! << 24) >> 24;
    if (count < 0) {
      const n = -count;
      if (i + 1 + n > src.length || o + n > out.length) return -1;
      out.set(src.subarray(i + 1, i + 1 + n), o);
      o += n;
      i += 1 + n;
    } else {
      const n = count + 1;
      if (i + 1 >= src.length || o + n > out.length) return -1;
      out.fill(src[i + 1]!, o, o + n);
      o += n;
      i += 2;
    }
  }
  return o;
}

/** Undoes the byte predictor and the split of even and odd bytes that RLE and ZIP apply before compressing. */
function unpredict(t: Uint8Array): Uint8Array {
  for (let i = 1; i < t.length; i++) t[i] = (t[i - 1]! + t[i]! - 128) & 0xff;
  const out = new Uint8Array(t.length);
  const half = (t.length + 1) >> 1;
  for (let k = 0, s = 0; s < t.length; k++) {
    out[s++] = t[k]!;
    if (s < t.length) out[s++] = t[half + k]!;
  }
  return out;
}

function decompress(header: ExrHeader, data: Uint8Array, expected: number, y: number): Uint8Array {
  // Any compressed chunk that would not have been smaller is stored as it is.
  if (header.compression === 0 || data.length === expected) {
    if (data.length !== expected)
      throw malformed(`has an uncompressed chunk at line ${y} of ${data.length} bytes, not ${expected}`);
    return data;
  }
  const tmp = new Uint8Array(expected);
  let n: number;
  if (header.compression === 1) n = rleDecode(data, tmp);
  else {
    try {
      n = unzlibSync(data, { out: tmp }).length;
    } catch (e) {
      throw malformed(`has a corrupt ZIP chunk at line ${y} (${e instanceof Error ? e.message : String(e)})`);
    }
  }
  if (n !== expected) throw malformed(`has a chunk at line ${y} that decompresses to the wrong size`);
  return unpredict(tmp);
}

let halfTable: Float32Array | null = null;
function halves(): Float32Array {
  if (halfTable) return halfTable;
  halfTable = new Float32Array(65536);
  for (let i = 0; i < 65536; i++) halfTable[i] = fromHalf(i);
  return halfTable;
}

/** Decodes a whole OpenEXR file held in memory to linear RGB (top row first). */
export function decodeExr(bytes: Uint8Array, options: ExrDecodeOptions = {}): HdrImage {
  const header = readHeader(bytes, options.maxPixels ?? DEFAULT_MAX_EXR_PIXELS);
  const { width, height, channels } = header;
  const byName = (n: string) => channels.findIndex((c) => c.name === n);
  let rgb = ['R', 'G', 'B'].map(byName);
  if (rgb.some((i) => i < 0)) {
    const y = byName('Y');
    if (y < 0) {
      throw new RelightError(
        'exr-unsupported',
        `OpenEXR file has no R, G, B (or Y) channels; it has ${channels.map((c) => c.name).join(', ')}`,
      );
    }
    rgb = [y, y, y];
  }
  for (const i of rgb) {
    if (channels[i]!.type === 0)
      throw new RelightError(
        'exr-unsupported',
        `OpenEXR channel "${channels[i]!.name}" is UINT; only HALF and FLOAT colour is supported`,
      );
  }
  // Where each channel's samples start within one scanline of a chunk.
  const starts: number[] = [];
  let lineBytes = 0;
  for (const c of channels) {
    starts.push(lineBytes);
    lineBytes += width * PIXEL_BYTES[c.type]!;
  }
  const linesPerBlock = LINES_PER_BLOCK[header.compression]!;
  const chunks = Math.ceil(height / linesPerBlock);
  const tableEnd = header.tableOffset + chunks * 8;
  if (tableEnd > bytes.length)
    throw truncated(`its ${chunks} chunk offsets need ${tableEnd} bytes, the file has ${bytes.length}`);
  // Every chunk holds at least its 8-byte prefix and one byte: a file too short for that is refused before allocating.
  if (tableEnd + chunks * 9 > bytes.length) throw truncated(`${chunks} chunks cannot fit in ${bytes.length} bytes`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const out = new Float32Array(width * height * 3);
  const seen = new Uint8Array(chunks);
  const table = halves();
  for (let c = 0; c < chunks; c++) {
    const offset = Number(view.getBigUint64(header.tableOffset + c * 8, true));
    if (offset < tableEnd || offset + 8 > bytes.length)
      throw truncated(`chunk ${c} lies outside the file (offset ${offset})`);
    const y = view.getInt32(offset, true);
    const size = view.getInt32(offset + 4, true);
    const row = y - header.yMin;
    if (row < 0 || row >= height || row % linesPerBlock !== 0)
      throw malformed(`has a chunk for line ${y}, outside its data window`);
    const block = row / linesPerBlock;
    if (seen[block]) throw malformed(`has two chunks for line ${y}`);
    seen[block] = 1;
    if (size < 0 || offset + 8 + size > bytes.length)
      throw truncated(`chunk for line ${y} runs past the end of the file`);
    const lines = Math.min(linesPerBlock, height - row);
    const data = decompress(header, bytes.subarray(offset + 8, offset + 8 + size), lines * lineBytes, y);
    const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
    for (let l = 0; l < lines; l++) {
      const base = (row + l) * width * 3;
      for (let ch = 0; ch < 3; ch++) {
        const channel = channels[rgb[ch]!]!;
        const start = l * lineBytes + starts[rgb[ch]!]!;
        if (channel.type === 1) {
          for (let x = 0; x < width; x++) out[base + x * 3 + ch] = table[dv.getUint16(start + 2 * x, true)]!;
        } else {
          for (let x = 0; x < width; x++) out[base + x * 3 + ch] = dv.getFloat32(start + 4 * x, true);
        }
      }
    }
  }
  return { width, height, data: out };
}

export { isExr };
