import type { Prng } from './prng.ts';

/**
 * Format-blind mutations of one file's bytes. `boundaries` are the offsets where the format's structure changes
 * (header end, chunk, row, zip-entry and scanline edges): truncations, runs, copies and swaps land on them most of
 * the time, since that is where readers decide how much to read next.
 */
export type ByteMutation = (rng: Prng, bytes: Uint8Array, boundaries: readonly number[]) => Uint8Array;

/** Integers that sit on the edges readers check: zero, sign bits, type maxima, and values just past them. */
const INTERESTING = [
  0, 1, 2, 3, 4, 7, 8, 15, 16, 31, 32, 63, 64, 127, 128, 255, 256, 1023, 1024, 4095, 4096, 32767, 32768, 65535, 65536,
  0x7fffff, 0xffffff, 0x1000000, 0x7fffffff, 0x80000000, 0xfffffffe, 0xffffffff,
];
/** float32 bit patterns: NaN, ±Inf, −0, the largest finite, a subnormal, and values outside every sane range. */
const FLOAT_VALUES = [
  Number.NaN,
  Infinity,
  -Infinity,
  -0,
  3.4028234663852886e38,
  1.4e-45,
  1e30,
  -1e30,
  1e-30,
  0,
  1,
  -1,
];

/** Where a mutation lands: on or just beside a boundary most of the time, else anywhere. */
export function offsetIn(rng: Prng, length: number, boundaries: readonly number[]): number {
  if (length === 0) return 0;
  if (boundaries.length > 0 && rng.chance(0.6)) {
    const at = rng.pick(boundaries) + (rng.chance(0.5) ? 0 : rng.between(-4, 4));
    return Math.min(length - 1, Math.max(0, at));
  }
  // The first kilobyte (headers, tables of contents) gets a fair share even in a large file.
  return rng.chance(0.3) ? rng.int(Math.min(length, 1024)) : rng.int(length);
}

const concat = (...parts: Uint8Array[]): Uint8Array => {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
};

/** A [start, end) range, from one boundary to a later one where there are two, else of a random length. */
function rangeIn(rng: Prng, bytes: Uint8Array, boundaries: readonly number[]): [number, number] {
  if (boundaries.length >= 2 && rng.chance(0.6)) {
    const a = rng.pick(boundaries),
      b = rng.pick(boundaries);
    const lo = Math.min(a, b),
      hi = Math.max(a, b);
    if (hi > lo && hi <= bytes.length) return [lo, Math.min(hi, lo + 65536)];
  }
  const start = offsetIn(rng, bytes.length, boundaries);
  return [start, Math.min(bytes.length, start + rng.geometric(12) ** 2)];
}

const flipBits: ByteMutation = (rng, bytes, boundaries) => {
  const out = bytes.slice();
  const n = rng.geometric(8);
  for (let i = 0; i < n && out.length > 0; i++) out[offsetIn(rng, out.length, boundaries)] ^= 1 << rng.int(8);
  return out;
};

const byteRun: ByteMutation = (rng, bytes, boundaries) => {
  const out = bytes.slice();
  const at = offsetIn(rng, out.length, boundaries);
  const end = Math.min(out.length, at + rng.geometric(10) ** 2);
  const mode = rng.int(3);
  const value = rng.pick([0x00, 0xff, 0x80, 0x7f, 0x20, 0x30]);
  for (let i = at; i < end; i++) out[i] = mode === 0 ? value : mode === 1 ? rng.int(256) : out[i] ^ 0xff;
  return out;
};

const interestingInteger: ByteMutation = (rng, bytes, boundaries) => {
  const out = bytes.slice();
  const width = rng.pick([1, 2, 4, 4, 4, 8]);
  const at = offsetIn(rng, out.length, boundaries);
  if (at + width > out.length) return out;
  const view = new DataView(out.buffer, out.byteOffset, out.length);
  const little = rng.chance(0.75);
  let value = rng.pick(INTERESTING);
  if (rng.chance(0.2)) value = (value + rng.pick([-1, 1])) >>> 0;
  if (width === 1) view.setUint8(at, value & 0xff);
  else if (width === 2) view.setUint16(at, value & 0xffff, little);
  else if (width === 4) view.setUint32(at, value >>> 0, little);
  else view.setBigUint64(at, rng.chance(0.5) ? BigInt(value) : BigInt(value) << 32n, little);
  return out;
};

const interestingFloat: ByteMutation = (rng, bytes, boundaries) => {
  const out = bytes.slice();
  const at = offsetIn(rng, out.length, boundaries) & ~3;
  if (at + 4 > out.length) return out;
  new DataView(out.buffer, out.byteOffset, out.length).setFloat32(at, rng.pick(FLOAT_VALUES), rng.chance(0.8));
  return out;
};

const truncate: ByteMutation = (rng, bytes, boundaries) => {
  if (bytes.length === 0) return bytes;
  const at = rng.chance(0.8) ? offsetIn(rng, bytes.length, boundaries) : rng.int(bytes.length);
  return bytes.slice(0, at);
};

const deleteRange: ByteMutation = (rng, bytes, boundaries) => {
  const [lo, hi] = rangeIn(rng, bytes, boundaries);
  return concat(bytes.subarray(0, lo), bytes.subarray(hi));
};

const insertBytes: ByteMutation = (rng, bytes, boundaries) => {
  const at = offsetIn(rng, bytes.length + 1, boundaries);
  const n = rng.geometric(10) ** 2;
  const filler = new Uint8Array(n);
  const mode = rng.int(3);
  for (let i = 0; i < n; i++) filler[i] = mode === 0 ? 0 : mode === 1 ? rng.int(256) : 0x20;
  return concat(bytes.subarray(0, at), filler, bytes.subarray(at));
};

/** A chunk copied: a duplicated record, row or scanline, inserted at another boundary. */
const duplicateRange: ByteMutation = (rng, bytes, boundaries) => {
  const [lo, hi] = rangeIn(rng, bytes, boundaries);
  const at = offsetIn(rng, bytes.length + 1, boundaries);
  return concat(bytes.subarray(0, at), bytes.slice(lo, hi), bytes.subarray(at));
};

/** Two chunks swapped: reordered records. */
const swapRanges: ByteMutation = (rng, bytes, boundaries) => {
  const [a0, a1] = rangeIn(rng, bytes, boundaries);
  const [b0, b1] = rangeIn(rng, bytes, boundaries);
  if (a1 > b0 && b1 > a0) return bytes.slice();
  const [x0, x1, y0, y1] = a0 < b0 ? [a0, a1, b0, b1] : [b0, b1, a0, a1];
  return concat(
    bytes.subarray(0, x0),
    bytes.subarray(y0, y1),
    bytes.subarray(x1, y0),
    bytes.subarray(x0, x1),
    bytes.subarray(y1),
  );
};

export const BYTE_MUTATIONS: readonly { readonly name: string; readonly apply: ByteMutation }[] = [
  { name: 'flip-bits', apply: flipBits },
  { name: 'byte-run', apply: byteRun },
  { name: 'interesting-integer', apply: interestingInteger },
  { name: 'interesting-float', apply: interestingFloat },
  { name: 'truncate', apply: truncate },
  { name: 'delete-range', apply: deleteRange },
  { name: 'insert-bytes', apply: insertBytes },
  { name: 'duplicate-range', apply: duplicateRange },
  { name: 'swap-ranges', apply: swapRanges },
];

/** A splice: the head of one file and the tail of another (two seeds of the same format). */
export function splice(rng: Prng, a: Uint8Array, b: Uint8Array, boundaries: readonly number[]): Uint8Array {
  const at = offsetIn(rng, a.length, boundaries);
  const from = rng.int(b.length + 1);
  return concat(a.subarray(0, at), b.subarray(from));
}

export { concat as concatBytes };
