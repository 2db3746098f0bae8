import { crc32 } from 'node:zlib';
import { deflateSync, gunzipSync, gzipSync, unzipSync, unzlibSync, zlibSync } from 'fflate';
import { concatBytes } from './mutate-bytes.ts';

/**
 * Unpack and re-pack the containers the fuzzer edits inside (glb chunks, zip entries, gzip members, PLY headers),
 * written here from the published layouts, not from src/, so that a reader's bug is not mirrored in the fuzzer.
 */

const latin1 = new TextDecoder('latin1');
const encoder = new TextEncoder();
export const text = (s: string): Uint8Array => encoder.encode(s);

// ------------------------------------------------------------------------------------------------ PLY

/** The header text (through end_header and its line end) and where the body starts, or null. */
export function splitPly(bytes: Uint8Array): { header: string; body: Uint8Array } | null {
  const head = latin1.decode(bytes.subarray(0, 16384));
  const m = /end_header\r?\n/.exec(head);
  if (!m) return null;
  const end = m.index + m[0].length;
  return { header: head.slice(0, end), body: bytes.subarray(end) };
}

const PLY_SIZES: Record<string, number> = {
  char: 1,
  uchar: 1,
  int8: 1,
  uint8: 1,
  short: 2,
  ushort: 2,
  int16: 2,
  uint16: 2,
  int: 4,
  uint: 4,
  int32: 4,
  uint32: 4,
  float: 4,
  float32: 4,
  double: 8,
  float64: 8,
};

/** Offsets where a binary PLY's rows begin (the first rows of each element, then each element's end). */
export function plyBoundaries(bytes: Uint8Array): number[] {
  const split = splitPly(bytes);
  if (!split) return [];
  const at = bytes.length - split.body.length;
  const out = [at];
  if (/format ascii/.test(split.header)) {
    // Line starts of the first rows and the last ones.
    for (let i = at, lines = 0; i < bytes.length && lines < 48; i++) if (bytes[i] === 0x0a) out.push(i + 1), lines++;
    for (let i = bytes.length - 2, lines = 0; i > at && lines < 8; i--) if (bytes[i] === 0x0a) out.push(i + 1), lines++;
    return out;
  }
  let offset = at;
  for (const block of split.header.split(/\r?\nelement /).slice(1)) {
    const [first, ...props] = block.split(/\r?\n/);
    const count = Number(first.trim().split(/\s+/)[1]);
    let stride = 0;
    for (const p of props) {
      const parts = p.trim().split(/\s+/);
      if (parts[0] !== 'property') continue;
      if (parts[1] === 'list') return out; // variable rows: only the header end is known
      stride += PLY_SIZES[parts[1]] ?? 0;
    }
    for (let r = 1; r <= Math.min(count, 16); r++) out.push(offset + r * stride);
    offset += count * stride;
    out.push(offset - stride, offset);
  }
  return out;
}

// ------------------------------------------------------------------------------------------------ glb

export interface Glb {
  json: unknown;
  bin: Uint8Array | null;
}

export function parseGlb(bytes: Uint8Array): Glb | null {
  if (bytes.length < 20) return null;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.length);
  const jsonLength = view.getUint32(12, true);
  if (20 + jsonLength > bytes.length) return null;
  let json: unknown;
  try {
    json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  } catch {
    return null;
  }
  const at = 20 + jsonLength;
  const bin = at + 8 <= bytes.length ? bytes.subarray(at + 8, at + 8 + view.getUint32(at, true)) : null;
  return { json, bin };
}

/** A glb of the JSON and BIN chunks (4-byte aligned, JSON padded with spaces, BIN with zeros). */
export function writeGlb(json: unknown, bin: Uint8Array | null, extraChunks: Uint8Array[] = []): Uint8Array {
  const pad = (b: Uint8Array, fill: number) => {
    const out = new Uint8Array((b.length + 3) & ~3).fill(fill);
    out.set(b);
    return out;
  };
  const chunk = (type: number, data: Uint8Array) => {
    const head = new Uint8Array(8);
    new DataView(head.buffer).setUint32(0, data.length, true);
    new DataView(head.buffer).setUint32(4, type, true);
    return concatBytes(head, data);
  };
  const parts = [chunk(0x4e4f534a, pad(text(JSON.stringify(json)), 0x20))];
  if (bin) parts.push(chunk(0x004e4942, pad(bin, 0)));
  parts.push(...extraChunks);
  const body = concatBytes(...parts);
  const head = new Uint8Array(12);
  const v = new DataView(head.buffer);
  v.setUint32(0, 0x46546c67, true);
  v.setUint32(4, 2, true);
  v.setUint32(8, 12 + body.length, true);
  return concatBytes(head, body);
}

/** The glb's chunk edges, and each buffer view's start and end inside BIN. */
export function glbBoundaries(bytes: Uint8Array): number[] {
  const out = [0, 4, 8, 12, 16, 20];
  if (bytes.length < 20) return out;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.length);
  const jsonEnd = 20 + view.getUint32(12, true);
  out.push(jsonEnd, jsonEnd + 4, jsonEnd + 8);
  const glb = parseGlb(bytes);
  const views = (glb?.json as { bufferViews?: { byteOffset?: number; byteLength?: number }[] } | undefined)
    ?.bufferViews;
  for (const v of Array.isArray(views) ? views.slice(0, 64) : []) {
    const start = jsonEnd + 8 + (Number(v?.byteOffset) || 0);
    out.push(start, start + (Number(v?.byteLength) || 0));
  }
  return out.filter((o) => o <= bytes.length);
}

// ------------------------------------------------------------------------------------------------ zip

export interface ZipEntrySpec {
  name: string;
  data: Uint8Array;
  /** Deflate it (method 8), else store it (method 0). */
  deflate?: boolean;
  /** Raw compressed bytes to store instead of compressing `data` (a bomb); sizes below then describe them. */
  raw?: { bytes: Uint8Array; uncompressedSize: number; crc?: number };
  /** Lies in the local and central headers. */
  claimUncompressed?: number;
  claimCompressed?: number;
}

/** A zip (PKWARE APPNOTE 4.3) of the entries as given: duplicates, lies and all. */
export function writeZip(entries: readonly ZipEntrySpec[]): Uint8Array {
  const locals: Uint8Array[] = [];
  const centrals: Uint8Array[] = [];
  let offset = 0;
  for (const e of entries) {
    const name = text(e.name);
    const compressed = e.raw ? e.raw.bytes : e.deflate ? deflateSync(e.data, { level: 6 }) : e.data;
    const crc = e.raw ? (e.raw.crc ?? 0) : crc32(e.data);
    const usize = e.claimUncompressed ?? (e.raw ? e.raw.uncompressedSize : e.data.length);
    const csize = e.claimCompressed ?? compressed.length;
    const method = e.raw || e.deflate ? 8 : 0;
    const local = new Uint8Array(30 + name.length);
    const l = new DataView(local.buffer);
    l.setUint32(0, 0x04034b50, true);
    l.setUint16(4, 20, true);
    l.setUint16(8, method, true);
    l.setUint32(14, crc >>> 0, true);
    l.setUint32(18, csize >>> 0, true);
    l.setUint32(22, usize >>> 0, true);
    l.setUint16(26, name.length, true);
    local.set(name, 30);
    const central = new Uint8Array(46 + name.length);
    const c = new DataView(central.buffer);
    c.setUint32(0, 0x02014b50, true);
    c.setUint16(4, 20, true);
    c.setUint16(6, 20, true);
    c.setUint16(10, method, true);
    c.setUint32(16, crc >>> 0, true);
    c.setUint32(20, csize >>> 0, true);
    c.setUint32(24, usize >>> 0, true);
    c.setUint16(28, name.length, true);
    c.setUint32(42, offset, true);
    central.set(name, 46);
    locals.push(local, compressed);
    centrals.push(central);
    offset += local.length + compressed.length;
  }
  const dir = concatBytes(...centrals);
  const end = new Uint8Array(22);
  const v = new DataView(end.buffer);
  v.setUint32(0, 0x06054b50, true);
  v.setUint16(8, entries.length, true);
  v.setUint16(10, entries.length, true);
  v.setUint32(12, dir.length, true);
  v.setUint32(16, offset, true);
  return concatBytes(...locals, dir, end);
}

export function readZip(bytes: Uint8Array): Map<string, Uint8Array> | null {
  try {
    return new Map(Object.entries(unzipSync(bytes)));
  } catch {
    return null;
  }
}

/** Local headers, entry data starts and the central directory's records and end. */
export function zipBoundaries(bytes: Uint8Array): number[] {
  const out: number[] = [];
  for (let i = 0; i + 4 <= bytes.length; i++) {
    if (bytes[i] !== 0x50 || bytes[i + 1] !== 0x4b) continue;
    const sig = bytes[i + 2] | (bytes[i + 3] << 8);
    if (sig === 0x0403) {
      const nameLength = bytes[i + 26] | (bytes[i + 27] << 8);
      const extra = bytes[i + 28] | (bytes[i + 29] << 8);
      out.push(i, i + 14, i + 18, i + 22, i + 30 + nameLength + extra);
    } else if (sig === 0x0201) out.push(i, i + 20, i + 24, i + 42);
    else if (sig === 0x0605) out.push(i, i + 10, i + 12, i + 16);
  }
  return out;
}

// ------------------------------------------------------------------------------------------------ gzip, zlib

export const gunzip = (bytes: Uint8Array): Uint8Array | null => {
  try {
    return gunzipSync(bytes);
  } catch {
    return null;
  }
};
export const gzip = (bytes: Uint8Array): Uint8Array => gzipSync(bytes, { level: 1, mtime: 0 });
export const unzlib = (bytes: Uint8Array): Uint8Array | null => {
  try {
    return unzlibSync(bytes);
  } catch {
    return null;
  }
};
export const zlib = (bytes: Uint8Array): Uint8Array => zlibSync(bytes, { level: 1 });

// ------------------------------------------------------------------------------------------------ PNG, JPEG

/** PNG chunk edges: each chunk's length, type, data and CRC. */
export function pngBoundaries(bytes: Uint8Array): number[] {
  const out = [8];
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.length);
  for (let at = 8; at + 8 <= bytes.length && out.length < 256; ) {
    const length = view.getUint32(at);
    out.push(at + 4, at + 8, at + 8 + length, at + 12 + length);
    at += 12 + length;
  }
  return out.filter((o) => o <= bytes.length);
}

/** Recomputes every PNG chunk's CRC, so an edited field reaches the decoder instead of failing its checksum. */
export function fixPngCrcs(bytes: Uint8Array): Uint8Array {
  const out = bytes.slice();
  const view = new DataView(out.buffer);
  for (let at = 8; at + 12 <= out.length; ) {
    const length = view.getUint32(at);
    if (at + 12 + length > out.length) break;
    view.setUint32(at + 8 + length, crc32(out.subarray(at + 4, at + 8 + length)));
    at += 12 + length;
  }
  return out;
}

/** JPEG marker segments before the scan, in the first image and in each later one (a gain map's). */
export function jpegBoundaries(bytes: Uint8Array): number[] {
  const out: number[] = [];
  for (let i = 0; i + 3 < bytes.length && out.length < 512; i++)
    if (bytes[i] === 0xff && bytes[i + 1] === 0xd8 && bytes[i + 2] === 0xff) out.push(i, ...jpegSegments(bytes, i + 2));
  return out.filter((o) => o <= bytes.length);
}

function jpegSegments(bytes: Uint8Array, start: number): number[] {
  const out = [start];
  for (let at = start; at + 4 <= bytes.length && out.length < 96; ) {
    if (bytes[at] !== 0xff) break;
    const marker = bytes[at + 1];
    const length = (bytes[at + 2] << 8) | bytes[at + 3];
    out.push(at + 2, at + 4, at + 2 + length);
    if (marker === 0xda) break;
    at += 2 + length;
  }
  return out;
}
