import { Inflate } from 'fflate';
import { RelightError } from '../../errors.ts';

/**
 * Zip reading for containers that arrive as untrusted bytes (a .sog). fflate's `unzipSync` allocates each entry
 * at the size its header declares and trusts that size, so the central directory is walked here, every declared
 * size is checked against caps before anything is allocated, and deflate streams are inflated in small steps
 * that stop as soon as they pass the declared size. Layout: PKWARE APPNOTE.TXT (4.3.6 overall, 4.3.7 local
 * header, 4.3.12 central directory, 4.3.14–4.3.16 zip64 and end records, 4.5.3 zip64 extra field).
 */

export interface ZipEntry {
  readonly name: string;
  /** 0 stored, 8 deflate; anything else is refused when the entry is read. */
  readonly method: number;
  readonly encrypted: boolean;
  readonly crc32: number;
  readonly compressedSize: number;
  /** The uncompressed size the central directory declares. */
  readonly size: number;
  /** Offset of the entry's local header. */
  readonly headerOffset: number;
}

export interface UnzipOptions {
  /** Names the container in messages ("SOG"). */
  readonly label: string;
  /** Largest uncompressed size one extracted entry may declare (and reach). */
  readonly maxEntryBytes: number;
  /** Largest sum of the declared uncompressed sizes of the extracted entries. */
  readonly maxTotalBytes: number;
  /** Which entries to extract (default: all). The others are validated as directory records only. */
  readonly include?: (name: string) => boolean;
}

const SIG_LOCAL = 0x04034b50;
const SIG_CENTRAL = 0x02014b50;
const SIG_END = 0x06054b50;
const SIG_ZIP64_END = 0x06064b50;
const SIG_ZIP64_LOCATOR = 0x07064b50;
const END_SIZE = 22;
/** The end record sits within its own size plus the longest comment from the end. */
const END_SEARCH = END_SIZE + 0xffff;
/** Deflate's largest expansion: a 258-byte copy per 2 bits at best (RFC 1951), so 1032 bytes out per byte in. */
const MAX_DEFLATE_RATIO = 1032;
/** Compressed bytes fed to the inflater per step, so that one step yields at most ~8 MB. */
const INFLATE_STEP = 8192;

function corrupt(label: string, what: string): RelightError {
  return new RelightError('archive-corrupt', `${label} zip: ${what}`);
}

function tooLarge(label: string, what: string): RelightError {
  return new RelightError('archive-too-large', `${label} zip: ${what}`);
}

const mb = (n: number): string => `${(n / (1024 * 1024)).toFixed(1)} MB`;

/** A name that would escape or alias the archive's root (absolute, drive, `..`, backslash, NUL) is refused. */
function unsafeName(name: string): boolean {
  if (name.length === 0 || name.includes('\0') || name.includes('\\')) return true;
  if (name.startsWith('/') || /^[A-Za-z]:/.test(name)) return true;
  return name.split('/').some((part) => part === '..' || part === '.');
}

let crcTable: Uint32Array | null = null;

/** CRC-32 (IEEE 802.3, reflected 0xEDB88320) as zip stores it. */
export function crc32(data: Uint8Array): number {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let crc = 0xffffffff;
  for (let i = 0; i < data.length; i++) crc = crcTable[(crc ^ data[i]!) & 0xff]! ^ (crc >>> 8);
  return (crc ^ 0xffffffff) >>> 0;
}

interface Directory {
  readonly offset: number;
  readonly size: number;
  readonly count: number;
}

function u64(view: DataView, at: number): number {
  const value = view.getBigUint64(at, true);
  return value > BigInt(Number.MAX_SAFE_INTEGER) ? Number.POSITIVE_INFINITY : Number(value);
}

function findDirectory(bytes: Uint8Array, view: DataView, label: string): Directory {
  if (bytes.length < END_SIZE) throw corrupt(label, `${bytes.length} bytes is too short to be a zip archive`);
  const stop = Math.max(0, bytes.length - END_SEARCH);
  let end = -1;
  for (let at = bytes.length - END_SIZE; at >= stop; at--) {
    if (view.getUint32(at, true) === SIG_END) {
      end = at;
      break;
    }
  }
  if (end < 0) throw corrupt(label, 'no end-of-central-directory record (not a zip archive, or truncated)');
  if (view.getUint16(end + 4, true) !== 0 || view.getUint16(end + 6, true) !== 0) {
    throw corrupt(label, 'multi-volume archives are not supported');
  }
  let count = view.getUint16(end + 10, true);
  let size = view.getUint32(end + 12, true);
  let offset = view.getUint32(end + 16, true);
  if (count === 0xffff || size === 0xffffffff || offset === 0xffffffff) {
    const locator = end - 20;
    if (locator < 0 || view.getUint32(locator, true) !== SIG_ZIP64_LOCATOR) {
      throw corrupt(label, 'the end record defers to a zip64 record that is not there');
    }
    const at = u64(view, locator + 8);
    if (at + 56 > locator || view.getUint32(at, true) !== SIG_ZIP64_END) {
      throw corrupt(label, 'the zip64 end-of-central-directory record is missing or misplaced');
    }
    count = u64(view, at + 32);
    size = u64(view, at + 40);
    offset = u64(view, at + 48);
  }
  if (offset + size > end) throw corrupt(label, 'the central directory lies outside the archive (truncated?)');
  // Each record is at least 46 bytes, so a count the directory cannot hold is refused before the walk.
  if (count * 46 > size) throw corrupt(label, `the central directory is too small for its ${count} entries`);
  return { offset, size, count };
}

/** The zip64 extra field carries, in order, whichever of the three 32-bit fields were maxed out. */
interface SizeFields {
  size: number;
  compressedSize: number;
  headerOffset: number;
}

function applyZip64(
  view: DataView,
  extraStart: number,
  extraEnd: number,
  fields: SizeFields,
  label: string,
  name: string,
): void {
  for (let at = extraStart; at + 4 <= extraEnd; ) {
    const id = view.getUint16(at, true);
    const length = view.getUint16(at + 2, true);
    const body = at + 4;
    if (body + length > extraEnd) break;
    if (id === 0x0001) {
      let p = body;
      const take = (): number => {
        if (p + 8 > body + length) throw corrupt(label, `entry ${name}'s zip64 field is too short`);
        const value = u64(view, p);
        p += 8;
        return value;
      };
      if (fields.size === 0xffffffff) fields.size = take();
      if (fields.compressedSize === 0xffffffff) fields.compressedSize = take();
      if (fields.headerOffset === 0xffffffff) fields.headerOffset = take();
      return;
    }
    at = body + length;
  }
  if (fields.size === 0xffffffff || fields.compressedSize === 0xffffffff || fields.headerOffset === 0xffffffff) {
    throw corrupt(label, `entry ${name} defers its sizes to a zip64 field that is not there`);
  }
}

/**
 * Lists a zip's entries from its central directory without inflating anything. Throws 'archive-corrupt' for a
 * damaged or truncated directory, unsafe or duplicate names.
 */
export function listZipEntries(bytes: Uint8Array, label: string): ZipEntry[] {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const dir = findDirectory(bytes, view, label);
  const decoder = new TextDecoder('utf-8', { fatal: false });
  const entries: ZipEntry[] = [];
  const names = new Set<string>();
  const dirEnd = dir.offset + dir.size;
  let at = dir.offset;
  for (let i = 0; i < dir.count; i++) {
    if (at + 46 > dirEnd || view.getUint32(at, true) !== SIG_CENTRAL) {
      throw corrupt(label, `central directory record ${i + 1} of ${dir.count} is damaged`);
    }
    const flags = view.getUint16(at + 8, true);
    const method = view.getUint16(at + 10, true);
    const crc = view.getUint32(at + 16, true);
    const nameLength = view.getUint16(at + 28, true);
    const extraLength = view.getUint16(at + 30, true);
    const commentLength = view.getUint16(at + 32, true);
    const next = at + 46 + nameLength + extraLength + commentLength;
    if (next > dirEnd) throw corrupt(label, `central directory record ${i + 1} runs past the directory`);
    const name = decoder.decode(bytes.subarray(at + 46, at + 46 + nameLength));
    if (unsafeName(name)) throw corrupt(label, `entry name ${JSON.stringify(name)} is not a plain relative path`);
    if (names.has(name)) throw corrupt(label, `entry ${name} appears twice`);
    names.add(name);
    const fields = {
      compressedSize: view.getUint32(at + 20, true),
      size: view.getUint32(at + 24, true),
      headerOffset: view.getUint32(at + 42, true),
    };
    applyZip64(view, at + 46 + nameLength, at + 46 + nameLength + extraLength, fields, label, name);
    entries.push({ name, method, encrypted: (flags & 0x0001) !== 0, crc32: crc, ...fields });
    at = next;
  }
  return entries;
}

/** Inflates `data` into exactly `size` bytes, stopping at the first step that would go past it. */
function inflateBounded(data: Uint8Array, size: number, label: string, name: string): Uint8Array {
  const out = new Uint8Array(size);
  let written = 0;
  const inflater = new Inflate((chunk) => {
    if (written + chunk.length > size) {
      throw corrupt(label, `entry ${name} inflates past the ${size} bytes it declares`);
    }
    out.set(chunk, written);
    written += chunk.length;
  });
  try {
    if (data.length === 0) inflater.push(data, true);
    for (let at = 0; at < data.length; at += INFLATE_STEP) {
      inflater.push(data.subarray(at, at + INFLATE_STEP), at + INFLATE_STEP >= data.length);
    }
  } catch (e) {
    if (e instanceof RelightError) throw e;
    throw corrupt(label, `entry ${name} is not a valid deflate stream (${e instanceof Error ? e.message : String(e)})`);
  }
  if (written !== size) throw corrupt(label, `entry ${name} inflates to ${written} bytes, not the ${size} it declares`);
  return out;
}

function readEntry(bytes: Uint8Array, view: DataView, entry: ZipEntry, dirOffset: number, label: string): Uint8Array {
  const { name } = entry;
  if (entry.encrypted) throw corrupt(label, `entry ${name} is encrypted`);
  if (entry.method !== 0 && entry.method !== 8) {
    throw corrupt(label, `entry ${name} uses compression method ${entry.method} (only stored and deflate are read)`);
  }
  const at = entry.headerOffset;
  if (at + 30 > dirOffset || view.getUint32(at, true) !== SIG_LOCAL) {
    throw corrupt(label, `entry ${name}'s local header is missing (truncated or damaged archive)`);
  }
  const nameLength = view.getUint16(at + 26, true);
  const extraLength = view.getUint16(at + 28, true);
  const start = at + 30 + nameLength + extraLength;
  const end = start + entry.compressedSize;
  if (end > dirOffset) throw corrupt(label, `entry ${name}'s data runs past the end of the archive (truncated?)`);
  const localName = new TextDecoder().decode(bytes.subarray(at + 30, at + 30 + nameLength));
  if (localName !== name) throw corrupt(label, `entry ${name}'s local header names ${JSON.stringify(localName)}`);
  const raw = bytes.subarray(start, end);
  let data: Uint8Array;
  if (entry.method === 0) {
    if (entry.compressedSize !== entry.size) {
      throw corrupt(label, `stored entry ${name} holds ${entry.compressedSize} bytes but declares ${entry.size}`);
    }
    data = raw;
  } else {
    // A declared size that no deflate stream of this length can reach is refused before it is allocated.
    if (entry.size > entry.compressedSize * MAX_DEFLATE_RATIO + 1024) {
      throw corrupt(
        label,
        `entry ${name} declares ${entry.size} bytes, more than ${entry.compressedSize} deflated bytes can make`,
      );
    }
    data = inflateBounded(raw, entry.size, label, name);
  }
  if (crc32(data) !== entry.crc32) throw corrupt(label, `entry ${name} fails its CRC-32 check`);
  return data;
}

/**
 * Extracts the included entries of a zip, by name. Before inflating anything, every included entry's declared
 * size is checked against `maxEntryBytes` and their sum against `maxTotalBytes` ('archive-too-large'); each
 * inflated size and CRC is then verified ('archive-corrupt', as are truncation, encryption, methods other than
 * stored/deflate, unsafe names). Stored entries are views into `bytes`.
 */
export function unzipBounded(bytes: Uint8Array, options: UnzipOptions): Map<string, Uint8Array> {
  const { label, maxEntryBytes, maxTotalBytes } = options;
  const include = options.include ?? ((): boolean => true);
  const entries = listZipEntries(bytes, label).filter((e) => include(e.name));
  let total = 0;
  for (const e of entries) {
    if (e.size > maxEntryBytes) {
      throw tooLarge(label, `entry ${e.name} declares ${mb(e.size)} uncompressed, over the ${mb(maxEntryBytes)} cap`);
    }
    total += e.size;
    if (total > maxTotalBytes) {
      throw tooLarge(label, `the entries to read declare ${mb(total)} uncompressed, over the ${mb(maxTotalBytes)} cap`);
    }
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const dirOffset = findDirectory(bytes, view, label).offset;
  const out = new Map<string, Uint8Array>();
  for (const e of entries) out.set(e.name, readEntry(bytes, view, e, dirOffset, label));
  return out;
}
