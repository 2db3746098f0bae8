// The scene box the framing, the snapshot crop and getDimensions() read (src/loader/robust-bounds.ts): exact for
// captures without strays, and not blown up by a few floaters far out.
import { describe, expect, it } from 'vitest';
import { robustBounds } from '../../src/loader/robust-bounds.ts';

/** A seeded uniform generator (mulberry32), so every run sees the same cloud. */
function random(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = Math.imul(a ^ (a >>> 15), 1 | a);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** `n` centres, normally distributed per axis with the given σ about `mean` (Box–Muller). */
function gaussianCloud(n: number, mean: number[], sigma: number[], seed = 1): Float32Array {
  const rand = random(seed);
  const c = new Float32Array(n * 3);
  for (let i = 0; i < n * 3; i++) {
    const g = Math.sqrt(-2 * Math.log(1 - rand())) * Math.cos(2 * Math.PI * rand());
    c[i] = mean[i % 3] + sigma[i % 3] * g;
  }
  return c;
}

/** The plain min/max box, computed on its own. */
function fullBox(c: Float32Array): { min: number[]; max: number[] } {
  const min = [Infinity, Infinity, Infinity],
    max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < c.length; i++) {
    min[i % 3] = Math.min(min[i % 3], c[i]);
    max[i % 3] = Math.max(max[i % 3], c[i]);
  }
  return { min, max };
}

describe('robustBounds', () => {
  it('is the exact min/max box of a cloud without strays (Gaussian tails, a uniform box, a flat sheet)', () => {
    const gauss = gaussianCloud(200_000, [1, -2, 0.5], [0.3, 1, 0.05]);
    expect(robustBounds(gauss)).toEqual(fullBox(gauss));
    const rand = random(7);
    const box = Float32Array.from({ length: 30_000 }, (_, i) => (i % 3 === 1 ? 4 : 1) * rand());
    expect(robustBounds(box)).toEqual(fullBox(box));
    // A flat sheet (z = 0) with a small object standing on it: the object stays in.
    const sheet = new Float32Array(3 * 10_000);
    for (let i = 0; i < 10_000; i++) {
      sheet[i * 3] = rand() * 2 - 1;
      sheet[i * 3 + 1] = rand() * 2 - 1;
      sheet[i * 3 + 2] = i < 150 ? rand() * 0.5 : 0;
    }
    expect(robustBounds(sheet)).toEqual(fullBox(sheet));
  });

  it('leaves out a few splats far from the rest, on any axis, and non-finite centres', () => {
    const n = 50_000;
    const core = gaussianCloud(n, [0, 0, 0], [1, 1, 1], 3);
    const withStrays = new Float32Array((n + 4) * 3);
    withStrays.set(core);
    withStrays.set([500, 0, 0, 0, -900, 0, 3, 2, 1e5, Number.NaN, 0, 0], n * 3);
    const got = robustBounds(withStrays);
    expect(got).toEqual(fullBox(core));
    for (let a = 0; a < 3; a++) expect(got.max[a] - got.min[a]).toBeLessThan(12);
  });

  it('keeps an object of two far-apart halves whole, and gives a zero box for no finite centre', () => {
    // Two clusters 10 apart, each of σ 0.5: the core spans both, so neither is a stray.
    const a = gaussianCloud(5_000, [-5, 0, 0], [0.5, 0.5, 0.5], 4);
    const b = gaussianCloud(5_000, [5, 0, 0], [0.5, 0.5, 0.5], 5);
    const both = new Float32Array(a.length + b.length);
    both.set(a);
    both.set(b, a.length);
    expect(robustBounds(both)).toEqual(fullBox(both));
    expect(robustBounds(new Float32Array([Number.NaN, 0, 0]))).toEqual({ min: [0, 0, 0], max: [0, 0, 0] });
    expect(robustBounds(new Float32Array(0))).toEqual({ min: [0, 0, 0], max: [0, 0, 0] });
  });
});
