import type { UniformLayout } from '../gpu/uniform-layout.ts';
import { STUDIO_ENV_MAX_LIGHTS } from './studio-env-lights.ts';

// The uniform structs of the environment precompute shaders (shaders/ibl/), one table each; the builders write
// through them and tests/gpu/uniform-layouts.test.ts checks them against the WGSL.

export const ATLAS_LEVEL_LAYOUT: UniformLayout<'level'> = {
  struct: 'AtlasLevel',
  shader: 'ibl/cube-atlas-build.wgsl',
  size: 16,
  fields: { level: { offset: 0, type: 'vec4u' } },
};

export const LOGIT_ENCODE_PARAMS_LAYOUT: UniformLayout<'size' | 'dstOffset'> = {
  struct: 'Params',
  shader: 'ibl/equirect-to-logit-cube.wgsl',
  size: 8,
  fields: { size: { offset: 0, type: 'u32' }, dstOffset: { offset: 4, type: 'u32' } },
};

export const LOGIT_DOWNSAMPLE_PARAMS_LAYOUT: UniformLayout<'size' | 'srcOffset' | 'dstOffset'> = {
  struct: 'Params',
  shader: 'ibl/logit-cube-downsample.wgsl',
  size: 12,
  fields: {
    size: { offset: 0, type: 'u32' },
    srcOffset: { offset: 4, type: 'u32' },
    dstOffset: { offset: 8, type: 'u32' },
  },
};

export const LOGIT_FILTER_PARAMS_LAYOUT: UniformLayout<'size' | 'srcOffset' | 'alphaSq' | 'coneCosine'> = {
  struct: 'Params',
  shader: 'ibl/logit-cube-ggx-filter.wgsl',
  size: 16,
  fields: {
    size: { offset: 0, type: 'u32' },
    srcOffset: { offset: 4, type: 'u32' },
    alphaSq: { offset: 8, type: 'f32' },
    coneCosine: { offset: 12, type: 'f32' },
  },
};

export const STUDIO_RESAMPLE_PARAMS_LAYOUT: UniformLayout<'size' | 'sub'> = {
  struct: 'Params',
  shader: 'ibl/studio-equirect-to-cube.wgsl',
  size: 8,
  fields: { size: { offset: 0, type: 'u32' }, sub: { offset: 4, type: 'u32' } },
};

export const STUDIO_FILTER_PARAMS_LAYOUT: UniformLayout<'size' | 'count'> = {
  struct: 'Params',
  shader: 'ibl/studio-ggx-filter.wgsl',
  size: 8,
  fields: { size: { offset: 0, type: 'u32' }, count: { offset: 4, type: 'u32' } },
};

export const STUDIO_INTEGRATE_PARAMS_LAYOUT: UniformLayout<'size' | 'alphaSq'> = {
  struct: 'Params',
  shader: 'ibl/studio-ggx-integrate.wgsl',
  size: 8,
  fields: { size: { offset: 0, type: 'u32' }, alphaSq: { offset: 4, type: 'f32' } },
};

export const BRIGHT_LIGHTS_LAYOUT: UniformLayout<'count' | 'entries'> = {
  struct: 'BrightLights',
  shader: 'ibl/studio-bright-lights.wgsl',
  size: 16 + 2 * STUDIO_ENV_MAX_LIGHTS * 16,
  fields: {
    count: { offset: 0, type: 'u32' },
    entries: { offset: 16, type: 'vec4f', count: 2 * STUDIO_ENV_MAX_LIGHTS },
  },
};

export const BRIGHT_LIGHT_LOBE_LAYOUT: UniformLayout<'alphaSq' | 'norm'> = {
  struct: 'BrightLightLobe',
  shader: 'ibl/studio-bright-lights.wgsl',
  size: 8,
  fields: { alphaSq: { offset: 0, type: 'f32' }, norm: { offset: 4, type: 'f32' } },
};

export const STUDIO_LOOKUP_PROBE_PARAMS_LAYOUT: UniformLayout<'count' | 'invScale'> = {
  struct: 'ProbeParams',
  shader: 'ibl/studio-lookup-probe.wgsl',
  size: 8,
  fields: { count: { offset: 0, type: 'u32' }, invScale: { offset: 4, type: 'f32' } },
};
