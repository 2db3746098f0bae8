import { RelightError } from '../errors.ts';
import { safariLikeDeviceDescriptor } from '../gpu/safari-like.ts';
import { ResourceCache } from './resource-cache.ts';
import { destroyEnvironment, type BuiltEnvironment } from './environment-source.ts';
import { environmentBytes } from './environment-bytes.ts';

/**
 * One GPUDevice for every viewer of the page (a product grid must not open a device per tile), requested with
 * nothing beyond what Safari on iPhone has, and the environment cache that lives on it. When the device is lost
 * (iOS drops it under memory pressure), the next shared() makes a new one; viewers listen with onLost and rebuild.
 */
export interface SharedGpu {
  readonly device: GPUDevice;
  readonly format: GPUTextureFormat;
  readonly environments: ResourceCache<BuiltEnvironment>;
}

/** Built environments kept per device (the one on screen in each viewer, plus this many idle ones at most). */
export const ENVIRONMENT_CACHE_SIZE = 4;

/**
 * The GPU bytes the cached environments may hold together (src/viewer/environment-bytes.ts): idle ones are let go,
 * least recently used first, past it. Four studio environments without a sky (6 MiB each) stay under it and the
 * count binds; the sky of a large HDR is what a count alone let grow (an 8K one is 256 MiB): docs/RELIABILITY.md.
 */
export const ENVIRONMENT_CACHE_BYTES = 64 * 1024 * 1024;

let current: Promise<SharedGpu> | null = null;
const lostListeners = new Set<(reason: string) => void>();

export function sharedGpu(): Promise<SharedGpu> {
  current ??= create().catch((e: unknown) => {
    current = null;
    throw e;
  });
  return current;
}

async function create(): Promise<SharedGpu> {
  const gpu = (globalThis.navigator as Navigator | undefined)?.gpu;
  if (!gpu) throw new RelightError('webgpu-unavailable', 'this browser has no WebGPU (navigator.gpu is missing)');
  const adapter = await gpu.requestAdapter();
  if (!adapter) throw new RelightError('webgpu-unavailable', 'WebGPU is present but gave no adapter');
  const device = await adapter.requestDevice(safariLikeDeviceDescriptor('relight-viewer'));
  const shared: SharedGpu = {
    device,
    format: gpu.getPreferredCanvasFormat(),
    environments: new ResourceCache<BuiltEnvironment>(ENVIRONMENT_CACHE_SIZE, destroyEnvironment, {
      maxBytes: ENVIRONMENT_CACHE_BYTES,
      sizeOf: environmentBytes,
    }),
  };
  // The shared device is never destroyed on purpose, so any loss (reason 'destroyed' included: a page script or
  // the browser tearing it down) is one the viewers must recover from.
  void device.lost.then((info) => {
    if (shared === lastResolved) current = null;
    for (const listener of [...lostListeners]) listener(info.message || `the GPU device was lost (${info.reason})`);
  });
  lastResolved = shared;
  return shared;
}
let lastResolved: SharedGpu | null = null;

/** Calls `listener` when the shared device is lost (not when destroyed on purpose); returns the unsubscribe. */
export function onGpuLost(listener: (reason: string) => void): () => void {
  lostListeners.add(listener);
  return () => lostListeners.delete(listener);
}
