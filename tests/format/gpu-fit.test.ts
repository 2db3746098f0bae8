import { describe, expect, it } from 'vitest';
import {
  maxSplatsThatFit,
  maxStreamBytes,
  sceneBuffers,
  sceneFitProblem,
  shDegreeThatFits,
  type BufferLimits,
} from '../../src/format/gpu-fit.ts';
import { SPEC_DEFAULT_LIMITS } from '../../src/gpu/safari-like.ts';

// Protects the check that runs before a scene is allocated: its buffers against the device's maxBufferSize and
// maxStorageBufferBindingSize. Safari (iPhone) has the spec defaults: 256 MiB per buffer, 128 MiB per storage binding.
const SAFARI: BufferLimits = {
  maxBufferSize: SPEC_DEFAULT_LIMITS.maxBufferSize,
  maxStorageBufferBindingSize: SPEC_DEFAULT_LIMITS.maxStorageBufferBindingSize,
};
const MIB = 1024 * 1024;

// Bytes per splat re-derived here from the layout's description (src/format/splat-layout.ts): 3DGS records are 7
// u32 words, Ref-Gaussian 8, 2DGS 6; the SH stream holds 3·((d+1)²−1) f16 halves, padded to whole words.
const shStreamBytes = (d: number) => 4 * Math.ceil((3 * ((d + 1) ** 2 - 1)) / 2);

describe('gpu-fit: scene buffers against device limits', () => {
  it('uses the storage binding limit (128 MiB) on Safari, the smaller of the two', () => {
    expect(maxStreamBytes(SAFARI)).toBe(128 * MIB);
    expect(shStreamBytes(3)).toBe(92);
    expect(shStreamBytes(2)).toBe(48);
    expect(shStreamBytes(1)).toBe(20);
  });

  it('SH3 3DGS stops fitting Safari at 1,458,889 splats: the SH stream (92 B/splat) passes 128 MiB', () => {
    expect(maxSplatsThatFit('3dgs', 3, SAFARI)).toBe(1_458_888);
    expect(sceneFitProblem('3dgs', 1_458_888, 3, SAFARI)).toBeNull();
    const problem = sceneFitProblem('3dgs', 1_458_889, 3, SAFARI);
    expect(problem).toContain('shRest buffer of 134217788 bytes');
    expect(problem).toContain('storage binding limit of 134217728');
  });

  it('SH2 fits up to 2,796,202 splats (48 B/splat), SH1 and SH0 up to what the records allow', () => {
    expect(maxSplatsThatFit('3dgs', 2, SAFARI)).toBe(2_796_202);
    expect(sceneFitProblem('3dgs', 2_796_203, 2, SAFARI)).toContain('shRest');
    // SH1's 20 B/splat is less than a 3DGS record's 28 B: the records bound it, as at SH0.
    expect(maxSplatsThatFit('3dgs', 1, SAFARI)).toBe(4_793_490);
    expect(maxSplatsThatFit('3dgs', 0, SAFARI)).toBe(4_793_490);
    expect(sceneFitProblem('3dgs', 4_793_491, 1, SAFARI)).toContain('records buffer of 134217748 bytes');
    expect(maxSplatsThatFit('ref-gaussian', 0, SAFARI)).toBe(4_194_304);
    expect(maxSplatsThatFit('2dgs', 0, SAFARI)).toBe(5_592_405);
  });

  it('lists every buffer SplatBuffers makes, sized from the layout', () => {
    expect(sceneBuffers('ref-gaussian', 10, 0)).toEqual([
      { name: 'records', bytes: 320, storage: true },
      { name: 'order', bytes: 40, storage: true },
      { name: 'quantization', bytes: 32, storage: false },
    ]);
    expect(sceneBuffers('3dgs', 10, 3).map((b) => b.bytes)).toEqual([280, 920, 40, 32]);
  });

  it('a larger device (Chromium on a desktop GPU: 2 GiB buffers and bindings) fits SH3 to 23.3M splats', () => {
    const desktop: BufferLimits = { maxBufferSize: 2 ** 31, maxStorageBufferBindingSize: 2 ** 31 - 4 };
    expect(maxSplatsThatFit('3dgs', 3, desktop)).toBe(Math.floor((2 ** 31 - 4) / 92));
    expect(sceneFitProblem('3dgs', 20_000_000, 3, desktop)).toBeNull();
  });

  it('drops SH bands, highest first, until the SH stream fits', () => {
    const bytes = maxStreamBytes(SAFARI);
    expect(shDegreeThatFits(1_458_888, 3, bytes)).toBe(3);
    expect(shDegreeThatFits(1_458_889, 3, bytes)).toBe(2);
    expect(shDegreeThatFits(2_796_203, 3, bytes)).toBe(1);
    expect(shDegreeThatFits(6_710_887, 3, bytes)).toBe(0);
    expect(shDegreeThatFits(5_000_000, 1, bytes)).toBe(1);
    expect(shDegreeThatFits(100, 2, bytes)).toBe(2);
  });
});
