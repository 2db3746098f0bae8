// The display transforms of `studio` mode (src/render/tonemap.ts, shaders/common/tonemap.wgsl): known values and
// properties of Khronos PBR Neutral (checked against a second transcription, the README's specification), of
// Narkowicz's ACES fit and of the sRGB EOTF/OETF; then the WGSL functions on the GPU against the float64 twins.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice, runCompute } from '../gpu/dawn-device.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import {
  acesNarkowicz,
  displayFromLinear,
  linearToSrgb,
  srgbToLinear,
  toneMap,
  toneMapAces,
  toneMapPbrNeutral,
  type Rgb,
} from '../../src/render/tonemap.ts';

/** PBR Neutral written again from the specification's equations (KhronosGroup/ToneMapping PBR_Neutral/README.md). */
function neutralFromSpec(c: Rgb): number[] {
  const F90 = 0.04,
    Ks = 0.8 - F90,
    Kd = 0.15;
  const x = Math.min(...c);
  const f = x <= 2 * F90 ? x - (x * x) / (4 * F90) : F90;
  const p = Math.max(c[0] - f, c[1] - f, c[2] - f);
  const pn = 1 - (1 - Ks) ** 2 / (p + 1 - 2 * Ks);
  const g = 1 / (Kd * (p - pn) + 1);
  return c.map((ci) => (p <= Ks ? ci - f : (ci - f) * (pn / p) * g + pn * (1 - g)));
}

/** HSV hue in [0, 6) (undefined for greys). */
function hue([r, g, b]: readonly number[]): number {
  const max = Math.max(r, g, b),
    min = Math.min(r, g, b),
    d = max - min;
  if (max === r) return ((((g - b) / d) % 6) + 6) % 6;
  if (max === g) return (b - r) / d + 2;
  return (r - g) / d + 4;
}

const grey = (x: number): Rgb => [x, x, x];

describe('Khronos PBR Neutral', () => {
  it('is c − 0.04 for grey inputs in [0.08, 0.8] (the linear section below the compression start 0.76)', () => {
    for (let x = 0.08; x <= 0.8; x += 0.01) {
      for (const y of toneMapPbrNeutral(grey(x))) expect(y).toBeCloseTo(x - 0.04, 14);
    }
    // And for any colour with every channel in [0.08, 0.8] (the specification's first note).
    const rng = mulberry32(7);
    for (let i = 0; i < 200; i++) {
      const c: Rgb = [0.08 + 0.72 * rng(), 0.08 + 0.72 * rng(), 0.08 + 0.72 * rng()];
      toneMapPbrNeutral(c).forEach((y, k) => expect(y).toBeCloseTo(c[k] - 0.04, 14));
    }
  });

  it('has the toe: offset x − 6.25x², so greys below 0.08 map to 6.25x²; continuous at 0.08 and at the compression start', () => {
    for (const x of [0, 0.001, 0.01, 0.03, 0.05, 0.0799])
      expect(toneMapPbrNeutral(grey(x))[0]).toBeCloseTo(6.25 * x * x, 14);
    expect(toneMapPbrNeutral(grey(0))).toEqual([0, 0, 0]);
    expect(toneMapPbrNeutral(grey(0.08 - 1e-9))[0]).toBeCloseTo(0.04, 8);
    expect(toneMapPbrNeutral(grey(0.8 - 1e-9))[0]).toBeCloseTo(0.76, 8);
    expect(toneMapPbrNeutral(grey(0.8 + 1e-9))[0]).toBeCloseTo(0.76, 8);
  });

  it('compresses grey highlights to 1 − 0.24²/(x − 0.04 + 0.24 − 0.76): known values', () => {
    // x = 1: peak 0.96 → 1 − 0.0576/0.44; x = 2: peak 1.96 → 1 − 0.0576/1.44; x = 10: peak 9.96 → 1 − 0.0576/9.44.
    expect(toneMapPbrNeutral(grey(1))[0]).toBeCloseTo(1 - 0.0576 / 0.44, 14);
    expect(toneMapPbrNeutral(grey(1))[0]).toBeCloseTo(0.869090909090909, 12);
    expect(toneMapPbrNeutral(grey(2))[0]).toBeCloseTo(0.96, 14);
    expect(toneMapPbrNeutral(grey(10))[0]).toBeCloseTo(1 - 0.0576 / 9.44, 14);
  });

  it('matches the specification equations on random colours (HDR included)', () => {
    const rng = mulberry32(11);
    for (let i = 0; i < 2000; i++) {
      const s = 10 ** (4 * rng() - 2);
      const c: Rgb = [s * rng(), s * rng(), s * rng()];
      const a = toneMapPbrNeutral(c),
        b = neutralFromSpec(c);
      for (let k = 0; k < 3; k++) expect(Math.abs(a[k] - b[k])).toBeLessThan(1e-12);
    }
  });

  it('is monotone along greys and along any colour ray, and maps large inputs below 1', () => {
    let prev = -1;
    for (let x = 0; x <= 1000; x = x < 2 ? x + 0.001 : x * 1.01) {
      const y = toneMapPbrNeutral(grey(x))[0];
      expect(y).toBeGreaterThan(prev);
      prev = y;
    }
    for (const dir of [
      [1, 0.5, 0.2],
      [0.1, 1, 0.3],
      [0.9, 0.9, 0.05],
    ] as const) {
      const last = [-1, -1, -1];
      for (let k = 0.01; k < 500; k *= 1.02) {
        const y = toneMapPbrNeutral([dir[0] * k, dir[1] * k, dir[2] * k]);
        // The brightest channel rises strictly, and no channel ever falls.
        expect(Math.max(...y)).toBeGreaterThan(Math.max(...last));
        y.forEach((v, c) => expect(v).toBeGreaterThanOrEqual(last[c]));
        last.splice(0, 3, ...y);
      }
    }
    for (const x of [5, 100, 1e4, 1e8]) {
      const y = toneMapPbrNeutral([x, x / 3, x / 9]);
      for (const v of y) {
        expect(v).toBeLessThan(1);
        expect(v).toBeGreaterThanOrEqual(0);
      }
    }
    expect(toneMapPbrNeutral(grey(1e4))[0]).toBeGreaterThan(0.9999);
  });

  it('keeps the hue of saturated colours: the offset, the peak scale and the mix towards grey never rotate it', () => {
    const rng = mulberry32(3);
    for (let i = 0; i < 500; i++) {
      const s = 0.1 + 20 * rng();
      const c: Rgb = [s * rng(), s * rng(), s * rng()];
      const x = Math.min(...c);
      const f = x < 0.08 ? x - 6.25 * x * x : 0.04;
      const shifted = c.map((v) => v - f);
      if (Math.max(...shifted) - Math.min(...shifted) < 1e-3) continue;
      const y = toneMapPbrNeutral(c);
      const dh = Math.abs(hue(y) - hue(shifted));
      expect(Math.min(dh, 6 - dh)).toBeLessThan(1e-9);
      // The desaturation rule: above the compression start the chroma shrinks by (p_n/p)·g exactly.
      const p = Math.max(...shifted);
      if (p > 0.76) {
        const pn = 1 - 0.0576 / (p + 0.24 - 0.76);
        const g = 1 / (0.15 * (p - pn) + 1);
        expect(Math.max(...y) - Math.min(...y)).toBeCloseTo(
          (Math.max(...shifted) - Math.min(...shifted)) * (pn / p) * g,
          12,
        );
      }
    }
  });
});

describe('ACES (Narkowicz fit)', () => {
  it('has the published values', () => {
    expect(acesNarkowicz(0)).toBe(0);
    // (2.51 + 0.03)/(2.43 + 0.59 + 0.14) = 2.54/3.16.
    expect(acesNarkowicz(1)).toBeCloseTo(2.54 / 3.16, 14);
    expect(acesNarkowicz(1)).toBeCloseTo(0.8037974683544303, 14);
    // 0.18: (0.18·0.4818)/(0.18·1.0274 + 0.14) = 0.086724/0.324932.
    expect(acesNarkowicz(0.18)).toBeCloseTo(0.086724 / 0.324932, 14);
    // 0.5: (0.5·1.285)/(0.5·1.805 + 0.14) = 0.6425/1.0425.
    expect(acesNarkowicz(0.5)).toBeCloseTo(0.6425 / 1.0425, 14);
    // Saturates where 0.08x² − 0.56x − 0.14 = 0, x = (0.56 + √0.3584)/0.16 ≈ 7.2417.
    const x1 = (0.56 + Math.sqrt(0.56 ** 2 + 4 * 0.08 * 0.14)) / 0.16;
    expect(acesNarkowicz(x1 * 0.999)).toBeLessThan(1);
    expect(acesNarkowicz(x1 * 1.001)).toBe(1);
    expect(acesNarkowicz(1e6)).toBe(1);
    expect(toneMapAces([0, 0.5, 1])).toEqual([0, acesNarkowicz(0.5), acesNarkowicz(1)]);
  });

  it('is monotone up to saturation', () => {
    let prev = -1;
    for (let x = 0; x < 7.2; x += 0.001) {
      const y = acesNarkowicz(x);
      expect(y).toBeGreaterThan(prev);
      prev = y;
    }
  });
});

describe('sRGB EOTF / OETF', () => {
  it('has the IEC 61966-2-1 values and break points', () => {
    expect(srgbToLinear(0)).toBe(0);
    expect(srgbToLinear(1)).toBeCloseTo(1, 15);
    expect(srgbToLinear(0.5)).toBeCloseTo(0.21404114048223255, 14);
    expect(srgbToLinear(0.04045)).toBeCloseTo(0.04045 / 12.92, 15);
    expect(linearToSrgb(0.18)).toBeCloseTo(0.4613561295, 10);
    expect(linearToSrgb(0.0031308)).toBeCloseTo(0.0031308 * 12.92, 15);
    // Both pieces meet (to the standard's rounding of the break points).
    expect(Math.abs(((0.04045 + 0.055) / 1.055) ** 2.4 - 0.04045 / 12.92)).toBeLessThan(1e-7);
    expect(Math.abs(1.055 * 0.0031308 ** (1 / 2.4) - 0.055 - 12.92 * 0.0031308)).toBeLessThan(1e-7);
  });

  it('round-trips on [0, 1] and beyond', () => {
    for (let x = 0; x <= 2; x += 1 / 1024) {
      expect(linearToSrgb(srgbToLinear(x))).toBeCloseTo(x, 12);
      expect(srgbToLinear(linearToSrgb(x))).toBeCloseTo(x, 12);
    }
  });

  it('displayFromLinear is OETF(tonemap(2^EV·x)), clamped', () => {
    const c: Rgb = [0.3, 1.7, 0.01];
    const want = toneMap([0.6, 3.4, 0.02], 'aces').map(linearToSrgb);
    displayFromLinear(c, 1, 'aces').forEach((y, k) => expect(y).toBeCloseTo(want[k], 14));
    expect(displayFromLinear([-1, -1, -1], 0, 'neutral')).toEqual([0, 0, 0]);
  });
});

describe('WGSL twins (shaders/common/tonemap.wgsl) on the GPU', () => {
  let device: GPUDevice;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('tonemap'));
  });
  afterAll(() => device?.destroy());

  const KERNEL = /* wgsl */ `
#include "common/tonemap.wgsl"
@group(0) @binding(0) var<storage, read> inputs: array<vec4f>;
@group(0) @binding(1) var<storage, read_write> outputs: array<vec4f>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let i = id.x;
  if (i >= arrayLength(&inputs)) { return; }
  let c = inputs[i].xyz;
  outputs[4u * i] = vec4f(tonemap_pbr_neutral(c), 0.0);
  outputs[4u * i + 1u] = vec4f(tonemap_aces_narkowicz(c), 0.0);
  outputs[4u * i + 2u] = vec4f(srgb_to_linear(c), 0.0);
  outputs[4u * i + 3u] = vec4f(linear_to_srgb(c), 0.0);
}`;

  it('match the float64 twins to 1e-5 (relative above 1)', async () => {
    const colours: Rgb[] = [];
    for (let x = 0; x <= 12; x += 1 / 64) colours.push(grey(x));
    for (const x of [0.0031308, 0.04045, 0.08, 0.8, 0.76, 7.2417, 1e3, 5e4]) colours.push(grey(x));
    const rng = mulberry32(5);
    for (let i = 0; i < 1200; i++) {
      const s = i < 600 ? 1 : 10 ** (3 * rng() - 1);
      colours.push([s * rng(), s * rng(), s * rng()]);
    }
    const data = new Float32Array(colours.length * 4);
    colours.forEach((c, i) => data.set(c, i * 4));
    const code = composeWgsl('tonemap-test.wgsl', { ...SHADER_SOURCES, 'tonemap-test.wgsl': KERNEL });
    const [, out] = await runCompute(
      device,
      code,
      [
        { binding: 0, type: 'read-only-storage', data },
        { binding: 1, type: 'storage', data: data.byteLength * 4 },
      ],
      Math.ceil(colours.length / 64),
    );
    const got = new Float32Array(out!);
    const worst = [0, 0, 0, 0];
    colours.forEach((_, i) => {
      const c = [data[i * 4], data[i * 4 + 1], data[i * 4 + 2]] as const; // the f32 values the GPU saw
      const want = [toneMapPbrNeutral(c), toneMapAces(c), c.map(srgbToLinear), c.map(linearToSrgb)];
      for (let f = 0; f < 4; f++) {
        for (let k = 0; k < 3; k++) {
          const w = want[f][k],
            g = got[(i * 4 + f) * 4 + k];
          const err = Math.abs(g - w) / Math.max(1, Math.abs(w));
          if (!(err <= worst[f])) worst[f] = Number.isNaN(err) ? Infinity : err;
        }
      }
    });
    console.log(
      `tonemap.wgsl vs float64 on ${colours.length} colours, worst (relative above 1): neutral ${worst[0].toExponential(2)}, aces ${worst[1].toExponential(2)}, eotf ${worst[2].toExponential(2)}, oetf ${worst[3].toExponential(2)}`,
    );
    for (const w of worst) expect(w).toBeLessThanOrEqual(1e-5);
  });
});
