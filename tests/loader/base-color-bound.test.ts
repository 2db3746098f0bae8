import { describe, expect, it } from 'vitest';
import { baseColorBound } from '../../src/loader/base-color-bound.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { packSplats } from '../../src/loader/splat-packing.ts';
import { baseColor } from '../render/cpu-reference/sh.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';

/** A Ref-Gaussian scene of `count` random splats with `shRest` higher-order coefficients. */
function scene(count: number, shRest: number) {
  const names = gaussianProperties({ shRest, scales: 2, material: true });
  const rows = Array.from({ length: count }, (_, i) => randomRow(names, rng(i + 1)));
  return parsePly(writePly('binary_little_endian', [floatElement(names, rows)]));
}

/** Unit directions spread over the sphere (a Fibonacci lattice). */
function directions(count: number): [number, number, number][] {
  return Array.from({ length: count }, (_, i) => {
    const z = 1 - (2 * (i + 0.5)) / count,
      r = Math.sqrt(1 - z * z),
      phi = i * Math.PI * (3 - Math.sqrt(5));
    return [r * Math.cos(phi), r * Math.sin(phi), z];
  });
}

/** The largest base colour per channel over the directions, from the parsed floats (cpu-reference's SH). */
function sampledMax(cloud: ReturnType<typeof parsePly>['cloud'], dirs: [number, number, number][]): number[] {
  const basis = new Float64Array(15),
    max = [0, 0, 0];
  const stride = cloud.shRest ? cloud.shRest.length / cloud.count : 0;
  for (let i = 0; i < cloud.count; i++) {
    for (const d of dirs) {
      const c = baseColor(cloud.colors, cloud.shRest, stride, i, d, cloud.shDegree, basis);
      for (let k = 0; k < 3; k++) max[k] = Math.max(max[k], c[k]);
    }
  }
  return max;
}

describe('base colour bound', () => {
  it("bounds every splat's base colour from every direction (degree 3, random coefficients)", () => {
    const { cloud } = scene(300, 45);
    expect(cloud.shDegree).toBe(3);
    const bound = baseColorBound(packSplats(cloud));
    const max = sampledMax(cloud, directions(400));
    for (let c = 0; c < 3; c++) {
      expect(bound[c]).toBeGreaterThanOrEqual(max[c] * (1 - 2e-3)); // f16 packing of the coefficients
      expect(bound[c]).toBeLessThan(max[c] * 2); // a bound, but not a useless one
    }
  });

  it('is exact for band 1 alone (the maximum lies along the coefficient vector) and for degree 0', () => {
    const names = gaussianProperties({ shRest: 9, scales: 2, material: true });
    const row = randomRow(names, rng(3));
    const at = (n: string) => names.indexOf(n);
    row[at('f_dc_0')] = 1;
    row[at('f_dc_1')] = -0.5;
    row[at('f_dc_2')] = 0.25;
    // f_rest is channel-major in the file: 3 coefficients of red, then green, then blue.
    [0.8, -0.3, 0.5, 0.1, 0.1, -0.9, 0, 0, 0].forEach((v, k) => (row[at(`f_rest_${k}`)] = v));
    const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, [row])]));
    const bound = baseColorBound(packSplats(cloud));
    const max = sampledMax(cloud, directions(20000));
    for (let c = 0; c < 3; c++) expect(bound[c]).toBeCloseTo(max[c], 2);

    const flat = gaussianProperties({ scales: 2, material: true });
    const rows = Array.from({ length: 50 }, (_, i) => randomRow(flat, rng(100 + i)));
    const degree0 = parsePly(writePly('binary_little_endian', [floatElement(flat, rows)])).cloud;
    const b0 = baseColorBound(packSplats(degree0));
    for (let c = 0; c < 3; c++) {
      const dcMax = Math.max(0, ...Array.from({ length: 50 }, (_, i) => degree0.colors[i * 3 + c]));
      expect(b0[c]).toBeCloseTo(dcMax, 2);
    }
  });
});
