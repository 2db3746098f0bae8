import { RelightError } from '../errors.ts';
import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import { packUniform } from '../gpu/uniform-layout.ts';
import { ATLAS_LEVEL_LAYOUT } from './precompute-uniforms.ts';
import { levelAtlasRows } from './studio-env-levels.ts';

/**
 * A cube mip chain as one 2D texture for the shading passes: every face of every level in its own tile with a
 * one-texel border copied from the neighbouring faces (shaders/ibl/cube-atlas-build.wgsl), so one hardware
 * bilinear sample is the seamless bilinear read that common/cube-load.wgsl assembles from four textureLoads and
 * their edge tests (common/cube-atlas.wgsl). The precompute and the exact lookups keep reading the cube itself.
 *
 * Why: the studio shading pass's environment reads were nearly all of its cost (bench/README.md, draw: "Where a
 * relit frame's time goes"). The atlas costs 6·(B + 2) × Σ((B >> L) + 2) texels of rgba16float: 6.3 MB for the
 * studio profile's 256² five-level chain (the cube itself is 4.2 MB, kept for readback: the IBL report and tests).
 */
export interface CubeAtlas {
  readonly texture: GPUTexture;
  readonly view: GPUTextureView;
}

export const CUBE_ATLAS_FORMAT: GPUTextureFormat = 'rgba16float';

/** Atlas size for a chain of `levels` levels whose base face is `base` texels (a power of two ≥ 2^(levels − 1)). */
export function cubeAtlasSize(base: number, levels: number): { width: number; height: number } {
  if (!(Number.isInteger(base) && base > 0 && (base & (base - 1)) === 0 && levels >= 1 && base >> (levels - 1) >= 1)) {
    throw new RangeError(`cube atlas: base ${base} must be a power of two with ${levels} levels`);
  }
  const last = levels - 1;
  return { width: 6 * (base + 2), height: cubeAtlasTileOrigin(base, last, 0)[1] + (base >> last) + 2 };
}

/**
 * Top-left texel of face `face`'s tile at `level` (border included): x = face·(size + 2), y = Σ_{k<level} ((B >> k)
 * + 2) = 2B − 2(B >> level) + 2·level (exact while B >> level is, i.e. for every level of the chain), the closed
 * form common/cube-atlas.wgsl uses.
 */
export function cubeAtlasTileOrigin(base: number, level: number, face: number): [number, number] {
  const size = base >> level;
  return [face * (size + 2), 2 * base - 2 * size + 2 * level];
}

const pipelines = new WeakMap<GPUDevice, GPUComputePipeline>();

function buildPipeline(device: GPUDevice): GPUComputePipeline {
  let pipeline = pipelines.get(device);
  if (!pipeline) {
    pipeline = device.createComputePipeline({
      label: 'CubeAtlas.build',
      layout: 'auto',
      compute: {
        module: device.createShaderModule({
          label: 'CubeAtlas.build',
          code: composeWgsl('ibl/cube-atlas-build.wgsl', SHADER_SOURCES),
        }),
        entryPoint: 'main',
      },
    });
    pipelines.set(device, pipeline);
  }
  return pipeline;
}

/** One copied level: where it is read (a six-layer 2d-array view of one mip) and where its tiles go. */
interface AtlasPart {
  readonly source: GPUTextureView;
  readonly mip: number;
  readonly size: number;
  readonly row: number;
}

function planParts(
  device: GPUDevice,
  width: number,
  height: number,
  parts: readonly AtlasPart[],
  label: string,
): CubeAtlasPlan {
  const max = device.limits.maxTextureDimension2D;
  if (width > max || height > max)
    throw new RelightError(
      'render-unsupported',
      `${label}: the environment needs a ${width}×${height} atlas, above this device's ${max}`,
    );
  const built = buildPipeline(device);
  const texture = device.createTexture({
    label: `${label}.atlas`,
    size: [width, height],
    format: CUBE_ATLAS_FORMAT,
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.STORAGE_BINDING,
  });
  const target = texture.createView({ label: `${label}.atlasTarget` });
  const scratch: GPUBuffer[] = [];
  const bindGroups = parts.map((part) => {
    const params = device.createBuffer({
      label: 'CubeAtlas.level',
      size: ATLAS_LEVEL_LAYOUT.size,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(params, 0, packUniform(ATLAS_LEVEL_LAYOUT, { level: [part.mip, part.size, part.row, 0] }));
    scratch.push(params);
    return device.createBindGroup({
      label: 'CubeAtlas.bindGroup',
      layout: built.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: part.source },
        { binding: 1, resource: target },
        { binding: 2, resource: { buffer: params } },
      ],
    });
  });
  return {
    atlas: { texture, view: texture.createView({ label: `${label}.atlasView` }) },
    scratch,
    encode: (encoder, timestampWrites) => {
      const pass = encoder.beginComputePass(
        timestampWrites ? { label: 'CubeAtlas.build', timestampWrites } : { label: 'CubeAtlas.build' },
      );
      pass.setPipeline(built);
      bindGroups.forEach((group, k) => {
        const tile = parts[k].size + 2;
        pass.setBindGroup(0, group);
        pass.dispatchWorkgroups(Math.ceil(tile / 8), Math.ceil(tile / 8), 6);
      });
      pass.end();
    },
  };
}

/** The atlas texture and the pass that fills it, recorded where the cube's own build is (after it, in queue order). */
export interface CubeAtlasPlan {
  readonly atlas: CubeAtlas;
  /** Records one compute pass copying every mip of the cube, borders included. */
  encode(encoder: GPUCommandEncoder, timestampWrites?: GPUComputePassTimestampWrites): void;
  /** Per-level uniforms, to be released once the submitted work is done. */
  readonly scratch: readonly GPUBuffer[];
}

/** Prepares the atlas of every mip of `cube` (six layers, rgba16float, TEXTURE_BINDING). */
export function planCubeAtlas(device: GPUDevice, cube: GPUTexture, label: string): CubeAtlasPlan {
  const base = cube.width,
    levels = cube.mipLevelCount;
  const { width, height } = cubeAtlasSize(base, levels);
  const source = cube.createView({ label: `${label}.atlasSource`, dimension: '2d-array' });
  const parts = Array.from({ length: levels }, (_, level) => ({
    source,
    mip: level,
    size: base >> level,
    row: cubeAtlasTileOrigin(base, level, 0)[1],
  }));
  return planParts(device, width, height, parts, label);
}

/** Atlas size for levels of their own face sizes, stacked in rows (levelAtlasRows): 6·(largest + 2) wide. */
export function levelAtlasSize(sizes: readonly number[]): { width: number; height: number } {
  if (sizes.length === 0 || !sizes.every((s) => Number.isInteger(s) && s >= 1))
    throw new RangeError(`level atlas: face sizes [${sizes.join(', ')}] must be positive integers`);
  const last = sizes.length - 1;
  return { width: 6 * (Math.max(...sizes) + 2), height: levelAtlasRows(sizes)[last] + sizes[last] + 2 };
}

/**
 * Prepares the atlas of levels that each have their own face size (`levels[k]`: a six-layer texture, one mip), row
 * k at levelAtlasRows(sizes)[k]: what common/studio-env.wgsl reads through its STUDIO_ENV_LEVEL_* prelude constants.
 */
export function planLevelAtlas(device: GPUDevice, levels: readonly GPUTexture[], label: string): CubeAtlasPlan {
  const sizes = levels.map((t) => t.width);
  const { width, height } = levelAtlasSize(sizes);
  const rows = levelAtlasRows(sizes);
  const parts = levels.map((t, k) => ({
    source: t.createView({ label: `${label}.atlasSource${k}`, dimension: '2d-array' }),
    mip: 0,
    size: sizes[k],
    row: rows[k],
  }));
  return planParts(device, width, height, parts, label);
}
