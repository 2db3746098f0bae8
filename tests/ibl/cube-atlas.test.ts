import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { cubeAtlasSize, cubeAtlasTileOrigin } from '../../src/ibl/cube-atlas.ts';
import { buildStudioEnvironment, type StudioEnvironment } from '../../src/ibl/studio-env.ts';
import { buildReferenceEnvironmentFromImage, type ReferenceEnvironment } from '../../src/ibl/reference-env.ts';
import { studioEnvWgslConstants } from '../../src/ibl/studio-env-levels.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { lookUpEnvironment } from './env-lookup.ts';

/**
 * The shading passes read the environment from a bordered 2D atlas (src/ibl/cube-atlas.ts, common/cube-atlas.wgsl)
 * with hardware bilinear samples; the precompute reads the cube with the seamless textureLoad path
 * (common/cube-load.wgsl). The two must agree everywhere, at face edges and corners above all.
 */

describe('cube atlas layout', () => {
  it('places every face of every level in its own tile, rows stacked without gaps, inside the atlas', () => {
    for (const [base, levels] of [
      [256, 5],
      [128, 4],
      [32, 4],
      [32, 6],
      [4, 1],
      [1, 1],
    ] as const) {
      const { width, height } = cubeAtlasSize(base, levels);
      expect(width).toBe(6 * (base + 2));
      let y = 0;
      const cells = new Uint8Array(width * (height + 1));
      for (let level = 0; level < levels; level++) {
        const tile = (base >> level) + 2;
        for (let face = 0; face < 6; face++) {
          const [x0, y0] = cubeAtlasTileOrigin(base, level, face);
          expect([x0, y0]).toEqual([face * tile, y]);
          expect(x0 + tile).toBeLessThanOrEqual(width);
          for (let j = 0; j < tile; j++)
            for (let i = 0; i < tile; i++) {
              const cell = (y0 + j) * width + x0 + i;
              cells[cell]++;
            }
        }
        y += tile;
      }
      expect(height).toBe(y);
      expect(cells.every((c) => c <= 1)).toBe(true);
    }
  });

  it('rejects a base that is not a power of two, or too small for its levels', () => {
    expect(() => cubeAtlasSize(48, 3)).toThrow(RangeError);
    expect(() => cubeAtlasSize(4, 4)).toThrow(RangeError);
    expect(() => cubeAtlasSize(0, 1)).toThrow(RangeError);
  });
});

/** A map with sharp features everywhere: checker cells of very different radiance, a hot spot, colour. */
function busyMap(width: number, height: number): HdrImage {
  const random = mulberry32(17);
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < height; r++)
    for (let c = 0; c < width; c++) {
      const cell = ((r >> 2) + (c >> 2)) & 1;
      const v = (cell ? 4 : 0.05) * (0.5 + random());
      data.set([v, v * 0.6, v * (0.3 + random())], (r * width + c) * 3);
    }
  data.set([300, 200, 100], ((height >> 2) * width + (width >> 3)) * 3);
  return { width, height, data };
}

/** Directions on and around every face edge and corner (where the border texels matter), plus random ones. */
function probeDirections(): number[][] {
  const random = mulberry32(3);
  const dirs: number[][] = [];
  for (let k = 0; k < 400; k++) dirs.push([2 * random() - 1, 2 * random() - 1, 2 * random() - 1]);
  for (const e of [0, 1e-4, 0.01, 0.03, 0.08]) {
    for (const s of [1, -1])
      for (const t of [-0.9, -0.3, 0.2, 0.7]) {
        dirs.push([s, s * (1 - e), t], [s * (1 - e), t, s], [t, s, s * (1 - e)]);
      }
    for (const sx of [1, -1])
      for (const sy of [1, -1]) for (const sz of [1, -1]) dirs.push([sx, sy * (1 - e), sz * (1 - 2 * e)]);
  }
  return dirs;
}

const ROUGHNESS = [0, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1];

describe('cube atlas lookups against the seamless textureLoad path (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  let studio: StudioEnvironment;
  let studioChain: GPUTexture;
  let reference: ReferenceEnvironment;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('cube-atlas'));
    const map = busyMap(128, 64);
    studio = await withErrorScopes(device, 'studio build', () =>
      buildStudioEnvironment(device, map, {
        baseSize: 32,
        levelCount: 4,
        samples: 16,
        integrateFrom: 2,
        integrateSourceSize: 16,
      }),
    );
    // The levels (one texture each) copied into a halving mip chain, what cube_load_trilinear reads.
    studioChain = device.createTexture({
      size: [32, 32, 6],
      format: 'rgba16float',
      mipLevelCount: studio.levels.length,
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    const encoder = device.createCommandEncoder();
    studio.levelTextures.forEach((t, k) =>
      encoder.copyTextureToTexture({ texture: t }, { texture: studioChain, mipLevel: k }, [t.width, t.width, 6]),
    );
    device.queue.submit([encoder.finish()]);
    reference = await withErrorScopes(device, 'reference build', () =>
      buildReferenceEnvironmentFromImage(device, map, { baseSize: 32 }),
    );
  }, 120_000);
  afterAll(() => {
    studio?.destroy();
    studioChain?.destroy();
    reference?.destroy();
    device?.destroy();
  });

  /** The same probes (direction, roughness) through the atlas lookup and the textureLoad one: rgb per probe, each. */
  async function both(
    include: string,
    atlasCall: string,
    exactCall: string,
    prelude: string,
    atlas: GPUTextureView,
    levels: GPUTextureView,
    u: Float32Array,
  ) {
    const dirs = probeDirections();
    const probes = new Float32Array(dirs.flatMap((d) => ROUGHNESS.flatMap((r) => [...d, r])));
    const lookup = (call: string) =>
      lookUpEnvironment(device, { include, call, prelude, atlas, levels, probes, uniform: u });
    return { atlas: await lookup(atlasCall), exact: await lookup(exactCall) };
  }

  /** Largest |atlas − exact| over all probes and channels, and the largest exact value. */
  function worst(r: { atlas: Float32Array; exact: Float32Array }): { maxDiff: number; maxValue: number } {
    let maxDiff = 0,
      maxValue = 0;
    for (let i = 0; i < r.exact.length; i++) {
      maxDiff = Math.max(maxDiff, Math.abs(r.atlas[i] - r.exact[i]));
      maxValue = Math.max(maxValue, Math.abs(r.exact[i]));
    }
    return { maxDiff, maxValue };
  }

  it('studio: sample_studio_env on the atlas is cube_load_trilinear on the cube, at edges, corners and every roughness', async () => {
    const raw = await both(
      'common/studio-env.wgsl',
      'sample_studio_env(atlas, env_sampler, normalize(p.xyz), p.w, u.x)',
      'cube_load_trilinear(levels, normalize(p.xyz), studio_env_lod(p.w)) * u.x',
      studioEnvWgslConstants(
        studio.levels.length,
        undefined,
        undefined,
        studio.levels.map((l) => l.size),
      ),
      studio.atlas.view,
      studioChain.createView({ dimension: '2d-array' }),
      Float32Array.of(1 / studio.scale, 0, 0, 0),
    );
    const { maxDiff, maxValue } = worst(raw);
    console.log(
      `studio atlas vs textureLoad: max |Δ| ${maxDiff.toExponential(2)} of max value ${maxValue.toFixed(2)} over ${raw.exact.length / 3} lookups`,
    );
    expect(maxValue).toBeGreaterThan(1);
    // 8-bit filtering weights (the least a GPU may use) would allow |Δ| up to 1/512 of the largest neighbour step.
    expect(maxDiff / maxValue).toBeLessThan(1 / 512);
  });

  it('reference: sample_reference_env on the atlas is sigmoid(cube_load_trilinear) on the cube, at edges, corners and every roughness', async () => {
    const raw = await both(
      'common/reference-env.wgsl',
      'sample_reference_env(atlas, env_sampler, normalize(p.xyz), p.w)',
      'sigmoid(cube_load_trilinear(levels, normalize(p.xyz), reference_env_mip(p.w)))',
      '',
      reference.atlas.view,
      reference.texture.createView({ dimension: '2d-array' }),
      new Float32Array(4),
    );
    const { maxDiff } = worst(raw);
    console.log(
      `reference atlas vs textureLoad: max |Δ| ${maxDiff.toExponential(2)} (display values in (0, 1)) over ${raw.exact.length / 3} lookups`,
    );
    expect(maxDiff).toBeLessThan(1 / 512);
  });
});
