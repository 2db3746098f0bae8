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

/** Told when a provider's device is lost: the words the browser gave, and the device that went. */
export type GpuLostListener = (reason: string, device: GPUDevice) => void;

/** A device shared by every viewer that asks for it, made again after a loss (sharedGpu is the page's). */
export interface GpuProvider {
  /** The live device (requested on first use, and again after a loss). */
  shared(): Promise<SharedGpu>;
  /** Calls `listener` when the device is lost; returns the unsubscribe. */
  onLost(listener: GpuLostListener): () => void;
}

/**
 * A provider over `request` (which opens a device and names its canvas format). On a loss it forgets the device
 * (the next shared() requests a new one), tells the listeners, then empties its environment cache, so that nothing
 * built on the old device outlives it in JS.
 */
export function createGpuProvider(
  request: () => Promise<{ device: GPUDevice; format: GPUTextureFormat }>,
): GpuProvider {
  let current: Promise<SharedGpu> | null = null;
  const lostListeners = new Set<GpuLostListener>();
  const create = async (): Promise<SharedGpu> => {
    const { device, format } = await request();
    const shared: SharedGpu = {
      device,
      format,
      environments: new ResourceCache<BuiltEnvironment>(ENVIRONMENT_CACHE_SIZE, destroyEnvironment, {
        maxBytes: ENVIRONMENT_CACHE_BYTES,
        sizeOf: environmentBytes,
      }),
    };
    // The shared device is never destroyed on purpose, so any loss (reason 'destroyed' included: a page script or
    // the browser tearing it down) is one the viewers must recover from.
    void device.lost.then((info) => {
      if (resolved === shared) current = null;
      const reason = info.message || `the GPU device was lost (${info.reason})`;
      for (const listener of [...lostListeners]) listener(reason, device);
      // After the viewers gave back what they held: builds still in flight are released to it when they end.
      shared.environments.clear();
    });
    resolved = shared;
    return shared;
  };
  let resolved: SharedGpu | null = null;
  return {
    shared() {
      current ??= create().catch((e: unknown) => {
        current = null;
        throw e;
      });
      return current;
    },
    onLost(listener) {
      lostListeners.add(listener);
      return () => lostListeners.delete(listener);
    },
  };
}

const page = createGpuProvider(async () => {
  const gpu = (globalThis.navigator as Navigator | undefined)?.gpu;
  if (!gpu) throw new RelightError('webgpu-unavailable', 'this browser has no WebGPU (navigator.gpu is missing)');
  const adapter = await gpu.requestAdapter();
  if (!adapter) throw new RelightError('webgpu-unavailable', 'WebGPU is present but gave no adapter');
  const device = await adapter.requestDevice(safariLikeDeviceDescriptor('relight-viewer'));
  return { device, format: gpu.getPreferredCanvasFormat() };
});

/** The page's device, shared by every viewer on it. */
export function sharedGpu(): Promise<SharedGpu> {
  return page.shared();
}

/** Calls `listener` when the page's shared device is lost; returns the unsubscribe. */
export function onGpuLost(listener: GpuLostListener): () => void {
  return page.onLost(listener);
}
