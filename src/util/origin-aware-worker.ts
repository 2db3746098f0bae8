import { RelightError } from '../errors.ts';

// Shared by the loader's worker and the environment decoder's worker: both are bundled next to the library, which
// a shop may load from a CDN, another origin than the page's.

/**
 * A module Worker class that starts a cross-origin script (the library on a CDN) through a same-origin
 * blob module importing it, since browsers only start workers from same-origin or blob URLs. The CDN must
 * serve the script with CORS, as CDNs do. Built on first use: Node has no global Worker.
 */
let originAwareWorker: (new (url: URL, options: WorkerOptions) => Worker) | null = null;
export function originAwareWorkerClass(): new (url: URL, options: WorkerOptions) => Worker {
  if (originAwareWorker) return originAwareWorker;
  if (typeof globalThis.Worker !== 'function') {
    throw new RelightError('worker-unavailable', 'this environment has no Web Worker');
  }
  originAwareWorker = class OriginAwareWorker extends globalThis.Worker {
    constructor(url: URL, options: WorkerOptions) {
      const location = globalThis.location;
      if (!location || url.origin === location.origin || url.protocol === 'blob:' || url.protocol === 'data:') {
        super(url, options);
        return;
      }
      const bootstrap = new Blob([`import ${JSON.stringify(url.href)};\n`], { type: 'text/javascript' });
      const blobUrl = URL.createObjectURL(bootstrap);
      super(blobUrl, { ...options, type: 'module' });
      // The worker has fetched the bootstrap once it runs; the URL is not needed after that.
      setTimeout(() => URL.revokeObjectURL(blobUrl), 10_000);
    }
  };
  return originAwareWorker;
}
