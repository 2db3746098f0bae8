import { RelightError } from '../errors.ts';

/**
 * WebGPU reports a failed allocation or a call it rejects asynchronously, as an error in the innermost error scope
 * (or as an `uncapturederror` event where none is open): https://www.w3.org/TR/webgpu/#error-scopes. These helpers
 * wrap one stage of GPU work (a scene upload, an environment build) in an out-of-memory and a validation scope, and
 * turn what they caught into a typed RelightError.
 */

/**
 * The RelightError for a WebGPU error met during `stage` ("scene upload", "environment build"); `outOfMemory`: an
 * out-of-memory scope caught it, else a validation one.
 */
export function gpuFault(error: GPUError, stage: string, outOfMemory: boolean): RelightError {
  const what = outOfMemory ? 'ran out of memory' : 'rejected the work';
  const detail = error.message.trim() || error.constructor.name;
  return new RelightError(
    outOfMemory ? 'gpu-out-of-memory' : 'gpu-validation',
    `${stage}: the GPU ${what} (${detail})`,
  );
}

/**
 * Runs `make` inside an out-of-memory and a validation scope and returns its result at once, with `fault`: what the
 * GPU reported about that work once it has checked it (null: nothing). `make` must make only synchronous GPU calls:
 * scopes belong to the device, not to an async call chain, so other work of the page interleaved with an await
 * would land in them. A throw of `make` closes the scopes and is rethrown as it is.
 */
export function captureGpuErrors<T>(
  device: GPUDevice,
  stage: string,
  make: () => T,
): { value: T; fault: Promise<RelightError | null> } {
  device.pushErrorScope('out-of-memory');
  device.pushErrorScope('validation');
  let value: T;
  try {
    value = make();
  } catch (e) {
    void device.popErrorScope().catch(() => null);
    void device.popErrorScope().catch(() => null);
    throw e;
  }
  // A lost device rejects the pops: nothing was caught, and the loss has its own path.
  const validation = device.popErrorScope().catch(() => null);
  const memory = device.popErrorScope().catch(() => null);
  const fault = Promise.all([memory, validation]).then(([outOfMemory, rejected]) => {
    if (outOfMemory) return gpuFault(outOfMemory, stage, true);
    return rejected ? gpuFault(rejected, stage, false) : null;
  });
  return { value, fault };
}

/**
 * captureGpuErrors, resolving with `make`'s result once the GPU found nothing wrong with it; otherwise `release`
 * frees the result and the promise rejects with gpu-out-of-memory or gpu-validation.
 */
export async function withGpuErrorScopes<T>(
  device: GPUDevice,
  stage: string,
  make: () => T,
  release: (value: T) => void,
): Promise<T> {
  const { value, fault } = captureGpuErrors(device, stage, make);
  const error = await fault;
  if (error) {
    release(value);
    throw error;
  }
  return value;
}

/** The RelightError for an error no scope caught (the device's `uncapturederror` event): a frame's, most likely. */
export function uncapturedGpuFault(error: GPUError): RelightError {
  const oom = typeof GPUOutOfMemoryError !== 'undefined' && error instanceof GPUOutOfMemoryError;
  return gpuFault(error, 'drawing', oom);
}
