import { RelightError } from '../errors.ts';
import type { SortImplementation, SortPrecision } from './depth-sort.ts';
import { originAwareWorkerClass } from '../util/origin-aware-worker.ts';
import type { FromWorker, LoadOptions, LoadSource, LoadTimings, LoadedScene, ToWorker } from './messages.ts';

/** The part of a Worker the loader uses; a worker_threads adapter or an in-process fake fits too. */
export interface WorkerLike {
  postMessage(message: ToWorker, transfer: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: MessageEvent<FromWorker>) => void): void;
  addEventListener(type: 'error', listener: (event: ErrorEvent) => void): void;
  terminate(): void;
}

export interface WorkerStartOptions {
  /**
   * Where the worker script lives. Defaults to the module next to this one (what Vite bundles).
   * A URL on another origin (the library served from a CDN) is started through a same-origin blob
   * module that imports it, since browsers only start workers from same-origin or blob URLs.
   */
  readonly workerUrl?: string | URL;
}

/** Starts the loader worker as a module worker, same-origin or through a blob bootstrap. */
export function startLoaderWorker(options: WorkerStartOptions = {}): Worker {
  // `Worker` is shadowed so that the literal `new Worker(new URL(…, import.meta.url))` below, the pattern
  // Vite bundles as a worker chunk, also works when the library itself was loaded from another origin.
  const Worker = originAwareWorkerClass();
  if (!options.workerUrl) {
    return new Worker(new URL('./loader-worker.ts', import.meta.url), { type: 'module', name: 'relight-loader' });
  }
  return new Worker(new URL(options.workerUrl, globalThis.location?.href), { type: 'module', name: 'relight-loader' });
}

export interface LoadProgress {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  readonly splats: number;
}

export interface LoadRequestOptions extends Omit<LoadOptions, 'preview'> {
  readonly onProgress?: (progress: LoadProgress) => void;
  /**
   * The splats read so far, as a scene to draw while the file streams in (a PLY); each replaces the previous one
   * and the final scene replaces the last. Asking for it makes the worker send them.
   */
  readonly onPartial?: (partial: LoadResult) => void;
}

export interface LoadResult {
  /** Identifies this scene in sort requests. */
  readonly sceneId: number;
  readonly scene: LoadedScene;
  readonly timings: LoadTimings;
}

export interface SortResult {
  readonly indices: Uint32Array;
  readonly visible: number;
  readonly version: number;
  readonly milliseconds: number;
  readonly implementation: SortImplementation;
}

/** A partial scene's timings: it is not the load's result, so none are measured. */
const PARTIAL_TIMINGS: LoadTimings = { fetchParseAndPackMs: 0, upAxisMs: 0, reorderMs: 0 };

interface PendingLoad {
  resolve(result: LoadResult): void;
  reject(error: RelightError): void;
  onProgress?: (progress: LoadProgress) => void;
  onPartial?: (partial: LoadResult) => void;
}

/**
 * Main-thread side of the loader worker. One scene at a time: a new `load` cancels the previous one,
 * whose promise rejects with code `aborted`.
 */
export class SplatLoader {
  private readonly worker: WorkerLike;
  private nextId = 1;
  private loading: { id: number; pending: PendingLoad } | null = null;
  private readonly sortWaiters = new Map<number, (result: SortResult) => void>();
  private nextSortVersion = 1;
  private disposed = false;
  /** Set when the worker's script failed to start: no load can ever succeed on this loader. */
  private unstartable: RelightError | null = null;

  constructor(worker: WorkerLike) {
    this.worker = worker;
    worker.addEventListener('message', (event) => this.receive(event.data));
    worker.addEventListener('error', (event) => {
      // An ErrorEvent with a message is an exception inside the worker; a bare error event means its script never
      // ran (a 404, or a Content-Security-Policy refusing it), so every later load would wait on it for ever.
      const error = event.message
        ? new RelightError('internal', `loader worker failed: ${event.message}`)
        : new RelightError(
            'worker-unavailable',
            "the loader worker's script could not start (is it served, and does the page's Content-Security-Policy allow it in worker-src, with blob: when the library is on another origin?)",
          );
      if (!event.message) this.unstartable = error;
      this.loading?.pending.reject(error);
      this.loading = null;
    });
  }

  load(source: LoadSource, options: LoadRequestOptions = {}): Promise<LoadResult> {
    if (this.disposed) return Promise.reject(new RelightError('aborted', 'loader was disposed'));
    if (this.unstartable) return Promise.reject(this.unstartable);
    this.cancel();
    const id = this.nextId++;
    const { onProgress, onPartial, ...rest } = options;
    const loadOptions: LoadOptions = onPartial ? { ...rest, preview: true } : rest;
    return new Promise<LoadResult>((resolve, reject) => {
      this.loading = {
        id,
        pending: { resolve, reject, ...(onProgress ? { onProgress } : {}), ...(onPartial ? { onPartial } : {}) },
      };
      const transfer = 'bytes' in source ? [source.bytes] : [];
      // A relative URL means relative to the page, not to the worker script (or its blob bootstrap).
      const resolved: LoadSource =
        'url' in source ? { ...source, url: new URL(source.url, globalThis.location?.href).href } : source;
      this.worker.postMessage({ command: 'load', requestId: id, source: resolved, options: loadOptions }, transfer);
    });
  }

  /** Cancels the load in progress, if any. */
  cancel(): void {
    const current = this.loading;
    if (!current) return;
    this.loading = null;
    this.worker.postMessage({ command: 'cancel', requestId: current.id }, []);
    current.pending.reject(new RelightError('aborted', 'load cancelled by a newer request'));
  }

  /**
   * Sorts the scene `sceneId` for a view; `indices` is transferred to the worker and comes back filled.
   * Versions are numbered by the loader, so any number of callers can have sorts in flight.
   */
  sort(
    sceneId: number,
    view: Float32Array,
    precision: SortPrecision,
    near: number,
    indices: Uint32Array,
  ): Promise<SortResult> {
    const version = this.nextSortVersion++;
    return new Promise((resolve) => {
      this.sortWaiters.set(version, resolve);
      const buffer = indices.buffer as ArrayBuffer;
      this.worker.postMessage(
        { command: 'sort', requestId: sceneId, version, view: view.slice(), precision, near, indices: buffer },
        [buffer],
      );
    });
  }

  dispose(): void {
    this.cancel();
    this.disposed = true;
    this.worker.terminate();
  }

  private receive(message: FromWorker): void {
    switch (message.type) {
      case 'progress':
        if (this.loading?.id === message.requestId) {
          const { loadedBytes, totalBytes, splats } = message;
          this.loading.pending.onProgress?.({ loadedBytes, totalBytes, splats });
        }
        return;
      case 'loaded':
        if (this.loading?.id === message.requestId) {
          const { pending } = this.loading;
          this.loading = null;
          pending.resolve({ sceneId: message.sceneId, scene: message.scene, timings: message.timings });
        }
        return;
      case 'partial':
        if (this.loading?.id === message.requestId) {
          this.loading.pending.onPartial?.({
            sceneId: message.sceneId,
            scene: message.scene,
            timings: PARTIAL_TIMINGS,
          });
        }
        return;
      case 'error':
        if (this.loading?.id === message.requestId) {
          const { pending } = this.loading;
          this.loading = null;
          pending.reject(new RelightError(message.code, message.message));
        }
        return;
      case 'sorted': {
        const waiter = this.sortWaiters.get(message.version);
        this.sortWaiters.delete(message.version);
        waiter?.({
          indices: new Uint32Array(message.indices),
          visible: message.visible,
          version: message.version,
          milliseconds: message.milliseconds,
          implementation: message.implementation,
        });
        return;
      }
    }
  }
}
