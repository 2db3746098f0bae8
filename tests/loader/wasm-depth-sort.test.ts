import { describe, expect, it } from 'vitest';
import { mat4 } from 'gl-matrix';
import { readFileSync } from 'node:fs';
import { DepthSorter, orderErrorFraction, viewDepth, type SortPrecision } from '../../src/loader/depth-sort.ts';
import { DepthBounds } from '../../src/loader/depth-bounds.ts';
import { DEPTH_SORT_WASM_BASE64 } from '../../src/loader/wasm/depth-sort-wasm.ts';
import { balancedKeyBits } from '../../src/loader/wasm-depth-sort.ts';
import { rng } from '../helpers/ply-writer.ts';
// @ts-expect-error: a plain .mjs script without declarations
import { assembleDepthSort, moduleSource, MODULE_PATH } from '../../scripts/build-wasm.mjs';

const lookAt = (eye: [number, number, number], target: [number, number, number] = [0, 0, 0]) =>
  mat4.lookAt(new Float32Array(16), eye, target, [0, 1, 0]) as Float32Array;

/**
 * The order the WebAssembly sorts promise, written out with float32 rounding at every step: depth relative to the
 * box centre (three products summed left to right), culled unless in front of the near plane and finite, quantised
 * over the bounds' depth range to `bits`-bit keys far to near, then a stable sort by key.
 */
function expectedOrder(centers: Float32Array, view: Float32Array, near: number, bits: number): number[] {
  const f = Math.fround;
  const bounds = new DepthBounds(centers);
  const { center, min, max } = bounds.range(view, near);
  const [cx, cy, cz] = bounds.center;
  const top = 2 ** bits - 2;
  const a = f(-view[2]),
    b = f(-view[6]),
    c = f(-view[10]);
  const nearRel = f(near - center),
    minRel = f(min - center),
    scale = f(max > min ? (top + 1) / (max - min) : 0);
  const keyed: { i: number; key: number }[] = [];
  for (let i = 0; i < centers.length / 3; i++) {
    const x = f(centers[i * 3] - cx),
      y = f(centers[i * 3 + 1] - cy),
      z = f(centers[i * 3 + 2] - cz);
    const d = f(f(f(a * x) + f(b * y)) + f(c * z));
    if (!(d > nearRel && d < Infinity)) continue;
    const q = Math.trunc(f(f(d - minRel) * scale));
    keyed.push({ i, key: top - Math.min(Math.max(q, 0), top) });
  }
  return keyed.sort((p, q) => p.key - q.key || p.i - q.i).map((k) => k.i);
}

describe('depth sort in WebAssembly', () => {
  it('is assembled from src/loader/wasm/depth-sort.wat (regenerate with `npm run build:wasm`)', async () => {
    const bytes: Uint8Array = await assembleDepthSort();
    expect(readFileSync(MODULE_PATH, 'utf8')).toBe(moduleSource(bytes));
    expect(Buffer.from(DEPTH_SORT_WASM_BASE64, 'base64')).toEqual(Buffer.from(bytes));
  });

  it('runs fast and balanced in WebAssembly here, precise in JS; wasm: false runs every mode in JS', () => {
    const centers = new Float32Array([0, 0, 0, 1, 1, 1]);
    const sorter = new DepthSorter(centers);
    expect(['precise', 'balanced', 'fast'].map((p) => sorter.implementation(p as SortPrecision))).toEqual([
      'js',
      'wasm',
      'wasm',
    ]);
    expect(balancedKeyBits(centers.length / 3)).toBe(21);
    const js = new DepthSorter(centers, { wasm: false });
    expect(['precise', 'balanced', 'fast'].map((p) => js.implementation(p as SortPrecision))).toEqual([
      'js',
      'js',
      'js',
    ]);
  });

  const r = rng(21);
  const n = 20003; // not a multiple of four: the padding lanes must stay out of the order
  const centers = Float32Array.from({ length: n * 3 }, () => (r() - 0.5) * 20);
  const sorter = new DepthSorter(centers);
  const views: [Float32Array, number][] = [
    [lookAt([0, 0, 30]), 0],
    [lookAt([25, 10, -5]), 0],
    [lookAt([2, 1, 3], [0, 0, -1]), 0.5], // inside the cloud: the near plane culls part of it
  ];

  it.each([
    ['fast', 16],
    ['balanced', 21],
  ] as const)(
    'gives exactly the documented %s order (%i-bit keys, stable, culled at the near plane)',
    (precision, bits) => {
      const out = new Uint32Array(n);
      for (const [view, near] of views) {
        const expected = expectedOrder(centers, view, near, bits);
        const { indices, visible } = sorter.sort(view, precision, out, near);
        expect(visible).toBe(expected.length);
        expect(Array.from(indices)).toEqual(expected);
      }
      expect(expectedOrder(centers, views[2][0], 0.5, bits).length).toBeLessThan(n);
    },
  );

  it("misorders only splats closer in depth than one 21-bit step in balanced mode, at 1/20 of fast's order error", () => {
    const out = new Uint32Array(n);
    for (const [view, near] of views.slice(0, 2)) {
      const { indices, visible } = sorter.sort(view, 'balanced', out, near);
      const depth = (s: number) => viewDepth(view, centers[s * 3], centers[s * 3 + 1], centers[s * 3 + 2]);
      const step = (2 * 10 * Math.sqrt(3)) / (2 ** 21 - 1); // the sphere's depth range at most, over 2^21 − 1 levels
      for (let i = 1; i < visible; i++)
        expect(depth(indices[i])).toBeLessThanOrEqual(depth(indices[i - 1]) + step * 1.01 + 1e-5);
      const balanced = orderErrorFraction(centers, view, indices);
      const fast = orderErrorFraction(centers, view, sorter.sort(view, 'fast', out, near).indices);
      expect(balanced).toBeLessThan(fast / 20);
      expect(balanced).toBeLessThan(1e-6);
    }
  });

  it('sorts as the JS loops do where WebAssembly is off (fast: the same keys; balanced: the precise order)', () => {
    const js = new DepthSorter(centers, { wasm: false });
    const a = new Uint32Array(n),
      b = new Uint32Array(n);
    for (const [view, near] of views) {
      expect(Array.from(js.sort(view, 'balanced', a, near).indices)).toEqual(
        Array.from(sorter.sort(view, 'precise', b, near).indices),
      );
      const jsFast = js.sort(view, 'fast', a, near),
        wasmFast = sorter.sort(view, 'fast', b, near);
      // float64 against float32 depths: a splat can land one key away, so compare the error, not the order.
      expect(Math.abs(jsFast.visible - wasmFast.visible)).toBeLessThanOrEqual(2);
      const ej = orderErrorFraction(centers, view, jsFast.indices),
        ew = orderErrorFraction(centers, view, wasmFast.indices);
      expect(ew).toBeLessThan(ej * 1.2 + 1e-7);
      expect(ew).toBeGreaterThan(ej / 1.2);
    }
  });

  it.each([0, 1, 2, 3, 5])('sorts %i splats (empty and partly filled SIMD lanes)', (count) => {
    const few = Float32Array.from({ length: count * 3 }, (_, i) => (i % 3 === 2 ? -i : i * 0.1));
    const view = lookAt([0, 0, 10]);
    for (const precision of ['fast', 'balanced'] as const) {
      const { indices, visible } = new DepthSorter(few).sort(view, precision, new Uint32Array(count), 0);
      expect(visible).toBe(count);
      expect(Array.from(indices)).toEqual(Array.from({ length: count }, (_, i) => count - 1 - i)); // later ones lie deeper: farthest first
    }
  });

  it("narrows balanced keys to 20 bits past 4M splats (the packed word's index needs 23), and still orders them", () => {
    const n = 4 * 2 ** 20 + 4;
    const line = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) line[i * 3 + 2] = -(i % 1000); // 1000 depths, each shared by ~4200 splats
    const big = new DepthSorter(line);
    expect(balancedKeyBits(n)).toBe(20);
    const { indices, visible } = big.sort(lookAt([0, 0, 10]), 'balanced', new Uint32Array(n));
    expect(visible).toBe(n);
    // Farthest (z = −999) first; within one depth, index order (the passes are stable).
    expect(Array.from(indices.subarray(0, 3))).toEqual([999, 1999, 2999]);
    let ok = true;
    for (let k = 1; k < n && ok; k++) {
      const a = indices[k - 1],
        b = indices[k];
      ok = a % 1000 > b % 1000 || (a % 1000 === b % 1000 && a < b);
    }
    expect(ok).toBe(true);
  });

  it('culls non-finite centres and keeps the bounds of the finite ones', () => {
    const c = Float32Array.from([0, 0, 0, NaN, 0, 0, 0, 0, -1, Infinity, 0, 0, 0, 0, 1, 0, -Infinity, 0]);
    const view = lookAt([0, 0, 10]);
    for (const precision of ['precise', 'fast', 'balanced'] as const) {
      const { indices, visible } = new DepthSorter(c).sort(view, precision, new Uint32Array(6), 0);
      expect(visible, precision).toBe(3);
      expect(Array.from(indices), precision).toEqual([2, 0, 4]);
    }
  });
});
