import { describe, expect, it } from 'vitest';
import { mat4 } from 'gl-matrix';
import { DepthSorter, orderErrorFraction, viewDepth } from '../../src/loader/depth-sort.ts';
import { RadixSorter } from '../../src/loader/radix-sort.ts';
import { rng } from '../helpers/ply-writer.ts';

function randomCenters(n: number, seed: number): Float32Array {
  const r = rng(seed);
  return Float32Array.from({ length: n * 3 }, () => (r() - 0.5) * 20);
}

function lookAt(eye: [number, number, number], target: [number, number, number] = [0, 0, 0]): Float32Array {
  return mat4.lookAt(new Float32Array(16), eye, target, [0, 1, 0]) as Float32Array;
}

describe('radix sort', () => {
  it.each([8, 16, 24, 30, 32])('sorts %i-bit keys stably, like a comparison sort', (bits) => {
    const r = rng(bits);
    const n = 5000;
    const keys = Uint32Array.from({ length: n }, () => Math.floor(r() * 2 ** bits) >>> 0);
    keys[10] = keys[20]; // a tie
    const expected = Array.from(keys.keys()).sort((a, b) => keys[a] - keys[b] || a - b);
    const order = new RadixSorter(n).sort(keys.slice(), n, bits);
    expect(Array.from(order)).toEqual(expected);
  });
});

describe('depth sort', () => {
  const centers = randomCenters(20000, 1);
  const sorter = new DepthSorter(centers);
  const out = new Uint32Array(20000);
  const views = [lookAt([0, 0, 30]), lookAt([25, 10, -5]), lookAt([-3, 40, 2], [1, 0, 0])];

  it('orders splats back to front by view-space depth in precise mode, exact up to float32 rounding', () => {
    for (const view of views) {
      const { indices, visible } = sorter.sort(view, 'precise', out);
      expect(visible).toBe(20000);
      const depth32 = (s: number) =>
        Math.fround(viewDepth(view, centers[s * 3], centers[s * 3 + 1], centers[s * 3 + 2]));
      for (let i = 1; i < visible; i++) expect(depth32(indices[i])).toBeLessThanOrEqual(depth32(indices[i - 1]));
      expect(orderErrorFraction(centers, view, indices)).toBeLessThan(1e-6);
      const first = indices[0],
        last = indices[visible - 1];
      expect(viewDepth(view, centers[first * 3], centers[first * 3 + 1], centers[first * 3 + 2])).toBeGreaterThan(
        viewDepth(view, centers[last * 3], centers[last * 3 + 1], centers[last * 3 + 2]),
      );
    }
  });

  it('gives exactly the stable back-to-front order of the float32 depths in precise mode (ties by index)', () => {
    // Centres on a coarse grid: many equal depths, so every radix digit and the tie order are exercised.
    const r = rng(7);
    const n = 30000;
    const grid = Float32Array.from({ length: n * 3 }, () => Math.round((r() - 0.5) * 16) / 2);
    const gridSorter = new DepthSorter(grid);
    const order = new Uint32Array(n);
    for (const view of [lookAt([0, 0, 30]), lookAt([25, 10, -5]), lookAt([0.5, 0.25, 3])]) {
      const depth32 = (s: number) => Math.fround(viewDepth(view, grid[s * 3], grid[s * 3 + 1], grid[s * 3 + 2]));
      const expected = Array.from({ length: n }, (_, i) => i)
        .filter((i) => depth32(i) > 0.2)
        .sort((a, b) => depth32(b) - depth32(a) || a - b);
      const { indices, visible } = gridSorter.sort(view, 'precise', order, 0.2);
      expect(visible).toBe(expected.length);
      expect(Array.from(indices)).toEqual(expected);
    }
  });

  it('misorders only splats closer in depth than one 16-bit step in fast mode', () => {
    for (const view of views) {
      const { indices, visible } = sorter.sort(view, 'fast', out);
      const depths = Array.from(indices.subarray(0, visible), (s) =>
        viewDepth(view, centers[s * 3], centers[s * 3 + 1], centers[s * 3 + 2]),
      );
      // One key step is the depth range of the centres' bounding sphere over 65535 (20×20×20 box: radius ≤ 10√3).
      const step = (2 * 10 * Math.sqrt(3)) / 65535;
      for (let i = 1; i < depths.length; i++) expect(depths[i]).toBeLessThanOrEqual(depths[i - 1] + step * 1.001);
      const err = orderErrorFraction(centers, view, indices);
      expect(err).toBeGreaterThan(0);
      expect(err).toBeLessThan(1e-4);
    }
  });

  it("quantises fast keys over the box's depth range when it is narrower than the sphere's (a flat object seen face on)", () => {
    // A 20 × 20 × 0.2 plank seen along its thin axis: the sphere spans ±14.1 in depth, the box ±0.1.
    const r = rng(9);
    const n = 20000;
    const plank = Float32Array.from({ length: n * 3 }, (_, i) => (i % 3 === 2 ? (r() - 0.5) * 0.2 : (r() - 0.5) * 20));
    const view = lookAt([0.3, -0.2, 30]);
    const { indices, visible } = new DepthSorter(plank).sort(view, 'fast', new Uint32Array(n));
    expect(visible).toBe(n);
    const depths = Array.from(indices, (s) => viewDepth(view, plank[s * 3], plank[s * 3 + 1], plank[s * 3 + 2]));
    // One key step: the box's depth range (its axes nearly along the view) over 65535, not the sphere's 28.3 / 65535.
    const boxDepth = 2 * (0.1 + 10 * 0.02);
    for (let i = 1; i < n; i++) expect(depths[i]).toBeLessThanOrEqual(depths[i - 1] + (boxDepth / 65535) * 1.001);
    expect(orderErrorFraction(plank, view, indices)).toBeLessThan(2e-5);
  });

  it('orders centres spread over ±1e30 in fast mode (the depth range spans 60 orders of magnitude)', () => {
    const spread = Float32Array.from([0, 0, -1e30, 0, 0, 0, 1, 1, -2, 0, 0, 1e30, 0, 0, -5e29]);
    const view = lookAt([0, 0, 10]);
    const { indices, visible } = new DepthSorter(spread).sort(view, 'fast', new Uint32Array(5));
    // Splat 3 is behind the camera; the farthest (depth 1e30) comes first, then 5e29, then the two near ones.
    expect(visible).toBe(4);
    expect(Array.from(indices.subarray(0, 2))).toEqual([0, 4]);
    expect(new Set(indices.subarray(2))).toEqual(new Set([1, 2]));
  });

  it('leaves out splats behind the near plane', () => {
    const view = lookAt([0, 0, 0.5], [0, 0, -1]);
    const { indices, visible } = sorter.sort(view, 'precise', out, 0.2);
    let expected = 0;
    for (let i = 0; i < 20000; i++)
      if (viewDepth(view, centers[i * 3], centers[i * 3 + 1], centers[i * 3 + 2]) > 0.2) expected++;
    expect(visible).toBe(expected);
    expect(visible).toBeLessThan(20000);
    for (const s of indices)
      expect(viewDepth(view, centers[s * 3], centers[s * 3 + 1], centers[s * 3 + 2])).toBeGreaterThan(0.2);
  });

  it('measures order error as the fraction of pairs drawn out of order', () => {
    const c = Float32Array.from([0, 0, -1, 0, 0, -2, 0, 0, -3]); // depths 1, 2, 3 for an identity view
    const id = mat4.create() as Float32Array;
    expect(orderErrorFraction(c, id, Uint32Array.from([2, 1, 0]))).toBe(0);
    expect(orderErrorFraction(c, id, Uint32Array.from([0, 1, 2]))).toBe(1);
    expect(orderErrorFraction(c, id, Uint32Array.from([1, 2, 0]))).toBeCloseTo(1 / 3);
  });
});
