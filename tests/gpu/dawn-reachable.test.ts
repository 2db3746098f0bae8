// Proves WebGPU is reachable from Node through Dawn: a Safari-like device
// (no features, default limits) runs a compute dispatch whose output is read
// back with mapAsync and compared exactly.

import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice, formatAdapterInfo, gpuAvailable, type SafariLikeDevice } from './dawn-device.ts';
import { runSmokeKernel, safariLikeProblems, smokeExpected } from './webgpu-common.ts';

describe('WebGPU through Dawn in Node', () => {
  let gpu: SafariLikeDevice | null = null;

  beforeAll(async () => {
    const a = await gpuAvailable();
    // Fail (not skip): in CI the GPU must be there, and the reason says what is missing.
    if (!a.ok) throw new Error(a.reason);
    gpu = await createSafariLikeDevice('dawn-reachable');
    console.log(`[dawn] adapter: ${formatAdapterInfo(gpu.adapterInfo)}`);
  });

  afterAll(() => {
    gpu?.device.destroy();
  });

  it('gets a Safari-like device (no features beyond core, spec-default limits)', () => {
    const { device, adapterInfo } = gpu!;
    expect(adapterInfo.vendor.length + adapterInfo.architecture.length).toBeGreaterThan(0);
    expect(safariLikeProblems(device)).toEqual([]);
    expect(device.features.has('float32-filterable')).toBe(false);
    expect(device.features.has('subgroups')).toBe(false);
    expect(device.limits.maxColorAttachmentBytesPerSample).toBe(32);
    expect(device.limits.maxComputeWorkgroupStorageSize).toBe(16384);
    expect(device.limits.maxStorageBufferBindingSize).toBe(134217728);
  });

  it('runs a compute dispatch and reads back exact values', async () => {
    const got = await runSmokeKernel(gpu!.device);
    const want = smokeExpected();
    expect(got.u32).toEqual(want.u32);
    expect(got.f32).toEqual(want.f32);
  });
});
