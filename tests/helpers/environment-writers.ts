// Writers for environment test files, re-deriving each format from its published layout (not from src/):
// OpenEXR scanline files (https://openexr.com/en/latest/OpenEXRFileLayout.html) and UltraHDR / Adobe gain-map
// JPEGs (an SDR JPEG with an MPF index and a second JPEG holding the gain map, hdrgm:* in XMP).
import { zlibSync } from 'fflate';
import { encode as encodeJpeg } from 'jpeg-js';
import { toHalf } from '../../src/util/half.ts';

export type ExrCompression = 'none' | 'rle' | 'zips' | 'zip' | 'piz';
const COMPRESSION_CODE: Record<ExrCompression, number> = { none: 0, rle: 1, zips: 2, zip: 3, piz: 4 };
const LINES: Record<ExrCompression, number> = { none: 1, rle: 1, zips: 1, zip: 16, piz: 32 };

export interface ExrChannelData {
  readonly name: string;
  readonly type: 'half' | 'float';
  /** width · height samples, top row first. */
  readonly values: ArrayLike<number>;
}

class ByteWriter {
  private bytes: number[] = [];
  u8(v: number) {
    this.bytes.push(v & 0xff);
  }
  i32(v: number) {
    for (let i = 0; i < 4; i++) this.u8(v >> (8 * i));
  }
  u64(v: number) {
    this.i32(v % 2 ** 32);
    this.i32(Math.floor(v / 2 ** 32));
  }
  str(s: string) {
    for (const c of s) this.u8(c.charCodeAt(0));
    this.u8(0);
  }
  raw(b: ArrayLike<number>) {
    for (let i = 0; i < b.length; i++) this.u8(b[i]!);
  }
  get length() {
    return this.bytes.length;
  }
  done(): Uint8Array {
    return new Uint8Array(this.bytes);
  }
}

/** Byte predictor and even/odd split, as OpenEXR applies before RLE and zlib. */
function predict(raw: Uint8Array): Uint8Array {
  const split = new Uint8Array(raw.length);
  const half = (raw.length + 1) >> 1;
  for (let i = 0; i < raw.length; i++) split[i % 2 === 0 ? i / 2 : half + (i - 1) / 2] = raw[i]!;
  const out = new Uint8Array(raw.length);
  out[0] = split[0]!;
  for (let i = 1; i < raw.length; i++) out[i] = (split[i]! - split[i - 1]! + 128 + 256) & 0xff;
  return out;
}

function rle(b: Uint8Array): Uint8Array {
  const out: number[] = [];
  let i = 0;
  while (i < b.length) {
    let run = 1;
    while (i + run < b.length && b[i + run] === b[i] && run < 128) run++;
    if (run >= 3) {
      out.push(run - 1, b[i]!);
      i += run;
    } else {
      let n = 0;
      while (
        i + n < b.length &&
        n < 127 &&
        !(i + n + 2 < b.length && b[i + n] === b[i + n + 1] && b[i + n] === b[i + n + 2])
      )
        n++;
      out.push(-n & 0xff, ...b.subarray(i, i + n));
      i += n;
    }
  }
  return new Uint8Array(out);
}

/** A single-part scanline OpenEXR file. Channels are written in name order, as the format requires. */
export function writeExr(
  width: number,
  height: number,
  channels: readonly ExrChannelData[],
  compression: ExrCompression = 'zip',
  extraAttributes: readonly { name: string; type: string; value: Uint8Array }[] = [],
): Uint8Array {
  const sorted = [...channels].sort((a, b) => (a.name < b.name ? -1 : 1));
  const w = new ByteWriter();
  w.raw([0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0]);
  const attr = (name: string, type: string, value: Uint8Array) => {
    w.str(name);
    w.str(type);
    w.i32(value.length);
    w.raw(value);
  };
  const chl = new ByteWriter();
  for (const c of sorted) {
    chl.str(c.name);
    chl.i32(c.type === 'half' ? 1 : 2);
    chl.raw([0, 0, 0, 0]);
    chl.i32(1);
    chl.i32(1);
  }
  chl.u8(0);
  attr('channels', 'chlist', chl.done());
  attr('compression', 'compression', new Uint8Array([COMPRESSION_CODE[compression]]));
  const box = new ByteWriter();
  for (const v of [0, 0, width - 1, height - 1]) box.i32(v);
  attr('dataWindow', 'box2i', box.done());
  attr('displayWindow', 'box2i', box.done());
  attr('lineOrder', 'lineOrder', new Uint8Array([0]));
  attr('pixelAspectRatio', 'float', new Uint8Array(new Float32Array([1]).buffer));
  for (const a of extraAttributes) attr(a.name, a.type, a.value);
  w.u8(0);
  const lines = LINES[compression];
  const chunks: Uint8Array[] = [];
  for (let y0 = 0; y0 < height; y0 += lines) {
    const n = Math.min(lines, height - y0);
    const raw = new ByteWriter();
    for (let y = y0; y < y0 + n; y++) {
      for (const c of sorted) {
        for (let x = 0; x < width; x++) {
          const v = c.values[y * width + x]!;
          if (c.type === 'half') {
            const h = toHalf(v);
            raw.u8(h);
            raw.u8(h >> 8);
          } else raw.raw(new Uint8Array(new Float32Array([v]).buffer));
        }
      }
    }
    let data = raw.done();
    if (compression === 'rle' || compression === 'zip' || compression === 'zips') {
      const packed = compression === 'rle' ? rle(predict(data)) : zlibSync(predict(data));
      if (packed.length < data.length) data = packed;
    }
    const chunk = new ByteWriter();
    chunk.i32(y0);
    chunk.i32(data.length);
    chunk.raw(data);
    chunks.push(chunk.done());
  }
  let offset = w.length + chunks.length * 8;
  for (const c of chunks) {
    w.u64(offset);
    offset += c.length;
  }
  for (const c of chunks) w.raw(c);
  return w.done();
}

/** sRGB OETF (the inverse of the EOTF), written out again here: linear → code value in [0, 1]. */
export function srgbEncode(v: number): number {
  const c = Math.min(Math.max(v, 0), 1);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055;
}

/** sRGB EOTF: code value in [0, 1] → linear. */
export function srgbDecode(c: number): number {
  return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
}

export interface GainMapParams {
  readonly gainMapMin: number;
  readonly gainMapMax: number;
  readonly gamma: number;
  readonly offsetSdr: number;
  readonly offsetHdr: number;
  readonly hdrCapacityMin: number;
  readonly hdrCapacityMax: number;
}

function segment(marker: number, payload: Uint8Array): Uint8Array {
  const out = new Uint8Array(4 + payload.length);
  out[0] = 0xff;
  out[1] = marker;
  out[2] = (payload.length + 2) >> 8;
  out[3] = (payload.length + 2) & 0xff;
  out.set(payload, 4);
  return out;
}

const text = (s: string) => new TextEncoder().encode(s);

function xmpSegment(body: string): Uint8Array {
  const packet = `<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"><rdf:Description xmlns:hdrgm="http://ns.adobe.com/hdr-gain-map/1.0/" ${body}/></rdf:RDF></x:xmpmeta>`;
  return segment(0xe1, new Uint8Array([...text('http://ns.adobe.com/xap/1.0/\0'), ...text(packet)]));
}

/** Puts segments right after a JPEG's SOI. */
function insertAfterSoi(jpeg: Uint8Array, ...segments: Uint8Array[]): Uint8Array {
  const extra = segments.reduce((n, s) => n + s.length, 0);
  const out = new Uint8Array(jpeg.length + extra);
  out.set(jpeg.subarray(0, 2));
  let at = 2;
  for (const s of segments) {
    out.set(s, at);
    at += s.length;
  }
  out.set(jpeg.subarray(2), at);
  return out;
}

/** An MPF APP2 payload listing two images: the primary (offset 0) and one more at `secondOffset` from its TIFF header. */
function mpfSegment(primarySize: number, secondSize: number, secondOffset: number): Uint8Array {
  const b = new ByteWriter();
  b.raw(text('MPF\0'));
  b.raw(text('II*\0'));
  b.i32(8); // first IFD right after the TIFF header
  const entries = 3;
  b.raw([entries, 0]);
  const entryData = 8 + 2 + entries * 12 + 4;
  b.raw([0x00, 0xb0, 7, 0]);
  b.i32(4);
  b.raw(text('0100'));
  b.raw([0x01, 0xb0, 4, 0]);
  b.i32(1);
  b.i32(2);
  b.raw([0x02, 0xb0, 7, 0]);
  b.i32(32);
  b.i32(entryData);
  b.i32(0); // no next IFD
  b.i32(0x030000);
  b.i32(primarySize);
  b.i32(0);
  b.i32(0);
  b.i32(0);
  b.i32(secondSize);
  b.i32(secondOffset);
  b.i32(0);
  return segment(0xe2, b.done());
}

/**
 * A gain-map JPEG for linear HDR values (RGB float, width·height·3): the SDR base is the HDR clipped to [0, 1]
 * through the sRGB OETF, the gain map the per-channel log2 ratio (HDR + OffsetHDR)/(SDR + OffsetSDR) normalised
 * into [GainMapMin, GainMapMax] and raised to Gamma — the inverse of the spec's decode math. Quality 100.
 */
export function writeGainMapJpeg(hdr: Float32Array, width: number, height: number, p: GainMapParams): Uint8Array {
  const base = new Uint8Array(width * height * 4);
  const gain = new Uint8Array(width * height * 4);
  for (let i = 0; i < width * height; i++) {
    for (let c = 0; c < 3; c++) {
      const v = Math.max(hdr[i * 3 + c]!, 0);
      const code = Math.round(srgbEncode(v) * 255);
      base[i * 4 + c] = code;
      // The ratio against the SDR value as it will decode (its 8-bit code), so only the gain map's step remains.
      const sdr = srgbDecode(code / 255);
      const log = Math.log2((v + p.offsetHdr) / (sdr + p.offsetSdr));
      const recovery = Math.min(Math.max((log - p.gainMapMin) / (p.gainMapMax - p.gainMapMin), 0), 1);
      gain[i * 4 + c] = Math.round(recovery ** p.gamma * 255);
    }
    base[i * 4 + 3] = gain[i * 4 + 3] = 255;
  }
  const baseJpeg = new Uint8Array(encodeJpeg({ width, height, data: base }, 100).data);
  const gainBody = new Uint8Array(encodeJpeg({ width, height, data: gain }, 100).data);
  const gainJpeg = insertAfterSoi(
    gainBody,
    xmpSegment(
      `hdrgm:Version="1.0" hdrgm:GainMapMin="${p.gainMapMin}" hdrgm:GainMapMax="${p.gainMapMax}" hdrgm:Gamma="${p.gamma}" hdrgm:OffsetSDR="${p.offsetSdr}" hdrgm:OffsetHDR="${p.offsetHdr}" hdrgm:HDRCapacityMin="${p.hdrCapacityMin}" hdrgm:HDRCapacityMax="${p.hdrCapacityMax}" hdrgm:BaseRenditionIsHDR="False"`,
    ),
  );
  const primaryXmp = xmpSegment('hdrgm:Version="1.0"');
  const mpfLength = mpfSegment(0, 0, 0).length;
  const primarySize = baseJpeg.length + primaryXmp.length + mpfLength;
  // The MPF TIFF header sits after SOI, the XMP segment, the APP2 marker + length and "MPF\0".
  const tiffAt = 2 + primaryXmp.length + 4 + 4;
  const primary = insertAfterSoi(baseJpeg, primaryXmp, mpfSegment(primarySize, gainJpeg.length, primarySize - tiffAt));
  const out = new Uint8Array(primary.length + gainJpeg.length);
  out.set(primary);
  out.set(gainJpeg, primary.length);
  return out;
}

/** A WebP of RGBA8 pixels through libwebp (@jsquash/webp's encoder, its wasm compiled from node_modules). */
export async function writeWebp(
  width: number,
  height: number,
  rgba: Uint8Array,
  lossless: boolean,
): Promise<Uint8Array> {
  const { createRequire } = await import('node:module');
  const { readFile } = await import('node:fs/promises');
  const { default: encode, init } = await import('@jsquash/webp/encode.js');
  const path = createRequire(import.meta.url).resolve('@jsquash/webp/codec/enc/webp_enc.wasm');
  await (init as unknown as (m: WebAssembly.Module) => Promise<void>)(await WebAssembly.compile(await readFile(path)));
  const image = { width, height, data: new Uint8ClampedArray(rgba), colorSpace: 'srgb' } as ImageData;
  return new Uint8Array(await encode(image, lossless ? { lossless: 1, exact: 1 } : { quality: 100 }));
}
