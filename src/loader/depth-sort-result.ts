/** What a depth sort returns, whichever code ran it (depth-sort.ts's JS passes or wasm-depth-sort.ts's). */
export interface DepthSortResult {
  /** Splat indices back to front, visible ones only; a view into `out`. */
  readonly indices: Uint32Array;
  /** Number of splats in front of the near plane. */
  readonly visible: number;
}
