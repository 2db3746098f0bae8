/// <reference lib="webworker" />
import { RelightError } from '../errors.ts';
import { decodeEnvironmentBytes, fetchEnvironment } from './environment-decode.ts';
import type { FromEnvironmentWorker, ToEnvironmentWorker } from './environment-worker-messages.ts';

/**
 * The environment worker: fetches and decodes environments (every format, the browser's image decoders included)
 * off the page's thread, and sends back the linear image with its pixel buffer transferred.
 */
const scope = self as unknown as DedicatedWorkerGlobalScope;
const running = new Map<number, AbortController>();

function reply(message: FromEnvironmentWorker, transfer: Transferable[] = []): void {
  scope.postMessage(message, transfer);
}

scope.addEventListener('message', async (event: MessageEvent<ToEnvironmentWorker>) => {
  const message = event.data;
  if (message.type === 'cancel') {
    running.get(message.id)?.abort();
    return;
  }
  const controller = new AbortController();
  running.set(message.id, controller);
  try {
    const options = { ...message.options, signal: controller.signal };
    const decoded =
      'url' in message.source
        ? await fetchEnvironment(message.source.url, options)
        : await decodeEnvironmentBytes(message.source.bytes, options);
    const image = { width: decoded.width, height: decoded.height, data: decoded.data, format: decoded.format };
    reply({ type: 'decoded', id: message.id, image }, [image.data.buffer]);
  } catch (e) {
    const error =
      e instanceof RelightError ? e : new RelightError('internal', e instanceof Error ? e.message : String(e));
    reply({ type: 'failed', id: message.id, code: error.code, message: error.message });
  } finally {
    running.delete(message.id);
  }
});
