import { RelightError } from '../errors.ts';
import type { DecodedEnvironment, EnvironmentDecodeOptions } from './environment-decode.ts';
import { originAwareWorkerClass } from '../util/origin-aware-worker.ts';
import type { FromEnvironmentWorker, ToEnvironmentWorker } from './environment-worker-messages.ts';

/**
 * Decodes environments in a worker of their own where the platform has Workers (a page), so that a large photo
 * or EXR never stalls the page's frames; in this thread otherwise (Node, or a page whose policy refuses the worker).
 * The loader worker is not used: it belongs to the loader room, which knows nothing of ibl, and a scene load
 * should not queue behind an environment (or the other way round).
 */

type Pending = {
  readonly message: Extract<ToEnvironmentWorker, { type: 'decode' }>;
  readonly resolve: (image: DecodedEnvironment) => void;
  readonly reject: (e: unknown) => void;
};

let worker: Worker | null = null;
let workerFailed = false;
let nextId = 1;
const pending = new Map<number, Pending>();

/** The decoders in this thread, loaded on first use: a page that has the worker never loads them twice. */
async function inThread(
  source: { url: string } | { bytes: Uint8Array },
  options: EnvironmentDecodeOptions,
): Promise<DecodedEnvironment> {
  const { decodeEnvironmentBytes, fetchEnvironment } = await import('./environment-decode.ts');
  return 'url' in source ? fetchEnvironment(source.url, options) : decodeEnvironmentBytes(source.bytes, options);
}

function startWorker(): Worker | null {
  if (worker || workerFailed) return worker;
  if (typeof Worker !== 'function' || typeof location === 'undefined') return null;
  try {
    // Shadowed so that Vite's `new Worker(new URL(…, import.meta.url))` pattern also starts from a CDN.
    const Worker = originAwareWorkerClass();
    worker = new Worker(new URL('./environment-worker.ts', import.meta.url), {
      type: 'module',
      name: 'relight-environment',
    });
  } catch {
    // A Content-Security-Policy without worker-src for the script or blob: URLs: decode here instead.
    workerFailed = true;
    return null;
  }
  worker.addEventListener('message', (event: MessageEvent<FromEnvironmentWorker>) => {
    const m = event.data;
    const p = pending.get(m.id);
    if (!p) return;
    pending.delete(m.id);
    if (m.type === 'decoded') p.resolve(m.image);
    else p.reject(new RelightError(m.code, m.message));
  });
  worker.addEventListener('error', () => {
    // The worker script did not load or crashed: stop using it and finish what it held in this thread.
    workerFailed = true;
    worker?.terminate();
    worker = null;
    for (const [id, p] of pending) {
      pending.delete(id);
      inThread(p.message.source, p.message.options).then(p.resolve, p.reject);
    }
  });
  return worker;
}

/** Fetches (a URL, resolved against the document) or decodes (bytes, copied) one environment to linear RGB. */
export function decodeEnvironmentOffThread(
  source: { readonly url: string } | { readonly bytes: Uint8Array },
  options: EnvironmentDecodeOptions = {},
): Promise<DecodedEnvironment> {
  const { signal, ...rest } = options;
  if (signal?.aborted) return Promise.reject(new RelightError('aborted', 'load cancelled by a newer request'));
  const w = startWorker();
  if (!w) return inThread(source, options);
  const id = nextId++;
  const resolved = 'url' in source ? { url: new URL(source.url, location.href).href } : source;
  const message = { type: 'decode', id, source: resolved, options: rest } as const;
  return new Promise<DecodedEnvironment>((resolve, reject) => {
    pending.set(id, { message, resolve, reject });
    signal?.addEventListener(
      'abort',
      () => {
        if (!pending.delete(id)) return;
        worker?.postMessage({ type: 'cancel', id } satisfies ToEnvironmentWorker);
        reject(new RelightError('aborted', 'load cancelled by a newer request'));
      },
      { once: true },
    );
    w.postMessage(message satisfies ToEnvironmentWorker);
  });
}
