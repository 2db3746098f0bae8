import type { SortPrecision } from './depth-sort.ts';
import type { SortResult, SplatLoader } from './splat-loader.ts';

/** The order the renderer draws with: back to front, `visible` entries of `indices`. */
export interface DrawOrder {
  readonly indices: Uint32Array;
  readonly visible: number;
  /** The view this order was sorted for. */
  readonly view: Float32Array;
}

/**
 * Keeps a sorted draw order for one scene without ever making the renderer wait.
 *
 * Double-buffered: the renderer reads the front order while the back buffer is in the worker; a finished
 * sort swaps them. A sort is requested only when the depth ordering can have changed (the third row of the
 * view matrix: view direction and its offset; a roll or a sideways slide alone keeps the order), at most one is
 * in flight, and views that arrive meanwhile collapse into the latest one.
 */
export class SortScheduler {
  private readonly loader: SplatLoader;
  private readonly sceneId: number;
  private readonly precision: SortPrecision;
  private readonly near: number;
  private readonly onOrder: (order: DrawOrder) => void;
  private front: DrawOrder | null = null;
  /** Buffers not on screen and not in the worker; two exist in all, so at most one waits here. */
  private readonly free: Uint32Array[];
  private inFlight = false;
  private lastRequested: Float32Array | null = null;
  private pending: Float32Array | null = null;

  constructor(
    loader: SplatLoader,
    sceneId: number,
    count: number,
    options: { precision: SortPrecision; near: number; onOrder: (order: DrawOrder) => void },
  ) {
    this.loader = loader;
    this.sceneId = sceneId;
    this.precision = options.precision;
    this.near = options.near;
    this.onOrder = options.onOrder;
    this.free = [new Uint32Array(count), new Uint32Array(count)];
  }

  /** Tell the scheduler about the camera; returns true if a sort was started or queued. */
  update(view: Float32Array): boolean {
    const reference = this.pending ?? this.lastRequested;
    if (reference && !depthOrderMayDiffer(reference, view)) return false;
    if (this.inFlight) {
      this.pending = view.slice();
      return true;
    }
    this.start(view.slice());
    return true;
  }

  private start(view: Float32Array): void {
    const buffer = this.free.pop()!;
    this.inFlight = true;
    this.lastRequested = view;
    void this.loader
      .sort(this.sceneId, view, this.precision, this.near, buffer)
      .then((result) => this.finish(result, view));
  }

  private finish(result: SortResult, view: Float32Array): void {
    this.inFlight = false;
    // The order that was on screen returns to the pool; the new one goes on screen.
    if (this.front) this.free.push(new Uint32Array(this.front.indices.buffer));
    this.front = { indices: result.indices, visible: result.visible, view };
    this.onOrder(this.front);
    const next = this.pending;
    this.pending = null;
    if (next && depthOrderMayDiffer(view, next)) this.start(next);
  }
}

/** Depth order depends only on the view matrix's third row (m[2], m[6], m[10], m[14]). */
export function depthOrderMayDiffer(a: ArrayLike<number>, b: ArrayLike<number>, epsilon = 1e-6): boolean {
  return (
    Math.abs(a[2] - b[2]) > epsilon ||
    Math.abs(a[6] - b[6]) > epsilon ||
    Math.abs(a[10] - b[10]) > epsilon ||
    Math.abs(a[14] - b[14]) > epsilon * Math.max(1, Math.abs(a[14]))
  );
}
