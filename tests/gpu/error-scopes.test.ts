import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from './dawn-device.ts';
import { captureGpuErrors, withGpuErrorScopes } from '../../src/gpu/error-scopes.ts';
import { isRelightError } from '../../src/errors.ts';

// Protects the scopes around a stage's GPU work (src/gpu/error-scopes.ts) on Dawn: a genuine validation error inside
// becomes gpu-validation with the stage named and the result released; clean work gives no fault; a throw inside
// closes both scopes, so a later stage's scopes still catch its own errors and nothing leaks to the next.
let device: GPUDevice;
let uncaptured: string[] = [];

beforeAll(async () => {
  device = (await createSafariLikeDevice('error-scopes test')).device;
  device.addEventListener('uncapturederror', (e) => uncaptured.push((e as GPUUncapturedErrorEvent).error.message));
});
afterAll(() => device?.destroy());

/** A storage buffer past maxBufferSize: a validation error, allocated nowhere. */
const oversized = () =>
  device.createBuffer({ label: 'oversized', size: device.limits.maxBufferSize * 4, usage: GPUBufferUsage.STORAGE });

describe('GPU error scopes', () => {
  it('a buffer past maxBufferSize inside the scopes is gpu-validation, named by stage, and released', async () => {
    uncaptured = [];
    const released: unknown[] = [];
    const error = await withGpuErrorScopes(device, 'scene upload', oversized, (b) => released.push(b)).then(
      () => null,
      (e: unknown) => e,
    );
    expect(isRelightError(error) && error.code).toBe('gpu-validation');
    expect((error as Error).message).toMatch(/^scene upload: the GPU rejected the work \(\S/);
    expect(released).toHaveLength(1);
    await device.queue.onSubmittedWorkDone();
    expect(uncaptured).toEqual([]);
  });

  it('clean work gives no fault and its result', async () => {
    const { value, fault } = captureGpuErrors(device, 'clean', () =>
      device.createBuffer({ size: 64, usage: GPUBufferUsage.STORAGE }),
    );
    expect(await fault).toBeNull();
    expect(value.size).toBe(64);
    value.destroy();
  });

  it('a throw inside closes both scopes: the next stage catches only its own error', async () => {
    uncaptured = [];
    expect(() =>
      captureGpuErrors(device, 'throwing', () => {
        throw new Error('thrown');
      }),
    ).toThrow('thrown');
    const next = captureGpuErrors(device, 'next', () => 1);
    expect(await next.fault).toBeNull();
    // With the scopes balanced, an error outside any stage is the device's uncaptured one.
    oversized();
    await device.queue.onSubmittedWorkDone();
    await new Promise((resolve) => setTimeout(resolve, 50));
    expect(uncaptured).toHaveLength(1);
  });
});
