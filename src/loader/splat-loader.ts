import { RelightError } from '../errors.ts';
import type { SortPrecision } from './depth-sort.ts';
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
  if (!options.workerUrl) {
    return new Worker(new URL('./loader-worker.ts', import.meta.url), { type: 'module', name: 'relight-loader' });
  }
  const url = new URL(options.workerUrl, globalThis.location?.href);
  if (!globalThis.location || url.origin === globalThis.location.origin) {
    return new Worker(url, { type: 'module', name: 'relight-loader' });
  }
  const bootstrap = new Blob([`import ${JSON.stringify(url.href)};\n`], { type: 'text/javascript' });
  const blobUrl = URL.createObjectURL(bootstrap);
  try {
    return new Worker(blobUrl, { type: 'module', name: 'relight-loader' });
  } finally {
    // The worker has fetched the bootstrap by the time it runs its first task; revoking later is safe.
    setTimeout(() => URL.revokeObjectURL(blobUrl), 10_000);
  }
}

export interface LoadProgress {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  readonly splats: number;
}

export interface LoadRequestOptions extends LoadOptions {
  readonly onProgress?: (progress: LoadProgress) => void;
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
}

interface PendingLoad {
  resolve(result: LoadResult): void;
  reject(error: RelightError): void;
  onProgress?: (progress: LoadProgress) => void;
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
  private disposed = false;

  constructor(worker: WorkerLike) {
    this.worker = worker;
    worker.addEventListener('message', (event) => this.receive(event.data));
    worker.addEventListener('error', (event) => {
      const error = new RelightError('internal', `loader worker failed: ${event.message}`);
      this.loading?.pending.reject(error);
      this.loading = null;
    });
  }

  load(source: LoadSource, options: LoadRequestOptions = {}): Promise<LoadResult> {
    if (this.disposed) return Promise.reject(new RelightError('aborted', 'loader was disposed'));
    this.cancel();
    const id = this.nextId++;
    const { onProgress, ...loadOptions } = options;
    return new Promise<LoadResult>((resolve, reject) => {
      this.loading = { id, pending: { resolve, reject, ...(onProgress ? { onProgress } : {}) } };
      const transfer = 'bytes' in source ? [source.bytes] : [];
      this.worker.postMessage({ command: 'load', requestId: id, source, options: loadOptions }, transfer);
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

  /** Sorts the scene `sceneId` for a view; `indices` is transferred to the worker and comes back filled. */
  sort(sceneId: number, version: number, view: Float32Array, precision: SortPrecision, near: number, indices: Uint32Array): Promise<SortResult> {
    return new Promise((resolve) => {
      this.sortWaiters.set(version, resolve);
      const buffer = indices.buffer as ArrayBuffer;
      this.worker.postMessage({ command: 'sort', requestId: sceneId, version, view: view.slice(), precision, near, indices: buffer }, [buffer]);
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
          pending.resolve({ sceneId: message.requestId, scene: message.scene, timings: message.timings });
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
        waiter?.({ indices: new Uint32Array(message.indices), visible: message.visible, version: message.version, milliseconds: message.milliseconds });
        return;
      }
    }
  }
}
