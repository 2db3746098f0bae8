// The tone-mapping curves by their model-viewer names (src/render/tonemap.ts, shaders/common/tonemap.wgsl): the
// names and aliases, known values and shape of AgX, Reinhard and the clamp, the float64 twins against the
// references re-derived in tests/support/tonemap-reference.ts, and the WGSL curves on the GPU against those
// references over a ramp of HDR values from 0 to f32's largest.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice, runCompute } from '../gpu/dawn-device.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import {
  TONE_MAP_CURVES,
  TONE_MAPS,
  toneMap,
  toneMapAgx,
  toneMapCurve,
  REC709_TO_REC2020,
  type ToneMapCurve,
} from '../../src/render/tonemap.ts';
import { parseOption } from '../../src/viewer/options.ts';
import { REFERENCE_CURVES, REF_709_TO_2020, refAgx } from '../support/tonemap-reference.ts';

const grey = (x: number): [number, number, number] => [x, x, x];
/** The largest finite f32. */
const F32_MAX = 3.4028234663852886e38;

describe('tone-mapping names (model-viewer: neutral, commerce, auto, aces, agx, reinhard, linear)', () => {
  it('accepts every name; commerce and auto are PBR Neutral', () => {
    expect([...TONE_MAPS].sort()).toEqual(['aces', 'agx', 'auto', 'commerce', 'linear', 'neutral', 'reinhard']);
    for (const name of TONE_MAPS) expect(parseOption('toneMapping', name)).toBe(name);
    expect(toneMapCurve('commerce')).toBe('neutral');
    expect(toneMapCurve('auto')).toBe('neutral');
    for (const c of TONE_MAP_CURVES) expect(toneMapCurve(c)).toBe(c);
    expect(toneMap([2, 0.5, 0.1], 'commerce')).toEqual(toneMap([2, 0.5, 0.1], 'neutral'));
    expect(parseOption('toneMapping', null)).toBe('neutral');
    expect(() => parseOption('toneMapping', 'filmic')).toThrow(/tone-mapping/);
  });
});

describe('AgX, Reinhard, linear (CPU)', () => {
  it('derives the Rec. 709 → 2020 matrix as BT.2087 lists it (4 decimals) and the twin uses the same', () => {
    const bt2087 = [
      [0.6274, 0.3293, 0.0433],
      [0.0691, 0.9195, 0.0114],
      [0.0164, 0.088, 0.8956],
    ];
    for (let i = 0; i < 3; i++)
      for (let j = 0; j < 3; j++) {
        expect(REF_709_TO_2020[i][j]).toBeCloseTo(bt2087[i][j], 4);
        expect(REC709_TO_REC2020[i][j]).toBeCloseTo(REF_709_TO_2020[i][j], 12);
      }
  });

  it('AgX: black stays black, middle grey 0.18 lands near display 0.5, greys stay grey and rise monotonically to 0.9969', () => {
    expect(toneMapAgx(grey(0))).toEqual([0, 0, 0]);
    // 0.18 sits at 10/16.5 of the log window; the sigmoid puts it at ≈ 0.2145 linear, sRGB ≈ 0.50.
    const mid = toneMapAgx(grey(0.18));
    for (const v of mid) expect(v).toBeCloseTo(0.21452, 4);
    let prev = -1;
    for (let x = 1e-4; x < 1e3; x *= 1.05) {
      const y = toneMapAgx(grey(x));
      expect(Math.abs(y[0] - y[1]) + Math.abs(y[1] - y[2])).toBeLessThan(1e-9);
      expect(y[0]).toBeGreaterThanOrEqual(prev);
      prev = y[0];
    }
    // The window's top, 0.18·2^6.5 ≈ 16.3, and beyond: the sigmoid's value at 1, squared to 2.2.
    const top = (15.5 - 40.14 + 31.96 - 6.868 + 0.4298 + 0.1191 - 0.00232) ** 2.2;
    for (const x of [16.3, 100, 1e4, F32_MAX, Infinity])
      for (const v of toneMapAgx(grey(x))) expect(v).toBeCloseTo(top, 6);
  });

  it('AgX desaturates bright saturated colours towards white (its point) while dark ones keep their hue order', () => {
    const dark = toneMapAgx([0.2, 0.05, 0.01]);
    expect(dark[0]).toBeGreaterThan(dark[1]);
    expect(dark[1]).toBeGreaterThan(dark[2]);
    const bright = toneMapAgx([200, 50, 10]);
    const spread = (c: number[]) => (Math.max(...c) - Math.min(...c)) / Math.max(...c);
    expect(spread(bright)).toBeLessThan(spread(toneMapAgx([2, 0.5, 0.1])));
  });

  it('Reinhard is x/(1 + x): 1 → 0.5, 3 → 0.75, large → 1; linear is the clamp', () => {
    expect(toneMap([1, 3, 0], 'reinhard')).toEqual([0.5, 0.75, 0]);
    expect(toneMap(grey(1e30), 'reinhard')).toEqual([1, 1, 1]);
    expect(toneMap([0.25, 1.5, -2], 'linear')).toEqual([0.25, 1, 0]);
    expect(toneMap([0.25, 1.5, -2], 'reinhard')[2]).toBe(0);
  });

  it('every float64 twin matches its re-derived reference on random HDR colours (1e-12)', () => {
    const rng = mulberry32(17);
    for (let i = 0; i < 3000; i++) {
      const s = 10 ** (8 * rng() - 4);
      const c: [number, number, number] = [s * rng(), s * rng(), s * rng()];
      for (const curve of TONE_MAP_CURVES) {
        const a = toneMap(c, curve),
          b = REFERENCE_CURVES[curve](c);
        for (let k = 0; k < 3; k++) expect(Math.abs(a[k] - b[k]), `${curve} ${c}`).toBeLessThan(1e-12);
      }
    }
    expect(refAgx(grey(0.18))[0]).toBeCloseTo(toneMapAgx(grey(0.18))[0], 14);
  });
});

describe('the WGSL curves on the GPU against the re-derived references', () => {
  let device: GPUDevice;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('tonemap-curves'));
  });
  afterAll(() => device?.destroy());

  const FUNCTIONS: Record<ToneMapCurve, string> = {
    neutral: 'tonemap_pbr_neutral',
    aces: 'tonemap_aces_narkowicz',
    agx: 'tonemap_agx',
    reinhard: 'tonemap_reinhard',
    linear: 'tonemap_linear',
  };
  const KERNEL = /* wgsl */ `
#include "common/tonemap.wgsl"
@group(0) @binding(0) var<storage, read> inputs: array<vec4f>;
@group(0) @binding(1) var<storage, read_write> outputs: array<vec4f>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let i = id.x;
  if (i >= arrayLength(&inputs)) { return; }
  let c = inputs[i].xyz;
${TONE_MAP_CURVES.map((curve, f) => `  outputs[${TONE_MAP_CURVES.length}u * i + ${f}u] = vec4f(${FUNCTIONS[curve]}(c), 0.0);`).join('\n')}
}`;

  /** Absolute error allowed per curve, in linear output units (all outputs lie in [0, 1]; f32 log2/pow cost AgX more). */
  const TOLERANCE: Record<ToneMapCurve, number> = { neutral: 1e-5, aces: 1e-5, agx: 5e-5, reinhard: 1e-6, linear: 0 };

  it(`match over a ramp from 0 through tiny, 1, 1e4 and up to f32's largest (${Object.entries(TOLERANCE)
    .map(([k, v]) => `${k} ${v}`)
    .join(', ')})`, async () => {
    const colours: [number, number, number][] = [];
    // The ramp: 0, denormal-free tiny values, a fine ramp over [0, 16], then decades up to f32's largest.
    for (const x of [0, 1e-30, 1e-10, 1e-6, 1e-3, 1, 1e4, 1e8, 1e20, 1e30, 1e38, F32_MAX]) colours.push(grey(x));
    for (let x = 0; x <= 16; x += 1 / 32) colours.push(grey(x));
    for (let e = -8; e <= 38; e += 0.5) colours.push(grey(10 ** e));
    const rng = mulberry32(23);
    for (let i = 0; i < 1500; i++) {
      const s = 10 ** (10 * rng() - 4);
      colours.push([s * rng(), s * rng(), s * rng()]);
    }
    colours.push([F32_MAX, 0, 1], [1e4, 1e-6, 0.5]);
    const data = new Float32Array(colours.length * 4);
    colours.forEach((c, i) => data.set(c, i * 4));
    const code = composeWgsl('tonemap-curves-test.wgsl', { ...SHADER_SOURCES, 'tonemap-curves-test.wgsl': KERNEL });
    const n = TONE_MAP_CURVES.length;
    const [, out] = await runCompute(
      device,
      code,
      [
        { binding: 0, type: 'read-only-storage', data },
        { binding: 1, type: 'storage', data: data.byteLength * n },
      ],
      Math.ceil(colours.length / 64),
    );
    const got = new Float32Array(out!);
    const worst: Record<string, number> = {};
    colours.forEach((_, i) => {
      const c = [data[i * 4], data[i * 4 + 1], data[i * 4 + 2]]; // the f32 values the GPU saw
      TONE_MAP_CURVES.forEach((curve, f) => {
        const want = REFERENCE_CURVES[curve](c);
        for (let k = 0; k < 3; k++) {
          const g = got[(i * n + f) * 4 + k];
          const err = Number.isFinite(g) ? Math.abs(g - want[k]) : Infinity;
          worst[curve] = Math.max(worst[curve] ?? 0, err);
        }
      });
    });
    console.log(
      `tonemap.wgsl vs the re-derived references on ${colours.length} colours, worst absolute: ${TONE_MAP_CURVES.map((c) => `${c} ${worst[c].toExponential(2)}`).join(', ')}`,
    );
    for (const curve of TONE_MAP_CURVES) expect(worst[curve], curve).toBeLessThanOrEqual(TOLERANCE[curve]);
  });
});
