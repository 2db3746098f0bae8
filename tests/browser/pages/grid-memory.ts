// Page script for tests/browser/element-grid-memory.test.ts: the tracker first, then the grid demo itself, and the
// highest live GPU bytes seen at any animation frame while the twelve viewers load.
import { installGpuMemoryTracker } from '../../support/gpu-memory-tracker.ts';
import { sharedGpu } from '../../../src/viewer/shared-gpu.ts';

const tracker = installGpuMemoryTracker(GPUDevice.prototype);
const peak = { bytes: 0, buffers: 0, textures: 0 };
const watch = () => {
  const now = tracker.snapshot();
  if (now.bytes > peak.bytes) Object.assign(peak, { bytes: now.bytes, buffers: now.buffers, textures: now.textures });
  requestAnimationFrame(watch);
};
requestAnimationFrame(watch);

/** The shared environment cache: its entries and the bytes it counts them at. */
async function environmentCache(): Promise<{ keys: string[]; bytes: number }> {
  const cache = (await sharedGpu()).environments;
  return { keys: cache.keys, bytes: cache.bytes };
}

/** Each viewer's splats once loaded, and the errors any fired. */
const loaded: number[] = [];
const errors: unknown[] = [];

// The demo names its scenes relative to the page (scenes/…), as grid.html sits at the site's root: so does this
// page's address from here on (the viewer resolves a scene against the document's location).
history.replaceState(null, '', `/${location.search}`);
await import('../../../demo/grid.ts');
// The viewers exist now and none has loaded yet: their loads start once they are connected and started.
const viewers = [...document.querySelectorAll('relight-viewer')] as unknown as (HTMLElement & {
  ready: Promise<void>;
})[];
const allReady = Promise.all(
  viewers.map(
    (v, i) =>
      new Promise<void>((resolve) => {
        v.addEventListener('error', (e) => {
          errors.push((e as unknown as CustomEvent).detail);
          resolve();
        });
        v.addEventListener('load', (e) => {
          loaded[i] = (e as CustomEvent<{ splats: number }>).detail.splats;
          console.log(`viewer ${i}: ${loaded[i]} splats loaded at ${Math.round(performance.now())} ms`);
          v.ready.then(resolve, resolve);
        });
      }),
  ),
);
Object.assign(window, { __grid: { tracker, peak, environmentCache, loaded, errors, count: viewers.length, allReady } });
