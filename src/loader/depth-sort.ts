
/**
 * `precise`: 32-bit keys, the float32 bits of the view depth (exact order up to float32 rounding).
 * `fast`: 16-bit keys, depth quantised linearly over the scene's depth range along the view (the narrower of its
 * bounding sphere's and its bounding box's, clipped at the near plane); splats closer in depth than that range / 65535
 * may swap.
 */
export type SortPrecision = 'precise' | 'fast';

export interface DepthSortResult {
  /** Splat indices back to front, visible ones only; a view into `out`. */
  readonly indices: Uint32Array;
  /** Number of splats in front of the near plane. */
  readonly visible: number;
}

/**
 * View-space depth of a centre for a column-major view matrix (gl-matrix, camera looking down −Z):
 * depth = −(V·p).z, the distance along the viewing direction. This is the reference rasteriser's sort key
 * (p_view.z of the centre in its +Z-forward camera).
 */
export function viewDepth(view: ArrayLike<number>, x: number, y: number, z: number): number {
  return -(view[2] * x + view[6] * y + view[10] * z + view[14]);
}

/**
 * Sorts one scene's splat centres back to front. Owns its scratch memory; reuse one per scene.
 *
 * The hot loop is specialised rather than built on RadixSorter: depth, culling, key and histograms happen
 * in one pass over the centres, then two 16-bit scatter passes (precise) or one (fast). On this project's
 * 2-core CI machine a pass over 1M splats costs ~4–5 ms whatever the digit width (it is bound by memory
 * latency), so the number of passes is what matters. Centres arrive in Morton order, so neighbours have
 * similar depths: that makes the scatters cache-friendly, and is why the precise mode's high histogram is split.
 * (Measured and dropped: three 11/11/10-bit passes for the precise keys, 15–35 % slower in `npm run bench -- sort`.)
 */
export class DepthSorter {
  private readonly centers: Float32Array;
  private readonly count: number;
  private readonly depth: Float32Array;
  private readonly depthBits: Uint32Array;
  private readonly keysA: Uint32Array;
  private readonly keysB: Uint32Array;
  /** Fast mode's keys, made on its first sort. */
  private keys16: Uint16Array | null = null;
  private readonly indicesB: Uint32Array;
  private readonly histLo = new Uint32Array(65536);
  /** Four interleaved 65536-bucket histograms (see sortPrecise); after the prefix sum, the first quarter holds the offsets. */
  private readonly histHi = new Uint32Array(4 * 65536);
  /** Bounding sphere of the centres, about the centre of their box: with the box, the depth range for fast keys without a min/max pass. */
  private readonly sphere: [number, number, number, number];
  /** Half extents of the centres' bounding box (padded like the sphere's radius). */
  private readonly halfBox: [number, number, number];

  constructor(centers: Float32Array) {
    this.centers = centers;
    const n = Math.floor(centers.length / 3);
    this.count = n;
    this.depth = new Float32Array(n);
    this.depthBits = new Uint32Array(this.depth.buffer);
    this.keysA = new Uint32Array(n);
    this.keysB = new Uint32Array(n);
    this.indicesB = new Uint32Array(n);
    const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < n * 3; i++) {
      const a = i % 3, v = centers[i];
      if (v < min[a]) min[a] = v;
      if (v > max[a]) max[a] = v;
    }
    const c = [0, 1, 2].map((a) => (n > 0 ? (min[a] + max[a]) / 2 : 0));
    let r2 = 0;
    for (let i = 0; i < n; i++) {
      const dx = centers[i * 3] - c[0], dy = centers[i * 3 + 1] - c[1], dz = centers[i * 3 + 2] - c[2];
      r2 = Math.max(r2, dx * dx + dy * dy + dz * dz);
    }
    this.sphere = [c[0], c[1], c[2], Math.sqrt(r2) * (1 + 1e-6) + 1e-12];
    const half = [0, 1, 2].map((a) => (n > 0 ? ((max[a] - min[a]) / 2) * (1 + 1e-6) + 1e-12 : 0));
    this.halfBox = [half[0], half[1], half[2]];
  }

  get splatCount(): number {
    return this.count;
  }

  /**
   * Writes the back-to-front order of splats whose depth exceeds `near` into `out` (length ≥ count).
   */
  sort(view: ArrayLike<number>, precision: SortPrecision, out: Uint32Array, near = 0): DepthSorterResult {
    return precision === 'precise' ? this.sortPrecise(view, out, near) : this.sortFast(view, out, near);
  }

  // Splats behind the near plane get the largest key and land in a tail that is cut off, which keeps the
  // loops free of compaction (a dependent write index costs more than the extra keys).

  private sortPrecise(view: ArrayLike<number>, out: Uint32Array, near: number): DepthSorterResult {
    const n = this.count, c = this.centers;
    const v2 = view[2], v6 = view[6], v10 = view[10], v14 = view[14];
    const depth = this.depth, bits = this.depthBits, keys = this.keysA;
    const lo = this.histLo, hi = this.histHi;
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
    prefixSum(lo);
    prefixSumInterleaved(hi);
    const keysB = this.keysB, idxB = this.indicesB;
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
    const n = this.count, c = this.centers;
    const v2 = view[2], v6 = view[6], v10 = view[10], v14 = view[14];
    // Depth range of the centres: the narrower of their bounding sphere's (the view matrix is rigid, so its radius is
    // preserved) and their box's, whose half depth is Σ |view axis_a|·half extent_a. For a long or flat object seen
    // across its short side the box's is many times narrower, and every key step with it.
    const [sx, sy, sz, r] = this.sphere;
    const [hx, hy, hz] = this.halfBox;
    const dCenter = -(v2 * sx + v6 * sy + v10 * sz + v14);
    const halfDepth = Math.min(r, Math.abs(v2) * hx + Math.abs(v6) * hy + Math.abs(v10) * hz);
    const dMin = Math.max(near, dCenter - halfDepth), dMax = dCenter + halfDepth;
    const scale = dMax > dMin ? FAST_LEVELS / (dMax - dMin) : 0;
    // 16-bit keys and one 256 KiB histogram: at 100k splats, 32-bit keys and four interleaved histograms (1 MiB
    // to clear and fold) cost 2.5× this (`npm run bench -- sort`); at 1M and more the passes dominate either way.
    const keys = (this.keys16 ??= new Uint16Array(n)), hist = this.histLo;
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
    prefixSum(hist);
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

function prefixSum(h: Uint32Array): void {
  let sum = 0;
  for (let b = 0; b < h.length; b++) {
    const c = h[b];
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
      const mid = Math.min(lo + width, n), hi = Math.min(lo + 2 * width, n);
      let i = lo, j = mid, k = lo;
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
    const t = a; a = b; b = t;
  }
  return inversions / ((n * (n - 1)) / 2);
}
