import { describe, expect, it } from 'vitest';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { packSplats } from '../../src/loader/splat-packing.ts';
import { mortonReorder, mortonReorderInPlace } from '../../src/loader/morton-reorder.ts';
import type { PackedSplats, SplatStream } from '../../src/loader/packed-splats.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';

/**
 * The load pipeline reorders its scene in place (the wide streams by following the permutation's cycles, the narrow
 * ones by copies) to keep its memory peak down; what it gives must be, word for word, the copying reorder's result.
 */

function scene(n: number, options: Parameters<typeof gaussianProperties>[0], seed: number): PackedSplats {
  const names = gaussianProperties(options);
  const random = rng(seed);
  const rows = Array.from({ length: n }, () => randomRow(names, random));
  return packSplats(parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud);
}

/** A copy of every stream, so the in-place reorder cannot touch the scene the reference reorders. */
function cloneScene(p: PackedSplats): PackedSplats {
  const streams = Object.fromEntries(
    Object.entries(p.streams).map(([name, s]: [string, SplatStream]) => [
      name,
      { data: s.data.slice(), stride: s.stride },
    ]),
  ) as unknown as PackedSplats['streams'];
  return { ...p, streams };
}

/** Index of the first word where two streams differ (floats compared by their bits), or -1. */
function firstDifference(a: Uint32Array | Float32Array, b: Uint32Array | Float32Array): number {
  const x = new Uint32Array(a.buffer, a.byteOffset, a.length);
  const y = new Uint32Array(b.buffer, b.byteOffset, b.length);
  if (x.length !== y.length) return 0;
  for (let i = 0; i < x.length; i++) if (x[i] !== y[i]) return i;
  return -1;
}

function expectSameStreams(got: PackedSplats, want: PackedSplats): void {
  expect(Object.keys(got.streams).sort()).toEqual(Object.keys(want.streams).sort());
  for (const [name, stream] of Object.entries(want.streams) as [string, SplatStream][]) {
    const mine = got.streams[name as keyof PackedSplats['streams']]!;
    expect(mine.stride, name).toBe(stream.stride);
    expect(mine.data.constructor, name).toBe(stream.data.constructor);
    expect(firstDifference(mine.data, stream.data), name).toBe(-1);
  }
}

describe('mortonReorderInPlace', () => {
  const cases: [string, Parameters<typeof gaussianProperties>[0]][] = [
    ['3DGS, SH3 (SH stream of 23 words, records of 7)', { shRest: 45 }],
    ['Ref-Gaussian, SH1 (records of 8, SH of 5)', { shRest: 9, scales: 2, material: true }],
    ['2DGS, SH0 (records of 6, no SH stream)', { scales: 2 }],
  ];
  for (const [name, options] of cases) {
    it(`gives the copying reorder's streams word for word: ${name}`, () => {
      const packed = scene(5000, options, 3);
      const want = mortonReorder(packed);
      // The source index really moves (the scene was not already in Morton order).
      expect(want.streams.sourceIndex.data.some((v, i) => v !== i)).toBe(true);
      const input = cloneScene(packed);
      const got = mortonReorderInPlace(input);
      expect(got).toBe(input);
      expectSameStreams(got, want);
    });
  }

  it('leaves a scene already in Morton order as it is (every row a cycle of its own)', () => {
    const once = mortonReorder(scene(3000, { shRest: 24 }, 5));
    const again = mortonReorderInPlace(cloneScene(once));
    expectSameStreams(again, once);
  });
});
