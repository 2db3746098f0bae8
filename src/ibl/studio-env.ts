import type { HdrImage } from './rgbe/rgbe-image.ts';
import type { SanitizeCounts } from './rgbe/rgbe-sanitize.ts';
import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import type { TimedStage } from '../gpu/stage-timer.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';
import { packUniform } from '../gpu/uniform-layout.ts';
import {
  BRIGHT_LIGHT_LOBE_LAYOUT,
  BRIGHT_LIGHTS_LAYOUT,
  STUDIO_FILTER_PARAMS_LAYOUT,
  STUDIO_INTEGRATE_PARAMS_LAYOUT,
  STUDIO_RESAMPLE_PARAMS_LAYOUT,
} from './precompute-uniforms.ts';
import { prepareStudioSource } from './studio-env-source.ts';
import { createEquirectTexture, encodeEquirectTexels, EQUIRECT_TEXEL_BYTES } from './equirect-texture.ts';
import { planLevelAtlas, type CubeAtlas } from './cube-atlas.ts';
import { studioEnvKernel } from './studio-env-kernel.ts';
import {
  extractBrightPixels,
  STUDIO_ENV_DEFAULT_LIGHTS,
  STUDIO_ENV_LIGHT_FLOATS,
  studioEnvLightNorm,
  studioEnvLightsWgslConstants,
} from './studio-env-lights.ts';
import {
  STUDIO_ENV_BASE_SIZE,
  STUDIO_ENV_DEFAULT_SAMPLES,
  STUDIO_ENV_LEVEL_COUNT,
  STUDIO_ENV_LOD_BIAS,
  STUDIO_ENV_LOD_MAPPING,
  STUDIO_ENV_SPACING,
  studioEnvLevels,
  studioEnvLobeSizes,
  type StudioEnvLevel,
  type StudioEnvLodMapping,
  type StudioEnvLevelBlend,
  STUDIO_ENV_LEVEL_BLEND,
  STUDIO_ENV_LEVELS_PER_OCTAVE,
  STUDIO_ENV_MIRROR_MAX_TEXELS,
  STUDIO_ENV_MIRROR_SOURCE,
  type StudioEnvMirrorSource,
  type StudioEnvSpacing,
} from './studio-env-levels.ts';

/**
 * The `studio` environment profile: linear HDR, GGX-prefiltered on the GPU (ibl.md §8), for the split-sum lookup
 * `sample_studio_env` (shaders/common/studio-env.wgsl).
 *
 *   equirect (sanitised, × power-of-two scale, rgba16float) → its ≤ 256 brightest pixels taken out as point lights
 *   (studio-env-lights.ts) → output level 0 = the whole map resampled to 256² (bilinear, supersampled when the
 *   equirect is denser; mirror, no filter); source cube 256² = the map without its lights, then 2×2 box mips down
 *   to 1²; levels 1…L−1 = GGX filtered importance sampling over the source chain (studio-env-kernel.ts, read
 *   seamlessly by shaders/common/cube-load.wgsl) for the glossy levels, the GGX sum over every texel of a coarse
 *   source mip (studio-ggx-integrate.wgsl) for the rough ones, each plus the exact GGX sum of the lights
 *   (shaders/ibl/studio-bright-lights.wgsl) → rgba16float cube, L mips → copied into the bordered 2D atlas the
 *   shading passes sample (cube-atlas.ts). Why each choice: studio-env-levels.ts.
 *
 * No irradiance map: Ref-Gaussian's shading has no diffuse-irradiance term. Everything is core WebGPU with default
 * limits and filterable on Safari (rgba16float sampled and written as storage, no float32 filtering, no subgroups).
 */
export interface StudioEnvironment {
  /** One cube texture (6 layers, one mip, the level's own face size) per level, rgba16float, radiance·scale in rgb. */
  readonly levelTextures: readonly GPUTexture[];
  /** The same levels as a bordered 2D atlas, what `sample_studio_env` reads (src/ibl/cube-atlas.ts, planLevelAtlas). */
  readonly atlas: CubeAtlas;
  readonly levels: readonly StudioEnvLevel[];
  /** Where the levels sit in roughness, and how the lookup picks and mixes them (studio-env-levels.ts). */
  readonly spacing: StudioEnvSpacing;
  readonly lodMapping: StudioEnvLodMapping;
  readonly levelBlend: StudioEnvLevelBlend;
  /** The solid-angle spacing's levels per doubling of α (1 elsewhere: unused by the other spacings). */
  readonly levelsPerOctave: number;
  /** Where the lookup reads the mirror (level 0): the atlas, or `mirrorTexture` (studio-env-levels.ts). */
  readonly mirrorSource: StudioEnvMirrorSource;
  /**
   * With the `equirect` mirror source: the sanitised source equirect × scale (rgba16float, the whole map, lights
   * included), bound at STUDIO_ENV_MIRROR_BINDING by the passes that read the lookup; null with the `cube` one.
   */
  readonly mirrorTexture: GPUTexture | null;
  /** Stored = radiance · scale (a power of two ≤ 1); pass 1/scale to `sample_studio_env`. */
  readonly scale: number;
  /** Brightest channel of the sanitised source, unscaled. */
  readonly maxRadiance: number;
  readonly sanitized: SanitizeCounts;
  /** Bright pixels taken out of the source and summed exactly (0: the map has none above its contrast floor). */
  readonly lights: number;
  /** Share of the map's ∫ L dΩ those lights carry. */
  readonly lightEnergyShare: number;
  destroy(): void;
}

export interface StudioEnvironmentOptions {
  /** Face size of level 0 (default 256); small sizes are for tests. */
  readonly baseSize?: number;
  readonly levelCount?: number;
  /** GGX samples per level (index = level, entry 0 ignored), or one count for every filtered level. */
  readonly samples?: number | readonly number[];
  /** First level made by summing over a source mip (see STUDIO_ENV_INTEGRATE_FROM); levelCount = FIS everywhere. */
  readonly integrateFrom?: number;
  /** Face size of the source mip an 'integrate' level sums over (default 32, at most the base). */
  readonly integrateSourceSize?: number;
  readonly lodBias?: number;
  /** At most this many bright pixels become exact point lights (default 256 = STUDIO_ENV_MAX_LIGHTS; 0 = none). */
  readonly lights?: number;
  /** Where the levels sit in roughness (default STUDIO_ENV_SPACING). */
  readonly spacing?: StudioEnvSpacing;
  /** How the shading pass's lookup turns roughness into a level (default STUDIO_ENV_LOD_MAPPING). */
  readonly lodMapping?: StudioEnvLodMapping;
  /**
   * Every level's own face size (default the halving chain baseSize >> level; entry 0 must be the base), e.g.
   * studioEnvLobeSizes: levels spaced finely in α without the rough ones shrinking to a few texels.
   */
  readonly levelSizes?: readonly number[];
  /** How the lookup mixes the two levels that bracket a lobe (default STUDIO_ENV_LEVEL_BLEND). */
  readonly levelBlend?: StudioEnvLevelBlend;
  /** The solid-angle spacing's levels per doubling of α (default STUDIO_ENV_LEVELS_PER_OCTAVE = 1, Karis's rule). */
  readonly levelsPerOctave?: number;
  /**
   * Where the lookup reads the mirror (default STUDIO_ENV_MIRROR_SOURCE): `equirect` keeps the source on the GPU when
   * it has at most STUDIO_ENV_MIRROR_MAX_TEXELS pixels (else the cube's level 0: the result's mirrorSource says which).
   */
  readonly mirrorSource?: StudioEnvMirrorSource;
}

export const STUDIO_ENV_FORMAT: GPUTextureFormat = 'rgba16float';

/**
 * A build about 8× cheaper than the defaults, for swapping environments on slow devices: 16 GGX samples on level 1,
 * levels 2–4 summed over the 16² mip, 64 lights: still below three.js's PMREMGenerator's error on every level
 * (bench/README.md, pmrem).
 */
export const STUDIO_ENV_FAST_OPTIONS: StudioEnvironmentOptions = Object.freeze({
  samples: 16,
  integrateFrom: 2,
  integrateSourceSize: 16,
  lights: 64,
});

/**
 * The most accurate measured schedule, for when the build's cost matters less than the glossy lookups: 19 levels,
 * two per doubling of α (solid-angle spacing, α from 2^−8.5 to 1), each at its own face size (4/α texels, 256² down
 * to 16²), mixed geometrically, 256 GGX samples on the FIS levels; the mirror read from the source equirect and
 * (α/α_1)² of level 1 mixed into it below level 1 (the mirror-tail mix). About 2.2× the defaults' build wall time
 * (7.9× their GPU time) on an H200 for a worst error over the bundled maps of 9.9 % instead of 130 %, and 0 % at
 * the mirror instead of 14.9 % (bench/README.md, lookup: "Near the mirror").
 */
export const STUDIO_ENV_ACCURATE_OPTIONS: StudioEnvironmentOptions = Object.freeze({
  levelCount: 19,
  spacing: 'solid-angle',
  levelsPerOctave: 2,
  levelBlend: 'geometric',
  integrateFrom: 10,
  samples: 256,
  levelSizes: Object.freeze(studioEnvLobeSizes(STUDIO_ENV_BASE_SIZE, 19, 'solid-angle', 4, 16, 2)),
  mirrorSource: 'equirect',
  lodMapping: 'mirror-tail',
});

/** One separately timeable part of the build (src/gpu/stage-timer.ts). */
export type StudioEnvStage = TimedStage;

/** A recorded-but-not-submitted build: run every stage (in order), submit, then `release()` the scratch resources (freed once the submitted work is done). */
export interface StudioEnvPlan {
  readonly environment: StudioEnvironment;
  readonly stages: readonly StudioEnvStage[];
  release(): void;
}

type PipelineName = 'resample' | 'downsample' | 'filter' | 'integrate' | 'filterLit' | 'integrateLit';

const PIPELINE_FILES: Record<PipelineName, string> = {
  resample: 'ibl/studio-equirect-to-cube.wgsl',
  downsample: 'ibl/studio-cube-downsample.wgsl',
  filter: 'ibl/studio-ggx-filter.wgsl',
  integrate: 'ibl/studio-ggx-integrate.wgsl',
  filterLit: 'ibl/studio-ggx-filter.wgsl',
  integrateLit: 'ibl/studio-ggx-integrate.wgsl',
};

/** The level shaders of a map without lights include the stand-in (no bindings, nothing added), not the light sum. */
const UNLIT_SOURCES = {
  ...SHADER_SOURCES,
  'ibl/studio-bright-lights.wgsl': SHADER_SOURCES['ibl/studio-no-bright-lights.wgsl'],
};

const pipelinesPerDevice = new WeakMap<GPUDevice, Map<PipelineName, GPUComputePipeline>>();

/** Made on first use, so a device that never sees a map with lights never compiles the lit variants. */
function pipelineFor(device: GPUDevice, name: PipelineName): GPUComputePipeline {
  let cache = pipelinesPerDevice.get(device);
  if (!cache) pipelinesPerDevice.set(device, (cache = new Map()));
  let p = cache.get(name);
  if (!p) {
    const lit = name.endsWith('Lit');
    const code = composeWgsl(
      PIPELINE_FILES[name],
      lit ? SHADER_SOURCES : UNLIT_SOURCES,
      lit ? studioEnvLightsWgslConstants() : '',
    );
    p = device.createComputePipeline({
      label: `StudioEnvironment.${name}`,
      layout: 'auto',
      compute: { module: device.createShaderModule({ label: `StudioEnvironment.${name}`, code }), entryPoint: 'main' },
    });
    cache.set(name, p);
  }
  return p;
}

/** Bilinear reads per texel side so that an equirect denser than the cube is not undersampled: ceil(W/(π·size)). */
export function studioResampleFactor(equirectWidth: number, size: number): number {
  return Math.min(8, Math.max(1, Math.ceil(equirectWidth / (Math.PI * size))));
}

const kernelCache = new Map<string, Float32Array>();

function cachedKernel(roughness: number, samples: number, sourceSize: number, lodBias: number): Float32Array {
  const key = `${roughness}/${samples}/${sourceSize}/${lodBias}`;
  let k = kernelCache.get(key);
  if (!k) {
    k = studioEnvKernel({ roughness, samples, sourceSize, lodBias });
    kernelCache.set(key, k);
  }
  return k;
}

/**
 * One stage timed across several passes: the stage's start goes on its first pass, its end on its last, nothing on
 * the ones between (undefined when the pass gets neither).
 */
function spanPart(
  tw: GPUComputePassTimestampWrites | undefined,
  first: boolean,
  last: boolean,
): GPUComputePassTimestampWrites | undefined {
  if (!tw) return undefined;
  const begin =
    first && tw.beginningOfPassWriteIndex !== undefined
      ? { beginningOfPassWriteIndex: tw.beginningOfPassWriteIndex }
      : {};
  const end = last && tw.endOfPassWriteIndex !== undefined ? { endOfPassWriteIndex: tw.endOfPassWriteIndex } : {};
  return 'beginningOfPassWriteIndex' in begin || 'endOfPassWriteIndex' in end
    ? { querySet: tw.querySet, ...begin, ...end }
    : undefined;
}

/**
 * The lights' pixels as rgba16float texels in a copy-source buffer: first the map's own values (`original`, what the
 * upload holds), then the residual's, one texel per light each.
 */
function lightTexelPatches(
  device: GPUDevice,
  original: Float32Array,
  residual: HdrImage,
  pixels: Uint32Array,
): GPUBuffer {
  const n = pixels.length;
  const rgb = new Float32Array(2 * n * 3);
  rgb.set(original.subarray(0, 3 * n));
  pixels.forEach((pixel, k) => rgb.set(residual.data.subarray(3 * pixel, 3 * pixel + 3), 3 * (n + k)));
  const texels = new Uint16Array(2 * n * 4);
  encodeEquirectTexels(new Uint32Array(rgb.buffer), texels, 2 * n);
  const buffer = device.createBuffer({
    label: 'StudioEnvironment.lightTexels',
    size: texels.byteLength,
    usage: GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST,
  });
  device.queue.writeBuffer(buffer, 0, texels);
  return buffer;
}

/** Uploads the source and prepares every stage of the build without recording anything yet. */
export function planStudioEnvironment(
  device: GPUDevice,
  image: HdrImage,
  options: StudioEnvironmentOptions = {},
): StudioEnvPlan {
  const baseSize = options.baseSize ?? STUDIO_ENV_BASE_SIZE;
  const levels = studioEnvLevels(
    baseSize,
    options.levelCount ?? STUDIO_ENV_LEVEL_COUNT,
    options.samples ?? STUDIO_ENV_DEFAULT_SAMPLES,
    options.integrateFrom,
    options.integrateSourceSize,
    options.spacing ?? STUDIO_ENV_SPACING,
    options.levelSizes,
    options.levelsPerOctave ?? STUDIO_ENV_LEVELS_PER_OCTAVE,
  );
  const lodMapping = options.lodMapping ?? STUDIO_ENV_LOD_MAPPING;
  const levelBlend = options.levelBlend ?? STUDIO_ENV_LEVEL_BLEND;
  if (levelBlend !== 'linear' && levelBlend !== 'geometric')
    throw new RangeError(`studio environment: unknown level blend "${String(levelBlend)}"`);
  const mirrorSource = options.mirrorSource ?? STUDIO_ENV_MIRROR_SOURCE;
  if (mirrorSource !== 'cube' && mirrorSource !== 'equirect')
    throw new RangeError(`studio environment: unknown mirror source "${String(mirrorSource)}"`);
  if (!(['curve', 'alpha', 'mirror-tail'] as const).includes(lodMapping))
    throw new RangeError(`studio environment: unknown lod mapping "${String(lodMapping)}"`);
  const lodBias = options.lodBias ?? STUDIO_ENV_LOD_BIAS;
  const source = prepareStudioSource(image);
  // Exact in rgba16float: every scaled value is finite and ≤ 32768. The upload copies the data, so the build's own
  // scaled copy can then become the residual in place.
  const equirect = createEquirectTexture(device, source.image);
  const bright = extractBrightPixels(source.image, {
    maxCount: options.lights ?? STUDIO_ENV_DEFAULT_LIGHTS,
    inPlace: true,
  });
  const lit = bright.count > 0;
  // The residual differs from the map only at the lights' pixels: once the mirror level is resampled from the whole
  // map, those texels are overwritten in place (no second equirect texture: 268 MB for an 8192×4096 map), and put
  // back before it, so the stages can be recorded again (the stage timers repeat them).
  const lightTexels = lit ? lightTexelPatches(device, bright.original, bright.residual, bright.pixels) : undefined;
  const sourceMips = Math.log2(baseSize) + 1;
  const usage =
    GPUTextureUsage.TEXTURE_BINDING |
    GPUTextureUsage.STORAGE_BINDING |
    GPUTextureUsage.COPY_SRC |
    GPUTextureUsage.COPY_DST;
  const chain = device.createTexture({
    label: 'StudioEnvironment.sourceChain',
    size: [baseSize, baseSize, 6],
    format: STUDIO_ENV_FORMAT,
    mipLevelCount: sourceMips,
    usage,
  });
  const levelTextures = levels.map((l) =>
    device.createTexture({
      label: `StudioEnvironment.level${l.level}`,
      size: [l.size, l.size, 6],
      format: STUDIO_ENV_FORMAT,
      usage,
    }),
  );
  const levelView = (level: number) =>
    levelTextures[level].createView({ label: `StudioEnvironment.level${level}`, dimension: '2d-array' });
  // The equirect mirror keeps the upload (lights patched back in after the residual's pass, below).
  const keepEquirect =
    mirrorSource === 'equirect' && source.image.width * source.image.height <= STUDIO_ENV_MIRROR_MAX_TEXELS;
  const scratch: { destroy(): void }[] = [
    ...(keepEquirect ? [] : [equirect]),
    ...(lightTexels ? [lightTexels] : []),
    chain,
  ];
  const mipView = (t: GPUTexture, level: number, name: string) =>
    t.createView({
      label: `StudioEnvironment.${name}${level}`,
      dimension: '2d-array',
      baseMipLevel: level,
      mipLevelCount: 1,
    });
  const uniform = (name: string, words: ArrayBuffer): GPUBuffer => {
    const b = device.createBuffer({
      label: `StudioEnvironment.${name}`,
      size: Math.max(16, words.byteLength),
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(b, 0, words);
    scratch.push(b);
    return b;
  };
  const pass = (
    encoder: GPUCommandEncoder,
    name: string,
    timestampWrites: GPUComputePassTimestampWrites | undefined,
    body: (p: GPUComputePassEncoder) => void,
  ) => {
    const p = encoder.beginComputePass(
      timestampWrites
        ? { label: `StudioEnvironment.${name}`, timestampWrites }
        : { label: `StudioEnvironment.${name}` },
    );
    body(p);
    p.end();
  };
  const dispatch = (
    p: GPUComputePassEncoder,
    pipeline: GPUComputePipeline,
    entries: GPUBindGroupEntry[],
    size: number,
    lights?: GPUBindGroupEntry[],
  ) => {
    p.setPipeline(pipeline);
    p.setBindGroup(
      0,
      device.createBindGroup({ label: `${pipeline.label}.bindGroup`, layout: pipeline.getBindGroupLayout(0), entries }),
    );
    if (lights)
      p.setBindGroup(
        1,
        device.createBindGroup({
          label: `${pipeline.label}.lights`,
          layout: pipeline.getBindGroupLayout(1),
          entries: lights,
        }),
      );
    p.dispatchWorkgroups(Math.ceil(size / 8), Math.ceil(size / 8), 6);
  };
  // Lights (when the map has any): one uniform array for every level, and per level α² and the normaliser.
  let lightsBuffer: GPUBuffer | undefined;
  if (lit) {
    lightsBuffer = uniform(
      'lights',
      packUniform(BRIGHT_LIGHTS_LAYOUT, {
        count: bright.count,
        entries: bright.lights.subarray(0, bright.count * STUDIO_ENV_LIGHT_FLOATS),
      }),
    );
  }
  const lightEntries = (l: StudioEnvLevel): GPUBindGroupEntry[] | undefined => {
    if (!lightsBuffer) return undefined;
    const alphaSq = l.roughness ** 4;
    const lobe = uniform(
      `lightLobe${l.level}`,
      packUniform(BRIGHT_LIGHT_LOBE_LAYOUT, { alphaSq, norm: studioEnvLightNorm(alphaSq) }, 16),
    );
    return [
      { binding: 0, resource: { buffer: lightsBuffer } },
      { binding: 1, resource: { buffer: lobe } },
    ];
  };

  const stages: StudioEnvStage[] = [];
  const resampleParams = uniform(
    'resampleParams',
    packUniform(
      STUDIO_RESAMPLE_PARAMS_LAYOUT,
      { size: baseSize, sub: studioResampleFactor(source.image.width, baseSize) },
      16,
    ),
  );
  const resample = (p: GPUComputePassEncoder, from: GPUTexture, to: GPUTextureView) =>
    dispatch(
      p,
      pipelineFor(device, 'resample'),
      [
        { binding: 0, resource: from.createView({ label: `${from.label}.view` }) },
        { binding: 1, resource: to },
        { binding: 2, resource: { buffer: resampleParams } },
      ],
      baseSize,
    );
  stages.push({
    name: 'resample',
    encode: (encoder, tw) => {
      // Without lights the mirror level is a copy of the source chain's base. With lights it is the whole map, and the
      // chain the residual: the lights' texels are patched between the two passes (the encoder keeps them in order).
      if (!lightTexels) {
        pass(encoder, 'resample', tw, (p) => resample(p, equirect, mipView(chain, 0, 'sourceLevel')));
        encoder.copyTextureToTexture({ texture: chain, mipLevel: 0 }, { texture: levelTextures[0], mipLevel: 0 }, [
          baseSize,
          baseSize,
          6,
        ]);
        return;
      }
      const patch = (which: 0 | 1) =>
        bright.pixels.forEach((pixel, k) =>
          encoder.copyBufferToTexture(
            { buffer: lightTexels, offset: (which * bright.count + k) * EQUIRECT_TEXEL_BYTES },
            { texture: equirect, origin: [pixel % source.image.width, Math.floor(pixel / source.image.width)] },
            [1, 1],
          ),
        );
      patch(0);
      pass(encoder, 'resampleMirror', spanPart(tw, true, false), (p) => resample(p, equirect, levelView(0)));
      patch(1);
      pass(encoder, 'resampleResidual', spanPart(tw, false, true), (p) =>
        resample(p, equirect, mipView(chain, 0, 'sourceLevel')),
      );
      if (keepEquirect) patch(0);
    },
  });
  stages.push({
    name: 'source-mips',
    encode: (encoder, tw) => {
      for (let k = 1; k < sourceMips; k++) {
        pass(encoder, `sourceMip${k}`, spanPart(tw, k === 1, k === sourceMips - 1), (p) =>
          dispatch(
            p,
            pipelineFor(device, 'downsample'),
            [
              { binding: 0, resource: mipView(chain, k - 1, 'sourceLevel') },
              { binding: 1, resource: mipView(chain, k, 'sourceLevel') },
            ],
            baseSize >> k,
          ),
        );
      }
    },
  });
  const chainView = chain.createView({ label: 'StudioEnvironment.sourceChain', dimension: '2d-array' });
  for (const l of levels) {
    if (l.method === 'integrate') {
      const buffer = uniform(
        `integrateParams${l.level}`,
        packUniform(STUDIO_INTEGRATE_PARAMS_LAYOUT, { size: l.size, alphaSq: l.roughness ** 4 }, 16),
      );
      const lights = lightEntries(l);
      stages.push({
        name: `level${l.level}`,
        encode: (encoder, tw) =>
          pass(encoder, `integrate${l.level}`, tw, (p) =>
            dispatch(
              p,
              pipelineFor(device, lit ? 'integrateLit' : 'integrate'),
              [
                // The level table's count for an integrate level is every texel of the mip it sums: 6·(face size)².
                { binding: 0, resource: mipView(chain, Math.log2(baseSize / Math.sqrt(l.samples / 6)), 'sourceLevel') },
                { binding: 1, resource: levelView(l.level) },
                { binding: 2, resource: { buffer } },
              ],
              l.size,
              lights,
            ),
          ),
      });
    }
    if (l.method !== 'fis') continue;
    const kernel = cachedKernel(l.roughness, l.samples, baseSize, lodBias);
    const kernelBuffer = device.createBuffer({
      label: `StudioEnvironment.kernel${l.level}`,
      size: kernel.byteLength,
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(kernelBuffer, 0, kernel);
    scratch.push(kernelBuffer);
    const params = uniform(
      `filterParams${l.level}`,
      packUniform(STUDIO_FILTER_PARAMS_LAYOUT, { size: l.size, count: kernel.length / 4 }, 16),
    );
    const lights = lightEntries(l);
    stages.push({
      name: `level${l.level}`,
      encode: (encoder, tw) =>
        pass(encoder, `filter${l.level}`, tw, (p) =>
          dispatch(
            p,
            pipelineFor(device, lit ? 'filterLit' : 'filter'),
            [
              { binding: 0, resource: chainView },
              { binding: 1, resource: { buffer: kernelBuffer } },
              { binding: 2, resource: levelView(l.level) },
              { binding: 3, resource: { buffer: params } },
            ],
            l.size,
            lights,
          ),
        ),
    });
  }

  const atlas = planLevelAtlas(device, levelTextures, 'StudioEnvironment');
  scratch.push(...atlas.scratch);
  stages.push({ name: 'atlas', encode: (encoder, tw) => atlas.encode(encoder, tw) });

  const environment: StudioEnvironment = {
    levelTextures,
    atlas: atlas.atlas,
    levels,
    spacing: options.spacing ?? STUDIO_ENV_SPACING,
    lodMapping,
    levelBlend,
    levelsPerOctave: options.levelsPerOctave ?? STUDIO_ENV_LEVELS_PER_OCTAVE,
    mirrorSource: keepEquirect ? 'equirect' : 'cube',
    mirrorTexture: keepEquirect ? equirect : null,
    scale: source.scale,
    maxRadiance: source.maxRadiance,
    sanitized: source.sanitized,
    lights: bright.count,
    lightEnergyShare: bright.energyShare,
    destroy: () => {
      for (const t of levelTextures) t.destroy();
      atlas.atlas.texture.destroy();
      if (keepEquirect) equirect.destroy();
    },
  };
  return { environment, stages, release: () => releaseAfterSubmittedWork(device, scratch) };
}

/**
 * Records the whole build on the device's queue and returns the result (usable at once; the queue orders it).
 * `image` is not modified (a copy is sanitised; see `sanitized` in the result).
 */
export function buildStudioEnvironment(
  device: GPUDevice,
  image: HdrImage,
  options: StudioEnvironmentOptions = {},
): StudioEnvironment {
  const plan = planStudioEnvironment(device, image, options);
  const encoder = device.createCommandEncoder({ label: 'StudioEnvironment.encoder' });
  for (const s of plan.stages) s.encode(encoder);
  device.queue.submit([encoder.finish()]);
  plan.release();
  return plan.environment;
}
