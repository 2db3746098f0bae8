import { describe, expect, it } from 'vitest';
import {
  DEVICE_MEMORY_SHARE,
  LOAD_PEAK_BYTES_PER_SPLAT,
  defaultMaxSplats,
  splatBudget,
} from '../../src/viewer/splat-budget.ts';
import { SPEC_DEFAULT_LIMITS } from '../../src/gpu/safari-like.ts';

// Protects the default splat budget's rule (docs/RELIABILITY.md, "GPU faults and device limits") and the page's
// max-splats / max-sh-degree taking its place.
const SAFARI = {
  maxBufferSize: SPEC_DEFAULT_LIMITS.maxBufferSize,
  maxStorageBufferBindingSize: SPEC_DEFAULT_LIMITS.maxStorageBufferBindingSize,
};
const DESKTOP = { maxBufferSize: 2 ** 32, maxStorageBufferBindingSize: 2 ** 32 };

describe('splat budget', () => {
  it('without navigator.deviceMemory (Safari), the device limits alone: 2DGS records (24 B) in 128 MiB', () => {
    expect(defaultMaxSplats(SAFARI, undefined)).toBe(Math.floor((128 * 2 ** 20) / 24));
    expect(defaultMaxSplats(SAFARI, undefined)).toBe(5_592_405);
  });

  it('a large device is held to the readers’ hostile-file guard of 16M splats', () => {
    expect(defaultMaxSplats(DESKTOP, undefined)).toBe(16 * 1024 * 1024);
  });

  it('navigator.deviceMemory: a quarter of it at 300 B/splat of load peak', () => {
    expect(DEVICE_MEMORY_SHARE).toBe(0.25);
    expect(LOAD_PEAK_BYTES_PER_SPLAT).toBe(300);
    // 4 GiB: 1 GiB for the load, 3,579,139 splats at 300 B.
    expect(defaultMaxSplats(SAFARI, 4)).toBe(3_579_139);
    expect(defaultMaxSplats(SAFARI, 2)).toBe(1_789_569);
    expect(defaultMaxSplats(SAFARI, 0.5)).toBe(447_392);
    // 8 GiB (Chrome's cap) is past Safari-sized limits: the limits decide.
    expect(defaultMaxSplats(SAFARI, 8)).toBe(5_592_405);
    expect(defaultMaxSplats(DESKTOP, 8)).toBe(7_158_278);
    // A value that is no memory size is ignored.
    expect(defaultMaxSplats(SAFARI, Number.NaN)).toBe(5_592_405);
    expect(defaultMaxSplats(SAFARI, 0)).toBe(5_592_405);
  });

  it('the page’s max-splats and max-sh-degree replace the defaults; the stream bound stays the device’s', () => {
    expect(splatBudget({ maxSplats: null, maxShDegree: null }, SAFARI, 2)).toEqual({
      maxSplats: 1_789_569,
      maxShDegree: 3,
      maxStreamBytes: 128 * 2 ** 20,
      maxSplatsSource: 'device',
    });
    expect(splatBudget({ maxSplats: 50_000_000, maxShDegree: 1 }, SAFARI, 2)).toEqual({
      maxSplats: 50_000_000,
      maxShDegree: 1,
      maxStreamBytes: 128 * 2 ** 20,
      maxSplatsSource: 'page',
    });
  });
});
