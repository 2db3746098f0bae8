import type { DepthBounds } from './depth-bounds.ts';
import type { DepthSortResult } from './depth-sort-result.ts';
import { DEPTH_SORT_WASM_BASE64 } from './wasm/depth-sort-wasm.ts';
import { exclusivePrefixSum } from './radix-sort.ts';

/** The exports of src/loader/wasm/depth-sort.wat (pointers are byte offsets into `memory`). */
interface DepthSortExports {
  readonly memory: WebAssembly.Memory;
  keys(
    xs: number,
    nPad: number,
    keys: number,
    lo: number,
    hi: number,
    hiCopy: number,
    a: number,
    b: number,
    c: number,
    nearRel: number,
    dMinRel: number,
    scale: number,
    top: number,
    loBits: number,
  ): number;
  scatterByKey(keys: number, n: number, offsets: number, out: number): void;
  scatterLow(keys: number, n: number, offsets: number, words: number, loBits: number, idxBits: number): void;
  scatterHigh(words: number, n: number, offsets: number, out: number, idxBits: number): void;
}

/** `fast` keys: 16 bits, one pass. */
const FAST_BITS = 16;
/** `balanced` keys: an 11-bit low digit (its histogram and 2048 write streams stay in L1/L2) and a high digit of up to 10. */
const BALANCED_LOW_BITS = 11;
const BALANCED_HIGH_BITS = 10;
/** Bits of a splat index for `count` splats, padded to whole SIMD lanes (the packed word holds key digit and index). */
const indexBits = (count: number): number => Math.max(1, Math.ceil(Math.log2(Math.max(Math.ceil(count / 4) * 4, 1))));

/** Key width of the balanced sort for `count` splats: 21 bits up to 4M, one less for each doubling past that. */
export function balancedKeyBits(count: number): number {
  return BALANCED_LOW_BITS + Math.min(BALANCED_HIGH_BITS, 32 - indexBits(count));
}

/** Bytes between the two copies of the high digit's histogram. */
const HIGH_COPY_BYTES = (1 << BALANCED_HIGH_BITS) * 4;

let compiled: WebAssembly.Module | null | undefined;

/**
 * The module, compiled once per thread; null where WebAssembly or its SIMD is missing, or compiling is refused (a
 * page whose Content-Security-Policy lacks 'wasm-unsafe-eval'), and the JS loops sort instead.
 */
function depthSortModule(): WebAssembly.Module | null {
  if (compiled !== undefined) return compiled;
  compiled = null;
  try {
    if (typeof WebAssembly === 'object') {
      const bytes = Uint8Array.from(atob(DEPTH_SORT_WASM_BASE64), (ch) => ch.charCodeAt(0));
      if (WebAssembly.validate(bytes)) compiled = new WebAssembly.Module(bytes);
    }
  } catch {
    compiled = null;
  }
  return compiled;
}

/**
 * The `fast` and `balanced` sorts in WebAssembly SIMD: four depths at a time, keys and histograms in one pass,
 * then one scatter (fast) or two (balanced). Holds its own copy of the centres (three planes, relative to the box
 * centre) and scratch: 24 B per splat.
 */
export class WasmDepthSorter {
  private readonly exports: DepthSortExports;
  private readonly bounds: DepthBounds;
  private readonly nPad: number;
  /** Bits of a splat index in the balanced sort's packed words, and the high digit's width that leaves. */
  private readonly idxBits: number;
  private readonly highBits: number;
  private readonly at: { keys: number; words: number; out: number; lo: number; hi: number };
  private readonly lo: Uint32Array;
  private readonly hi: Uint32Array;
  private readonly outView: Uint32Array;

  /** null when the module is unavailable or its memory cannot grow to the scene. */
  static create(centers: Float32Array, bounds: DepthBounds): WasmDepthSorter | null {
    const module = depthSortModule();
    if (!module) return null;
    try {
      return new WasmDepthSorter(
        new WebAssembly.Instance(module, {}).exports as unknown as DepthSortExports,
        centers,
        bounds,
      );
    } catch {
      return null; // memory.grow refused (RangeError): the JS loops need less
    }
  }

  private constructor(exports: DepthSortExports, centers: Float32Array, bounds: DepthBounds) {
    this.exports = exports;
    this.bounds = bounds;
    const n = Math.floor(centers.length / 3);
    const nPad = Math.ceil(n / 4) * 4;
    this.nPad = nPad;
    this.idxBits = indexBits(n);
    this.highBits = balancedKeyBits(n) - BALANCED_LOW_BITS;
    const plane = nPad * 4;
    this.at = {
      keys: 3 * plane,
      words: 4 * plane,
      out: 5 * plane,
      lo: 6 * plane,
      hi: 6 * plane + (1 << FAST_BITS) * 4,
    };
    const bytes = this.at.hi + 2 * HIGH_COPY_BYTES;
    const memory = exports.memory;
    if (bytes > memory.buffer.byteLength) memory.grow(Math.ceil((bytes - memory.buffer.byteLength) / 65536));
    const planes = new Float32Array(memory.buffer, 0, 3 * nPad);
    planes.fill(NaN);
    const [cx, cy, cz] = bounds.center;
    for (let i = 0; i < n; i++) {
      planes[i] = centers[i * 3] - cx;
      planes[nPad + i] = centers[i * 3 + 1] - cy;
      planes[2 * nPad + i] = centers[i * 3 + 2] - cz;
    }
    this.lo = new Uint32Array(memory.buffer, this.at.lo, 1 << FAST_BITS);
    this.hi = new Uint32Array(memory.buffer, this.at.hi, (2 * HIGH_COPY_BYTES) / 4);
    this.outView = new Uint32Array(memory.buffer, this.at.out, nPad);
  }

  sortFast(view: ArrayLike<number>, out: Uint32Array, near: number): DepthSortResult {
    const visible = this.keys(view, near, FAST_BITS, 0, 0);
    exclusivePrefixSum(this.lo, 0, 1 << FAST_BITS);
    this.exports.scatterByKey(this.at.keys, this.nPad, this.at.lo, this.at.out);
    return this.result(out, visible);
  }

  sortBalanced(view: ArrayLike<number>, out: Uint32Array, near: number): DepthSortResult {
    const lowBits = BALANCED_LOW_BITS,
      highBuckets = 1 << this.highBits,
      copy = HIGH_COPY_BYTES / 4;
    const visible = this.keys(view, near, lowBits + this.highBits, lowBits, this.at.hi);
    exclusivePrefixSum(this.lo, 0, 1 << lowBits);
    const hi = this.hi;
    let sum = 0;
    for (let b = 0; b < highBuckets; b++) {
      const c = hi[b] + hi[copy + b];
      hi[b] = sum;
      sum += c;
    }
    this.exports.scatterLow(this.at.keys, this.nPad, this.at.lo, this.at.words, lowBits, this.idxBits);
    this.exports.scatterHigh(this.at.words, this.nPad, this.at.hi, this.at.out, this.idxBits);
    return this.result(out, visible);
  }

  /** Keys and histograms for `bits`-bit keys; `hi` = 0 for a one-pass sort. Returns the visible count. */
  private keys(view: ArrayLike<number>, near: number, bits: number, loBits: number, hi: number): number {
    const { center, min, max } = this.bounds.range(view, near);
    const top = 2 ** bits - 2;
    const scale = max > min ? (top + 1) / (max - min) : 0;
    this.lo.fill(0, 0, 1 << (hi ? loBits : bits));
    if (hi) this.hi.fill(0);
    // Depth = −(V·p).z = −(v2·x + v6·y + v10·z) + depth of the box centre, with (x, y, z) relative to that centre.
    return this.exports.keys(
      0,
      this.nPad,
      this.at.keys,
      this.at.lo,
      hi,
      HIGH_COPY_BYTES,
      -view[2],
      -view[6],
      -view[10],
      near - center,
      min - center,
      scale,
      top,
      hi ? loBits : bits,
    );
  }

  private result(out: Uint32Array, visible: number): DepthSortResult {
    out.set(this.outView.subarray(0, visible));
    return { indices: out.subarray(0, visible), visible };
  }
}
