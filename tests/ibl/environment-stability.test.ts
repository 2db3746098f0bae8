// Stability of the IBL precompute on the extreme inputs of the formats beyond .hdr, decoded through the same
// dispatcher the viewer uses: an all-white (saturated) photo, a gain-map JPEG at the largest boost its metadata may
// ask for, and an OpenEXR file with NaN, ±Inf and negative half samples. The studio build (Safari-like device) must
// give finite, non-negative texels on every level; the white photo is a furnace at the highlight peak.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { encode as encodePng } from 'fast-png';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { decodeEnvironmentBytes } from '../../src/ibl/environment-decode.ts';
import { DEFAULT_HIGHLIGHT_PEAK } from '../../src/ibl/ldr/ldr-linearize.ts';
import { buildStudioEnvironment, type StudioEnvironment } from '../../src/ibl/studio-env.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { writeExr, writeGainMapJpeg } from '../helpers/environment-writers.ts';

const W = 64,
  H = 32;
let device: GPUDevice;

async function levelsOf(image: HdrImage): Promise<{ env: StudioEnvironment; levels: Float32Array[] }> {
  const env = await withErrorScopes(device, 'studio env build', () =>
    buildStudioEnvironment(device, image, { baseSize: 32, samples: 128 }),
  );
  const levels: Float32Array[] = [];
  for (const l of env.levels) levels.push(await readHalfTextureLevel(device, env.levelTextures[l.level], 4, 0));
  return { env, levels };
}

function finiteNonNegative(levels: Float32Array[]): boolean {
  return levels.every((level) => level.every((v) => Number.isFinite(v) && v >= 0));
}

beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('environment-stability'));
}, 120_000);
afterAll(() => device?.destroy());

describe('IBL stability on photo, gain-map and EXR extremes', () => {
  it('an all-white photo is a furnace at the highlight peak on every level', async () => {
    const white = new Uint8Array(W * H * 4).fill(255);
    const image = await decodeEnvironmentBytes(encodePng({ width: W, height: H, data: white, channels: 4 }));
    const { env, levels } = await levelsOf(image);
    expect(finiteNonNegative(levels)).toBe(true);
    for (const level of levels) {
      for (let i = 0; i < level.length; i++) {
        if (i % 4 === 3) continue; // alpha
        expect(Math.abs(level[i]! / env.scale - DEFAULT_HIGHLIGHT_PEAK) / DEFAULT_HIGHLIGHT_PEAK).toBeLessThan(2e-3);
      }
    }
  }, 300_000);

  it('a gain-map JPEG at the largest boost (2^32) builds finite levels, pre-scaled into f16', async () => {
    const params = {
      gainMapMin: 0,
      gainMapMax: 32,
      gamma: 1,
      offsetSdr: 1 / 64,
      offsetHdr: 1 / 64,
      hdrCapacityMin: 0,
      hdrCapacityMax: 32,
    };
    const hdr = new Float32Array(W * H * 3).map((_, i) => (i % 97 === 0 ? 2 ** 31 : 0.5));
    const image = await decodeEnvironmentBytes(writeGainMapJpeg(hdr, W, H, params));
    const { env, levels } = await levelsOf(image);
    expect(env.maxRadiance).toBeGreaterThan(2 ** 30);
    expect(env.scale).toBeLessThan(1);
    expect(finiteNonNegative(levels)).toBe(true);
  }, 300_000);

  it('an EXR with NaN, ±Inf and negative half samples builds finite, non-negative levels and counts what it replaced', async () => {
    const values = (c: number) => new Float32Array(W * H).map((_, i) => 0.2 + 0.1 * c + (i % 7) * 0.05);
    const r = values(0);
    r.set([NaN, Infinity, -Infinity, -2, 65504], 100);
    const channels = [
      { name: 'R', type: 'half' as const, values: r },
      { name: 'G', type: 'half' as const, values: values(1) },
      { name: 'B', type: 'half' as const, values: values(2) },
    ];
    const image = await decodeEnvironmentBytes(writeExr(W, H, channels, 'zip'));
    const { env, levels } = await levelsOf(image);
    expect(env.sanitized).toEqual({ nan: 1, inf: 2, negative: 1 });
    expect(finiteNonNegative(levels)).toBe(true);
  }, 300_000);
});
