// GPU memory accounting for bench pages: the tests' tracker (tests/support/gpu-memory-tracker.ts) over
// GPUDevice.prototype, so a bench and a test count the same bytes. Installed before any device exists.
import { installGpuMemoryTracker, type GpuMemoryTracker } from '../../tests/support/gpu-memory-tracker.ts';

let tracker: GpuMemoryTracker | null = null;

export function installGpuByteCounter(): void {
  tracker ??= installGpuMemoryTracker(GPUDevice.prototype);
}

/** Bytes of the buffers and textures `device` created and has not destroyed. */
export function liveGpuBytes(device: GPUDevice): number {
  return tracker?.snapshot(device).bytes ?? 0;
}

/** Formats whose texel size the tracker does not know (counted as 4 bytes). */
export function unknownGpuFormats(): string[] {
  return [...(tracker?.snapshot().unknownFormats ?? [])];
}
