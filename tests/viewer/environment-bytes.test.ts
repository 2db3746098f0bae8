// What the environment cache's byte budget counts an environment at (src/viewer/environment-bytes.ts) must be what
// it holds on the GPU: checked against the GPU memory tracker (tests/support/gpu-memory-tracker.ts, its own size
// table) around real builds on Dawn, for each profile with and without the sky.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  buildEnvironment,
  destroyEnvironment,
  type EnvironmentNeed,
  type EnvironmentQuality,
} from '../../src/viewer/environment-source.ts';
import { environmentBytes } from '../../src/viewer/environment-bytes.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { installGpuMemoryTracker, type GpuMemoryTracker } from '../support/gpu-memory-tracker.ts';
import { createSafariLikeDevice, type SafariLikeDevice } from '../gpu/dawn-device.ts';

/** A 64 × 32 sky: bright upper half, dim lower half. */
function image(): HdrImage {
  const width = 64;
  const height = 32;
  const data = new Float32Array(width * height * 3);
  for (let i = 0; i < width * height; i++) data.fill(i < (width * height) / 2 ? 1.5 : 0.1, i * 3, i * 3 + 3);
  return { width, height, data };
}

describe('environmentBytes', () => {
  let gpu: SafariLikeDevice | null = null;
  let tracker: GpuMemoryTracker | null = null;

  beforeAll(async () => {
    gpu = await createSafariLikeDevice('environment bytes');
    tracker = installGpuMemoryTracker(Object.getPrototypeOf(gpu.device) as object);
  }, 60_000);
  afterAll(() => {
    tracker?.uninstall();
    gpu?.device.destroy();
  });

  // The studio profile's quick build ('preview'): the full one takes minutes on a software rasteriser, and both keep
  // the same kinds of texture.
  const needs: [string, EnvironmentNeed, EnvironmentQuality][] = [
    ['reference maps', { relit: true, mode: 'reference', sky: false }, 'final'],
    ['reference maps and sky', { relit: true, mode: 'reference', sky: true }, 'final'],
    ['studio maps and sky', { relit: true, mode: 'studio', sky: true }, 'preview'],
    ['sky alone', { relit: false, mode: 'reference', sky: true }, 'final'],
  ];
  it.each(needs)(
    'counts %s at the bytes the build leaves live',
    async (_, need, quality) => {
      const device = gpu!.device;
      // A first build makes what the device shares between environments (the BRDF LUT) and the pipelines.
      destroyEnvironment(await buildEnvironment(device, image(), need, quality));
      await device.queue.onSubmittedWorkDone();
      const before = tracker!.snapshot(device).bytes;
      const env = await buildEnvironment(device, image(), need, quality);
      // Scratch textures of the build go once the GPU is done with them.
      await device.queue.onSubmittedWorkDone();
      await new Promise((r) => setTimeout(r, 0));
      const held = tracker!.snapshot(device).bytes - before;
      expect(held).toBeGreaterThan(0);
      expect(environmentBytes(env)).toBe(held);
      destroyEnvironment(env);
      expect(tracker!.snapshot(device).bytes).toBe(before);
    },
    120_000,
  );
});
