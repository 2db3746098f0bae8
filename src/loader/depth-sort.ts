import { RadixSorter } from './radix-sort.ts';

/**
 * `precise`: 32-bit keys, the float32 bits of the view depth (exact order up to float32 rounding).
 * `fast`: 16-bit keys, depth quantised linearly between the nearest and farthest visible splat;
 * splats closer than (far − near)/65536 may swap.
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

/** Sorts one scene's splat centres back to front. Owns its scratch memory; reuse one per scene. */
export class DepthSorter {
  private readonly centers: Float32Array;
  private readonly count: number;
  private readonly depth: Float32Array;
  private readonly depthBits: Uint32Array;
  private readonly keys: Uint32Array;
  private readonly visibleIndex: Uint32Array;
  private readonly radix: RadixSorter;

  constructor(centers: Float32Array) {
    this.centers = centers;
    this.count = Math.floor(centers.length / 3);
    this.depth = new Float32Array(this.count);
    this.depthBits = new Uint32Array(this.depth.buffer);
    this.keys = new Uint32Array(this.count);
    this.visibleIndex = new Uint32Array(this.count);
    this.radix = new RadixSorter(this.count);
  }

  get splatCount(): number {
    return this.count;
  }

  /**
   * Writes the back-to-front order of splats whose depth exceeds `near` into `out` (length ≥ count).
   */
  sort(view: ArrayLike<number>, precision: SortPrecision, out: Uint32Array, near = 0): DepthSortResult {
    const n = this.count;
    const c = this.centers;
    const v2 = view[2], v6 = view[6], v10 = view[10], v14 = view[14];
    const depth = this.depth;
    const vis = this.visibleIndex;
    let m = 0;
    let dMin = Infinity, dMax = -Infinity;
    for (let i = 0; i < n; i++) {
      // Rounded to float32 here so the range below matches the stored depths exactly.
      const d = Math.fround(-(v2 * c[i * 3] + v6 * c[i * 3 + 1] + v10 * c[i * 3 + 2] + v14));
      if (d > near && d < Infinity) {
        depth[m] = d;
        vis[m++] = i;
        if (d < dMin) dMin = d;
        if (d > dMax) dMax = d;
      }
    }
    const keys = this.keys;
    let keyBits: number;
    if (precision === 'precise') {
      // Positive float32 bit patterns sort like the floats; the complement sorts far to near.
      const bits = this.depthBits;
      for (let i = 0; i < m; i++) keys[i] = ~bits[i] >>> 0;
      keyBits = 32;
    } else {
      const range = dMax - dMin;
      const s = range > 0 ? 65535 / range : 0;
      for (let i = 0; i < m; i++) keys[i] = 65535 - Math.min(65535, Math.floor((depth[i] - dMin) * s));
      keyBits = 16;
    }
    const order = this.radix.sort(keys, m, keyBits);
    for (let i = 0; i < m; i++) out[i] = vis[order[i]];
    return { indices: out.subarray(0, m), visible: m };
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
