import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import {
  BRDF_LUT_FORMAT,
  BRDF_LUT_GRAZING_SAMPLES,
  BRDF_LUT_SAMPLES,
  BRDF_LUT_SIZE,
  brdfLutFor,
  brdfLutSamples,
} from '../../src/ibl/brdf-lut.ts';
import { splitSumDfg } from '../../src/ibl/verification/cpu-reference.ts';
import { readHalfTextureLevel as readHalfTexture } from '../../src/gpu/read-half-texture.ts';

const N = BRDF_LUT_SIZE;
const centre = (i: number) => (i + 0.5) / N;

let device: GPUDevice;
let lut: Float32Array;
let buildMs = 0;

beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('brdf-lut'));
  const t0 = performance.now();
  const texture = await withErrorScopes(device, 'BRDF LUT build', () => brdfLutFor(device));
  await device.queue.onSubmittedWorkDone();
  buildMs = performance.now() - t0;
  lut = await readHalfTexture(device, texture, 2);
}, 120_000);
afterAll(() => device?.destroy());

/** (A, B) of texel (row = roughness, col = n·v). */
const texel = (row: number, col: number): [number, number] => [lut[(row * N + col) * 2], lut[(row * N + col) * 2 + 1]];

describe(`split-sum BRDF LUT (${N}², ${BRDF_LUT_SAMPLES} Hammersley samples, ${BRDF_LUT_GRAZING_SAMPLES} below n·v = 0.25, ${BRDF_LUT_FORMAT})`, () => {
  it('is built once per device and shared', () => {
    console.log(`BRDF LUT GPU build: ${buildMs.toFixed(0)} ms (until onSubmittedWorkDone)`);
    expect(brdfLutFor(device)).toBe(brdfLutFor(device));
    expect(brdfLutFor(device).format).toBe('rg16float');
  });

  it('has no NaN or Inf and A + B ≤ 1 (+ f16 rounding) in every texel, at n·v → 0 and roughness → 0 too', () => {
    let maxSum = 0;
    for (let i = 0; i < N * N; i++) {
      const a = lut[2 * i],
        b = lut[2 * i + 1];
      expect(Number.isFinite(a) && Number.isFinite(b)).toBe(true);
      expect(Math.min(a, b)).toBeGreaterThanOrEqual(0);
      maxSum = Math.max(maxSum, a + b);
    }
    expect(maxSum).toBeLessThanOrEqual(1 + 2e-3);
  });

  it('matches the reference file at the texels refgaussian.md §2.4 lists', () => {
    // rough = 0.5, n·v = 0.5 lies between texels 127 and 128 in both axes: bilinear = mean of the four.
    const mid = [texel(127, 127), texel(127, 128), texel(128, 127), texel(128, 128)].reduce((s, t) => s + t[0], 0) / 4;
    const [roughGrazingA] = texel(N - 1, 0);
    const [smoothNormalA, smoothNormalB] = texel(0, N - 1);
    const [smoothGrazingA, smoothGrazingB] = texel(0, 0);
    console.log(
      `LUT vs reference file: A(0.5, 0.5) = ${mid.toFixed(4)} (file 0.834); A(rough≈1, n·v≈0) = ${roughGrazingA.toFixed(4)} (file 0.942); ` +
        `(rough≈0, n·v≈1) = (${smoothNormalA.toFixed(4)}, ${smoothNormalB.toFixed(4)}) (file 1, 0); (rough≈0, n·v≈0) = (${smoothGrazingA.toFixed(4)}, ${smoothGrazingB.toFixed(4)}) (file 0.0097, 0.990)`,
    );
    expect(Math.abs(mid - 0.834)).toBeLessThan(2e-3);
    // Grazing n·v converges slowly: 4096 points leave about −0.002 here (1024: −0.008), see the float64 test below.
    expect(Math.abs(roughGrazingA - 0.942)).toBeLessThan(4e-3);
    expect(Math.abs(smoothNormalA - 1)).toBeLessThan(1e-3);
    expect(Math.abs(smoothNormalB)).toBeLessThan(1e-3);
    expect(Math.abs(smoothGrazingA - 0.0097)).toBeLessThan(5e-4);
    expect(Math.abs(smoothGrazingB - 0.99)).toBeLessThan(1e-3);
  });

  const grid = [0, 1, 2, 4, 8, 16, 32, 64, 96, 127, 160, 192, 224, 255];

  it('equals the float64 evaluation of the same Hammersley estimator to f16 rounding', () => {
    let maxErr = 0;
    for (const row of grid) {
      for (const col of grid) {
        const [a, b] = splitSumDfg(centre(col), centre(row), brdfLutSamples(col));
        const [ga, gb] = texel(row, col);
        maxErr = Math.max(maxErr, Math.abs(ga - a), Math.abs(gb - b));
      }
    }
    console.log(`LUT vs float64 same estimator (${grid.length ** 2} texels): max |Δ| = ${maxErr.toExponential(2)}`);
    expect(maxErr).toBeLessThan(1.5e-3);
  });

  it('is within the sampling error of its point count of the float64 integral (2^18 points)', () => {
    let maxGrazing = 0,
      maxRest = 0,
      sumRest = 0,
      nRest = 0;
    const rows = [0, 8, 32, 64, 127, 192, 255];
    const cols = [0, 1, 4, 16, 64, 127, 192, 255];
    for (const row of rows) {
      for (const col of cols) {
        const [a, b] = splitSumDfg(centre(col), centre(row), 1 << 18);
        const [ga, gb] = texel(row, col);
        const err = Math.max(Math.abs(ga - a), Math.abs(gb - b));
        if (col < 16) maxGrazing = Math.max(maxGrazing, err);
        else {
          maxRest = Math.max(maxRest, err);
          sumRest += err;
          nRest++;
        }
      }
    }
    console.log(
      `LUT vs float64 2^18-point integral: max |Δ| n·v < 1/16: ${maxGrazing.toExponential(2)}; n·v ≥ 1/16: max ${maxRest.toExponential(2)}, mean ${(sumRest / nRest).toExponential(2)}`,
    );
    expect(maxGrazing).toBeLessThan(3.5e-3); // 16384 points below n·v = 0.25 (4096 there gave up to 5.7e-3)
    expect(maxRest).toBeLessThan(5e-3);
  }, 60_000);
});
