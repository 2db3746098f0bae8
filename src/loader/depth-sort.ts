import { DepthBounds } from './depth-bounds.ts';
import type { DepthSortResult } from './depth-sort-result.ts';
import { WasmDepthSorter } from './wasm-depth-sort.ts';
import { exclusivePrefixSum } from './radix-sort.ts';

/**
 * `precise`: 32-bit keys, the float32 bits of the view depth (exact order up to float32 rounding).
 * `balanced`: 21-bit keys (one bit less for each doubling past 4M splats), depth quantised like `fast`'s; two passes.
 * `fast`: 16-bit keys, depth quantised linearly over the scene's depth range along the view (the narrower of its
 * bounding sphere's and its bounding box's, clipped at the near plane); splats closer in depth than that range / 65535
 * may swap. One pass.
 */
export type SortPrecision = 'precise' | 'balanced' | 'fast';

export interface DepthSorterOptions {
  /**
   * Sort `fast` and `balanced` in WebAssembly SIMD (default true). Where it is unavailable, or false, `fast` runs its
   * JS loop (the same keys, the same order) and `balanced` runs `precise`'s.
   */
  readonly wasm?: boolean;
}

/** Which code sorts a precision on this sorter. */
export type SortImplementation = 'wasm' | 'js';

/**
 * View-space depth of a centre for a column-major view matrix (gl-matrix, camera looking down −Z):
 * depth = −(V·p).z, the distance along the viewing direction. This is the reference rasteriser's sort key
 * (p_view.z of the centre in its +Z-forward camera).
 */
export function viewDepth(view: ArrayLike<number>, x: number, y: number, z: number): number {
  return -(view[2] * x + view[6] * y + view[10] * z + view[14]);
}

/** The JS precise sort's scratch, made on its first sort. */
interface PreciseScratch {
  readonly depth: Float32Array;
  readonly depthBits: Uint32Array;
  readonly keysA: Uint32Array;
  readonly keysB: Uint32Array;
  readonly indicesB: Uint32Array;
  readonly histLo: Uint32Array;
  /** Four interleaved 65536-bucket histograms (see sortPrecise); after the prefix sum, the first quarter holds the offsets. */
  readonly histHi: Uint32Array;
}

/**
 * Sorts one scene's splat centres back to front. Owns its scratch memory, each mode's made on its first sort; reuse
 * one per scene.
 *
 * The JS hot loops are specialised rather than built on RadixSorter: depth, culling, key and histograms happen
 * in one pass over the centres, then two 16-bit scatter passes (precise) or one (fast). A pass costs about the
 * same whatever the digit width (it is bound by memory latency), so the number of passes is what matters. Centres arrive in Morton order, so neighbours have
 * similar depths: that makes the scatters cache-friendly, and is why the precise mode's high histogram is split.
 * (Tried and dropped: three 11/11/10-bit passes for the precise keys, slower; bench/README.md, sort.)
 * `fast` and `balanced` run in WebAssembly SIMD where they can (src/loader/wasm-depth-sort.ts): there the pass over
 * the centres, which the JS loop spends on per-splat arithmetic, takes half the time.
 */
export class DepthSorter {
  private readonly centers: Float32Array;
  private readonly count: number;
  private readonly bounds: DepthBounds;
  /** undefined until a fast or balanced sort asks for it; null if WebAssembly is unavailable. */
  private wasm: WasmDepthSorter | null | undefined;
  private precise: PreciseScratch | null = null;
  /** The JS fast mode's keys and histogram, made on its first sort. */
  private keys16: Uint16Array | null = null;
  private hist16: Uint32Array | null = null;

  constructor(centers: Float32Array, options: DepthSorterOptions = {}) {
    this.centers = centers;
    this.count = Math.floor(centers.length / 3);
    this.bounds = new DepthBounds(centers);
    if (options.wasm === false) this.wasm = null;
  }

  get splatCount(): number {
    return this.count;
  }

  /** What sorts `precision` here: WebAssembly for fast and balanced where it runs, else JS. */
  implementation(precision: SortPrecision): SortImplementation {
    return precision !== 'precise' && this.wasmSorter() ? 'wasm' : 'js';
  }

  /**
   * Writes the back-to-front order of splats whose depth exceeds `near` into `out` (length ≥ count).
   */
  sort(view: ArrayLike<number>, precision: SortPrecision, out: Uint32Array, near = 0): DepthSorterResult {
    if (precision === 'precise') return this.sortPrecise(view, out, near);
    const wasm = this.wasmSorter();
    if (precision === 'fast') return wasm ? wasm.sortFast(view, out, near) : this.sortFast(view, out, near);
    return wasm ? wasm.sortBalanced(view, out, near) : this.sortPrecise(view, out, near);
  }

  private wasmSorter(): WasmDepthSorter | null {
    if (this.wasm === undefined) this.wasm = WasmDepthSorter.create(this.centers, this.bounds);
    return this.wasm;
  }

  private preciseScratch(): PreciseScratch {
    if (this.precise) return this.precise;
    const n = this.count;
    const depth = new Float32Array(n);
    this.precise = {
      depth,
      depthBits: new Uint32Array(depth.buffer),
      keysA: new Uint32Array(n),
      keysB: new Uint32Array(n),
      indicesB: new Uint32Array(n),
      histLo: new Uint32Array(65536),
      histHi: new Uint32Array(4 * 65536),
    };
    return this.precise;
  }

  // Splats behind the near plane get the largest key and land in a tail that is cut off, which keeps the
  // loops free of compaction (a dependent write index costs more than the extra keys).

  private sortPrecise(view: ArrayLike<number>, out: Uint32Array, near: number): DepthSorterResult {
    const n = this.count,
      c = this.centers;
    const v2 = view[2],
      v6 = view[6],
      v10 = view[10],
      v14 = view[14];
    const {
      depth,
      depthBits: bits,
      keysA: keys,
      histLo: lo,
      histHi: hi,
      keysB,
      indicesB: idxB,
    } = this.preciseScratch();
    lo.fill(0);
    hi.fill(0);
    let culled = 0;
    for (let i = 0, j = 0; i < n; i++, j += 3) {
      const d = -(v2 * c[j] + v6 * c[j + 1] + v10 * c[j + 2] + v14);
      let k = 0xffffffff; // d > near ≥ 0 has float bits ≥ 1, so a visible key is at most 0xfffffffe
      if (d > near && d < Infinity) {
        depth[i] = d;
        // Positive float32 bit patterns sort like the floats; the complement sorts far to near.
        k = ~bits[i] >>> 0;
      } else {
        culled++;
      }
      keys[i] = k;
      lo[k & 0xffff]++;
      // The high half repeats between neighbours (Morton order, similar depths): four interleaved
      // counters per bucket keep successive increments from waiting on each other.
      hi[((i & 3) << 16) | (k >>> 16)]++;
    }
    exclusivePrefixSum(lo);
    prefixSumInterleaved(hi);
    for (let i = 0; i < n; i++) {
      const k = keys[i];
      const dst = lo[k & 0xffff]++;
      keysB[dst] = k;
      idxB[dst] = i;
    }
    for (let i = 0; i < n; i++) out[hi[keysB[i] >>> 16]++] = idxB[i];
    return { indices: out.subarray(0, n - culled), visible: n - culled };
  }

  private sortFast(view: ArrayLike<number>, out: Uint32Array, near: number): DepthSorterResult {
    const n = this.count,
      c = this.centers;
    const v2 = view[2],
      v6 = view[6],
      v10 = view[10],
      v14 = view[14];
    const { min: dMin, max: dMax } = this.bounds.range(view, near);
    const scale = dMax > dMin ? FAST_LEVELS / (dMax - dMin) : 0;
    // 16-bit keys and one 256 KiB histogram: 32-bit keys and four interleaved histograms (1 MiB to clear and fold)
    // cost far more at small scenes; at 1M and more the passes dominate either way (bench/README.md, sort).
    const keys = (this.keys16 ??= new Uint16Array(n)),
      hist = (this.hist16 ??= new Uint32Array(65536));
    hist.fill(0);
    let culled = 0;
    for (let i = 0, j = 0; i < n; i++, j += 3) {
      const d = -(v2 * c[j] + v6 * c[j + 1] + v10 * c[j + 2] + v14);
      let k = FAST_CULLED;
      if (d > near && d < Infinity) {
        // Clamped as a float, then truncated (floor, being ≥ 0): `| 0` alone would wrap values past 2^31.
        const x = (d - dMin) * scale;
        k = FAST_LEVELS - 1 - (x < 0 ? 0 : x > FAST_LEVELS - 1 ? FAST_LEVELS - 1 : x | 0);
      } else {
        culled++;
      }
      keys[i] = k;
      hist[k]++;
    }
    exclusivePrefixSum(hist);
    for (let i = 0; i < n; i++) out[hist[keys[i]]++] = i;
    return { indices: out.subarray(0, n - culled), visible: n - culled };
  }
}

/** Fast keys: depth levels 0…65534 far to near; the last 16-bit value is the culled tail. */
const FAST_LEVELS = 65535;
const FAST_CULLED = 65535;

type DepthSorterResult = DepthSortResult;

/** Folds four interleaved histograms (h[q·buckets + b]) into exclusive offsets in h[0..buckets). */
function prefixSumInterleaved(h: Uint32Array): void {
  const buckets = h.length / 4;
  let sum = 0;
  for (let b = 0; b < buckets; b++) {
    const c = h[b] + h[buckets + b] + h[2 * buckets + b] + h[3 * buckets + b];
    h[b] = sum;
    sum += c;
  }
}

/**
 * Fraction of splat pairs drawn in the wrong order: pairs (i before j) where i is strictly nearer than j,
 * over all n(n−1)/2 pairs. Counted exactly by merge sort in O(n log n).
 */
export function orderErrorFraction(centers: Float32Array, view: ArrayLike<number>, indices: Uint32Array): number {
  const n = indices.length;
  if (n < 2) return 0;
  let a = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const s = indices[i];
    a[i] = viewDepth(view, centers[s * 3], centers[s * 3 + 1], centers[s * 3 + 2]);
  }
  // Back to front means non-increasing depth; count pairs i<j with a[i] < a[j].
  let b = new Float64Array(n);
  let inversions = 0;
  for (let width = 1; width < n; width *= 2) {
    for (let lo = 0; lo < n; lo += 2 * width) {
      const mid = Math.min(lo + width, n),
        hi = Math.min(lo + 2 * width, n);
      let i = lo,
        j = mid,
        k = lo;
      while (i < mid && j < hi) {
        if (a[i] >= a[j]) b[k++] = a[i++];
        else {
          inversions += mid - i;
          b[k++] = a[j++];
        }
      }
      while (i < mid) b[k++] = a[i++];
      while (j < hi) b[k++] = a[j++];
    }
    const t = a;
    a = b;
    b = t;
  }
  return inversions / ((n * (n - 1)) / 2);
}
