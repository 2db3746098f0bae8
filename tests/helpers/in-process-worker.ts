import { LoaderWorkerCore } from '../../src/loader/loader-worker-core.ts';
import type { FromWorker, ToWorker } from '../../src/loader/messages.ts';
import type { WorkerLike } from '../../src/loader/splat-loader.ts';

/**
 * Runs the worker core in this thread behind the WorkerLike interface, with the browser's transfer
 * semantics: transferred ArrayBuffers are detached on the sending side (structuredClone with transfer).
 */
export class InProcessWorker implements WorkerLike {
  private readonly listeners: ((event: MessageEvent<FromWorker>) => void)[] = [];
  private readonly core: LoaderWorkerCore;
  readonly received: ToWorker[] = [];
  terminated = false;

  constructor() {
    this.core = new LoaderWorkerCore((message, transfer) => {
      const data = structuredClone(message, { transfer });
      queueMicrotask(() => this.listeners.forEach((l) => l({ data } as MessageEvent<FromWorker>)));
    });
  }

  postMessage(message: ToWorker, transfer: Transferable[]): void {
    const data = structuredClone(message, { transfer });
    this.received.push(data);
    setTimeout(() => void this.core.handle(data), 0);
  }

  addEventListener(type: 'message' | 'error', listener: (event: never) => void): void {
    if (type === 'message') this.listeners.push(listener as (event: MessageEvent<FromWorker>) => void);
  }

  terminate(): void {
    this.terminated = true;
  }
}
