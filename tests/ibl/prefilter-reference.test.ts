import { describe, expect, it } from 'vitest';
import { prefilteredRadiance, sampleEquirectBilinear } from '../../src/ibl/verification/prefilter-reference.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';

function image(width: number, height: number, f: (row: number, col: number) => [number, number, number]): HdrImage {
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < height; r++) for (let c = 0; c < width; c++) data.set(f(r, c), (r * width + c) * 3);
  return { width, height, data };
}

describe('float64 prefiltered-radiance reference', () => {
  it('returns a constant environment unchanged at every roughness (white furnace)', () => {
    const env = image(64, 32, () => [2, 0.5, 7]);
    for (const r of [0, 0.05, 0.3, 0.7, 1]) {
      const v = prefilteredRadiance(env, [0.3, -0.5, 0.8], r, { thetaSteps: 64, phiSteps: 64 });
      expect(v[0]).toBeCloseTo(2, 10);
      expect(v[1]).toBeCloseTo(0.5, 10);
      expect(v[2]).toBeCloseTo(7, 10);
    }
  });

  it('is the bilinear source value along R for a mirror, exactly at texel centres', () => {
    const env = image(16, 8, (r, c) => [r * 16 + c, 0, 0]);
    const d = equirectPixelDirection(3, 5, 16, 8);
    expect(sampleEquirectBilinear(env, d)[0]).toBeCloseTo(3 * 16 + 5, 9);
    expect(prefilteredRadiance(env, d, 0)[0]).toBeCloseTo(3 * 16 + 5, 9);
  });

  it('averages a linear gradient in y to the value at R for small lobes, and spreads it for rough ones', () => {
    // L(l) = l.y is linear: a symmetric lobe around R keeps the mean at R.y·(mean cos) — exactly R.y at r→0.
    const w = 256,
      h = 128;
    const env = image(w, h, (r) => {
      const y = equirectPixelDirection(r, 0, w, h)[1];
      return [y + 2, y + 2, y + 2];
    });
    const R: [number, number, number] = [0.6, 0.0, -0.8];
    const small = prefilteredRadiance(env, R, 0.1, { thetaSteps: 128, phiSteps: 128 });
    expect(small[0]).toBeCloseTo(2, 2);
    const up: [number, number, number] = [0, 0.6, -0.8];
    const rough = prefilteredRadiance(env, up, 1, { thetaSteps: 128, phiSteps: 128 })[0] - 2;
    const mild = prefilteredRadiance(env, up, 0.3, { thetaSteps: 128, phiSteps: 128 })[0] - 2;
    expect(mild).toBeGreaterThan(rough); // a wider lobe sees more of the darker horizon
    expect(mild).toBeLessThan(0.6 + 1e-3);
  });

  it('converges: doubling the quadrature changes a glossy and a rough result by far less than 0.1 %', () => {
    const w = 128,
      h = 64;
    const env = image(w, h, (r, c) => [1 + Math.sin(c / 3) * Math.cos(r / 2) * 0.8, 1 + ((r * 7 + c * 3) % 5) / 5, 1]);
    const R: [number, number, number] = [0.2, 0.5, -0.84];
    for (const r of [0.1, 0.6]) {
      const a = prefilteredRadiance(env, R, r, { thetaSteps: 128, phiSteps: 256 });
      const b = prefilteredRadiance(env, R, r, { thetaSteps: 256, phiSteps: 512 });
      for (let k = 0; k < 3; k++) expect(Math.abs(a[k] / b[k] - 1)).toBeLessThan(1e-3);
    }
  });

  it('keeps a 1e6 single-texel sun finite and inside the convex hull of the environment', () => {
    const env = image(64, 32, (r, c) => (r === 10 && c === 20 ? [1e6, 1e6, 1e6] : [0.1, 0.1, 0.1]));
    const d = equirectPixelDirection(10, 20, 64, 32);
    for (const r of [0.05, 0.5, 1]) {
      const v = prefilteredRadiance(env, d, r, { thetaSteps: 64, phiSteps: 128 });
      expect(Number.isFinite(v[0])).toBe(true);
      expect(v[0]).toBeGreaterThanOrEqual(0.1 - 1e-9);
      expect(v[0]).toBeLessThanOrEqual(1e6);
    }
  });

  it("sees a lone bright pixel in the outer part of a glossy lobe's core as the pixel sum does (no node may miss it)", () => {
    // roughness 0.134 (α² = 3.2e-4): the core reaches 16α = 16.5°; a 1e4 pixel 13.9° from R lies in its outer part,
    // where equal-probability strata alone left a node every degree and read 0.001 instead of 0.113.
    const w = 512,
      h = 256;
    const env = image(w, h, (r, c) => (r === 60 && c === 300 ? [0, 0, 1e4] : [0.001, 0.001, 0.001]));
    const sun = equirectPixelDirection(60, 300, w, h);
    const r = 0.134;
    for (const angle of [0.6, 4, 9, 13.9, 16]) {
      // R turned away from the sun by `angle` degrees about an axis perpendicular to it.
      const axis = [sun[1], -sun[0], 0].map((x) => x / Math.hypot(sun[0], sun[1])) as [number, number, number];
      const a = (angle * Math.PI) / 180;
      const cross = [
        axis[1] * sun[2] - axis[2] * sun[1],
        axis[2] * sun[0] - axis[0] * sun[2],
        axis[0] * sun[1] - axis[1] * sun[0],
      ];
      const R = sun.map((s, i) => s * Math.cos(a) + cross[i] * Math.sin(a)) as [number, number, number];
      const hybrid = prefilteredRadiance(env, R, r)[2];
      const sum = prefilteredRadiance(env, R, r, { method: 'sum' })[2];
      // Bilinear footprint (the quadrature) against a point at the pixel centre (the sum): close once the lobe is wider than a pixel.
      if (angle >= 4) expect(Math.abs(hybrid / sum - 1)).toBeLessThan(0.02);
      expect(hybrid).toBeGreaterThan(0.001);
    }
  });
});
