// The tracker the soak and device-loss tests count GPU memory with must itself count right: bytes per format and
// mip chain, destroy(), a destroyed device, and resources dropped without destroy().
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { installGpuMemoryTracker, textureByteSize, type GpuMemoryTracker } from '../support/gpu-memory-tracker.ts';
import { createSafariLikeDevice, gpuAvailable, type SafariLikeDevice } from './dawn-device.ts';

describe('textureByteSize', () => {
  it('sums every mip level, layer and sample at the format size', () => {
    const usage = 4;
    expect(textureByteSize({ size: [256, 128], format: 'rgba16float', usage })).toBe(256 * 128 * 8);
    // 64² + 32² + 16² texels of 4 B, on 6 layers
    expect(textureByteSize({ size: [64, 64, 6], format: 'rgba8unorm', mipLevelCount: 3, usage })).toBe(
      (64 * 64 + 32 * 32 + 16 * 16) * 6 * 4,
    );
    expect(
      textureByteSize({
        size: { width: 8, height: 8, depthOrArrayLayers: 8 },
        dimension: '3d',
        format: 'r32float',
        mipLevelCount: 2,
        usage,
      }),
    ).toBe((8 * 8 * 8 + 4 * 4 * 4) * 4);
    expect(textureByteSize({ size: [10, 10], format: 'depth24plus', sampleCount: 4, usage })).toBe(10 * 10 * 4 * 4);
  });

  it('counts an unknown format at 4 B a texel and names it', () => {
    const unknown = new Set<string>();
    expect(textureByteSize({ size: [2, 2], format: 'astc-4x4-unorm', usage: 4 }, unknown)).toBe(16);
    expect([...unknown]).toEqual(['astc-4x4-unorm']);
  });
});

describe('installGpuMemoryTracker on a Dawn device', () => {
  let gpu: SafariLikeDevice | null = null;
  let tracker: GpuMemoryTracker | null = null;

  beforeAll(async () => {
    const a = await gpuAvailable();
    if (!a.ok) throw new Error(a.reason);
    gpu = await createSafariLikeDevice('gpu-memory-tracker');
    tracker = installGpuMemoryTracker(Object.getPrototypeOf(gpu.device) as object);
  });
  afterAll(() => {
    tracker?.uninstall();
    gpu?.device.destroy();
  });

  it('counts creations and destroy() calls, per device and by label', () => {
    const device = gpu!.device;
    const before = tracker!.snapshot(device);
    const a = device.createBuffer({ size: 1024, usage: GPUBufferUsage.STORAGE, label: 'splats' });
    const b = device.createBuffer({ size: 256, usage: GPUBufferUsage.UNIFORM, label: 'splats' });
    const t = device.createTexture({ size: [16, 16], format: 'rgba16float', usage: GPUTextureUsage.TEXTURE_BINDING });
    const during = tracker!.snapshot(device);
    expect(during.buffers - before.buffers).toBe(2);
    expect(during.textures - before.textures).toBe(1);
    expect(during.bytes - before.bytes).toBe(1024 + 256 + 16 * 16 * 8);
    expect(tracker!.byLabel(device).find((g) => g.label === 'splats')).toEqual({
      label: 'splats',
      kind: 'buffer',
      count: 2,
      bytes: 1280,
    });
    a.destroy();
    t.destroy();
    expect(tracker!.snapshot(device).bytes - before.bytes).toBe(256);
    b.destroy();
    b.destroy(); // a second destroy() is legal WebGPU and must not count twice
    expect(tracker!.snapshot(device)).toMatchObject({ buffers: before.buffers, bytes: before.bytes });
  });

  it('releases everything of a destroyed device, and only of that device', async () => {
    const other = await createSafariLikeDevice('gpu-memory-tracker-2');
    other.device.createBuffer({ size: 4096, usage: GPUBufferUsage.STORAGE });
    const kept = gpu!.device.createBuffer({ size: 512, usage: GPUBufferUsage.STORAGE });
    const all = tracker!.snapshot().bytes;
    expect(tracker!.snapshot(other.device).bytes).toBe(4096);
    other.device.destroy();
    expect(tracker!.snapshot(other.device).bytes).toBe(0);
    expect(tracker!.snapshot().bytes).toBe(all - 4096);
    kept.destroy();
  });
});
