// Page script for tests/browser/element-soak.test.ts. Before the element makes its device it installs the GPU memory
// tracker and a logging Worker class, so the test can read live GPU bytes, the loader worker's traffic (to prove a
// cancelled load stops in the worker, not only on the page) and every event the element fires.
import { installGpuMemoryTracker } from '../../support/gpu-memory-tracker.ts';
import { RelightViewerElement, defineRelightViewer } from '../../../src/ui/relight-viewer.ts';
import { sharedGpu } from '../../../src/viewer/shared-gpu.ts';

/** One message to or from the loader worker (sorts only counted: there are thousands). */
export interface LoaderMessage {
  readonly dir: 'to' | 'from';
  readonly kind: string;
  readonly requestId: number;
  readonly code?: string;
}

export interface SoakEvent {
  readonly type: string;
  readonly detail: unknown;
}

const tracker = installGpuMemoryTracker(GPUDevice.prototype);
const loaderLog: LoaderMessage[] = [];
const sorts = { to: 0, from: 0 };

const NativeWorker = globalThis.Worker;
/** The loader worker's traffic, logged before the page's own listener sees it. */
class LoggedWorker extends NativeWorker {
  private readonly logged: boolean;
  constructor(url: string | URL, options?: WorkerOptions) {
    super(url, options);
    this.logged = options?.name === 'relight-loader';
    if (!this.logged) return;
    this.addEventListener('message', (event: MessageEvent) => {
      const m = event.data as { type: string; requestId: number; code?: string };
      if (m.type === 'sorted') sorts.from++;
      else loaderLog.push({ dir: 'from', kind: m.type, requestId: m.requestId, ...(m.code ? { code: m.code } : {}) });
    });
  }
  override postMessage(message: unknown, transfer?: Transferable[] | StructuredSerializeOptions): void {
    if (this.logged) {
      const m = message as { command: string; requestId: number };
      if (m.command === 'sort') sorts.to++;
      else loaderLog.push({ dir: 'to', kind: m.command, requestId: m.requestId });
    }
    super.postMessage(message, transfer as Transferable[]);
  }
}
globalThis.Worker = LoggedWorker;

const events: SoakEvent[] = [];
const viewer = document.getElementById('viewer')!;
for (const type of ['load', 'error', 'environment-change'])
  viewer.addEventListener(type, (e) => events.push({ type, detail: (e as CustomEvent).detail }));

/** The environment cache's keys (building ones too) and which of them are built. */
async function environmentCache(): Promise<{ keys: string[]; built: string[] }> {
  const cache = (await sharedGpu()).environments;
  return { keys: cache.keys, built: cache.keys.filter((k) => cache.has(k)) };
}

RelightViewerElement.hdriBase = '/hdri/';
RelightViewerElement.streamingPreview = true;
/** Hands the logs over and empties them, so that what the soak measures of the heap is the viewer's, not the logs'. */
function drain(): { loaderLog: LoaderMessage[]; events: SoakEvent[] } {
  return { loaderLog: loaderLog.splice(0), events: events.splice(0) };
}

Object.assign(window, { __soak: { tracker, loaderLog, sorts, events, environmentCache, drain } });
defineRelightViewer();
(window as unknown as { __defined: boolean }).__defined = true;
