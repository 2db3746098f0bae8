/// <reference lib="webworker" />
// Module worker entry: parses and packs PLYs and depth-sorts the current scene (protocol: messages.ts).
import { LoaderWorkerCore } from './loader-worker-core.ts';
import type { ToWorker } from './messages.ts';

const scope = self as unknown as DedicatedWorkerGlobalScope;
const core = new LoaderWorkerCore((message, transfer) => scope.postMessage(message, transfer));
scope.addEventListener('message', (event: MessageEvent<ToWorker>) => {
  void core.handle(event.data);
});
