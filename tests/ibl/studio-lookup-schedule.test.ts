// The studio lookup's schedules (src/ibl/studio-env-levels.ts: level spacing and lod mapping) and the pieces of the
// IBL report's lookup sweep: studio_env_lod in WGSL against its float64 twin for every schedule, the GPU probe of
// sample_studio_env (src/ibl/verification/studio-lookup-probe.ts) on maps whose answer is known, and the float64
// lookup reference's N-vs-4N convergence (src/ibl/verification/lookup-reference.ts). Small maps: SwiftShader is a CPU.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { studioEnvLodOnGpu } from './env-lookup.ts';
import {
  studioEnvLevelRoughness,
  studioEnvLevels,
  studioEnvLod,
  type StudioEnvLodMapping,
  type StudioEnvSpacing,
} from '../../src/ibl/studio-env-levels.ts';
import { buildStudioEnvironment } from '../../src/ibl/studio-env.ts';
import { probeStudioLookup } from '../../src/ibl/verification/studio-lookup-probe.ts';
import { lookupReference, sphereDirections, upsampleEquirect2x } from '../../src/ibl/verification/lookup-reference.ts';
import { prefilteredRadiance } from '../../src/ibl/verification/prefilter-reference.ts';
import { equirectPixelOf } from '../../src/ibl/equirect.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';

const SPACINGS: readonly StudioEnvSpacing[] = ['perceptual', 'alpha', 'solid-angle'];
const MAPPINGS: readonly StudioEnvLodMapping[] = ['curve', 'alpha', 'mirror-tail'];

function constantMap(width: number, height: number, value: number): HdrImage {
  return { width, height, data: new Float32Array(width * height * 3).fill(value) };
}

let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('studio-lookup-schedule'));
});
afterAll(() => device?.destroy());

describe('level spacing and lod mapping', () => {
  it('puts level 0 at the mirror and the last level at roughness 1, increasing between, for every spacing', () => {
    for (const spacing of SPACINGS)
      for (const count of [5, 6, 8]) {
        const r = Array.from({ length: count }, (_, k) => studioEnvLevelRoughness(k, count, spacing));
        expect(r[0]).toBe(0);
        expect(r[count - 1]).toBeCloseTo(1, 12);
        for (let k = 1; k < count; k++) expect(r[k]).toBeGreaterThan(r[k - 1]);
        expect(studioEnvLevels(256, count, 16, 2, 32, spacing).map((l) => l.roughness)).toEqual(r);
      }
    // Filament's defaults, unchanged: pr = 1 − sqrt(1 − k/4).
    expect(studioEnvLevels().map((l) => Number(l.roughness.toFixed(3)))).toEqual([0, 0.134, 0.293, 0.5, 1]);
    // Karis's rule: every level's α is twice the one before.
    expect(
      studioEnvLevelRoughness(3, 8, 'solid-angle') ** 2 / studioEnvLevelRoughness(2, 8, 'solid-angle') ** 2,
    ).toBeCloseTo(2, 12);
  });

  it('reads level k at level k’s own roughness, under every spacing and mapping', () => {
    for (const spacing of SPACINGS)
      for (const mapping of MAPPINGS)
        for (let k = 0; k < 8; k++)
          expect(studioEnvLod(studioEnvLevelRoughness(k, 8, spacing), 8, spacing, mapping)).toBeCloseTo(k, 9);
  });

  it('mixes the bracketing levels linearly in α with the α mapping', () => {
    const a1 = studioEnvLevelRoughness(1, 5) ** 2;
    // Half-way in α between the mirror and level 1: lod 0.5 (the curve gives more of level 1 there).
    const r = Math.sqrt(a1 / 2);
    expect(studioEnvLod(r, 5, 'perceptual', 'alpha')).toBeCloseTo(0.5, 9);
    expect(studioEnvLod(r, 5, 'perceptual', 'curve')).toBeGreaterThan(0.6);
  });

  it('computes the same lod in WGSL (studio_env_lod) as its float64 twin, for every schedule', async () => {
    const rough = [...Array.from({ length: 41 }, (_, i) => i / 40), -1, 2];
    for (const spacing of SPACINGS)
      for (const mapping of MAPPINGS) {
        const got = await studioEnvLodOnGpu(device, rough, 8, spacing, mapping);
        got.forEach((lod, i) => expect(Math.abs(lod - studioEnvLod(rough[i], 8, spacing, mapping))).toBeLessThan(2e-5));
      }
  });
});

describe('GPU probe of the shading pass lookup', () => {
  it('reads a constant map back as that constant at every roughness and direction, divided by the stored scale', async () => {
    // 98304 = 3·2^15 is above the f16 headroom: stored × 1/4 = 24576, exact in f16, and the probe divides again.
    for (const [value, spacing] of [
      [0.75, 'perceptual'],
      [98304, 'solid-angle'],
    ] as const) {
      const env = buildStudioEnvironment(device, constantMap(64, 32, value), {
        baseSize: 32,
        levelCount: 5,
        spacing,
        lights: 0,
      });
      try {
        expect(env.scale).toBe(value > 32768 ? 0.25 : 1);
        const dirs = sphereDirections(12);
        const queries = [0, 0.05, 0.3, 0.77, 1].flatMap((roughness) =>
          dirs.map((direction) => ({ direction, roughness })),
        );
        const got = await probeStudioLookup(device, env, queries);
        for (const v of got) expect(Math.abs(v / value - 1)).toBeLessThan(2e-3);
      } finally {
        env.destroy();
      }
    }
  });
});

describe('float64 lookup reference', () => {
  // A 128×64 map: dim blue-grey sky, one 4-pixel 2000× hot spot (a small sun).
  const map = constantMap(128, 64, 0.5);
  const sun: [number, number, number] = [0.3, 0.55, -0.78];
  const { row, col } = equirectPixelOf(sun, 128, 64);
  for (const [r, c] of [
    [row, col],
    [row, col + 1],
    [row + 1, col],
    [row + 1, col + 1],
  ])
    map.data.fill(1000, 3 * (r * 128 + c), 3 * (r * 128 + c) + 3);
  const up = upsampleEquirect2x(map);
  const dirs = [sun, ...sphereDirections(6)];

  it('is the bilinear source at roughness 0, exactly converged', () => {
    const ref = lookupReference(map, up, dirs, 0);
    expect(ref.method).toBe('mirror');
    expect(ref.convergence).toBe(0);
  });

  it('resolves a narrow lobe on a hot spot: N and 4N points agree, and the 4N value is the one reported', () => {
    const ref = lookupReference(map, up, dirs, 0.1);
    expect(ref.method).toBe('hybrid');
    expect(ref.convergence).toBeLessThan(0.005);
    // The lobe sits on the sun: far above the sky's 0.5.
    expect(ref.radiance[0][0]).toBeGreaterThan(5);
    const fine = prefilteredRadiance(map, sun, 0.1, { thetaSteps: 256, phiSteps: 512 });
    expect(ref.radiance[0][0]).toBeCloseTo(fine[0], 9);
  });

  it('sums a wide lobe over the map and over its 2× bilinear upsampling, which agree', () => {
    const ref = lookupReference(map, up, dirs, 0.6);
    expect(ref.method).toBe('sum');
    expect(ref.convergence).toBeGreaterThan(0);
    expect(ref.convergence).toBeLessThan(0.01);
  });
});
