// Ref-Gaussian's environment encoding (EnvLight, refgaussian.md §3): the cube stores logits of display-encoded
// radiance, mips are built and filtered in logit space, and the radiance is sigmoid(trilinear sample).
#include "common/cube-atlas.wgsl"

const REFERENCE_ENV_MIN_VALUE: f32 = 0.001;
const REFERENCE_ENV_MAX_VALUE: f32 = 0.999;
const REFERENCE_ENV_MIN_ROUGHNESS: f32 = 0.08;
const REFERENCE_ENV_MID_ROUGHNESS: f32 = 0.5;
// reference_env_mip's largest value: the chain has 4 levels.
const REFERENCE_ENV_LAST_LEVEL: f32 = 3.0;

// Exact sRGB OETF as Ref-Gaussian's `linear_to_srgb`: 12.92 x below 0.0031308, else 1.055 x^(1/2.4) - 0.055.
fn srgb_oetf(x: vec3f) -> vec3f {
  let curve = 1.055 * pow(max(x, vec3f(0.0031308)), vec3f(1.0 / 2.4)) - 0.055;
  return select(curve, 12.92 * x, x <= vec3f(0.0031308));
}

fn logit(p: vec3f) -> vec3f {
  return log(p / (1.0 - p));
}

fn sigmoid(x: vec3f) -> vec3f {
  return 1.0 / (1.0 + exp(-x));
}

// EnvLight.load: linear radiance → sRGB OETF → clamp [0.001, 0.999] → logit. Bounded to ±6.9068 for any input,
// so suns of any brightness stay finite (inputs must be finite: sanitise before upload).
fn reference_env_encode(linear: vec3f) -> vec3f {
  return logit(clamp(srgb_oetf(linear), vec3f(REFERENCE_ENV_MIN_VALUE), vec3f(REFERENCE_ENV_MAX_VALUE)));
}

// EnvLight.get_mip for a 4-level chain (roughness 0.08, 0.29, 0.5 on levels 0..2, 1.0 on level 3):
// r < 0.5 ? (clamp(r, 0.08, 0.5) - 0.08) / 0.42 · 2 : (clamp(r, 0.5, 1) - 0.5) / 0.5 + 2.
fn reference_env_mip(roughness: f32) -> f32 {
  if (roughness < REFERENCE_ENV_MID_ROUGHNESS) {
    let r = clamp(roughness, REFERENCE_ENV_MIN_ROUGHNESS, REFERENCE_ENV_MID_ROUGHNESS);
    return (r - REFERENCE_ENV_MIN_ROUGHNESS) / (REFERENCE_ENV_MID_ROUGHNESS - REFERENCE_ENV_MIN_ROUGHNESS) * 2.0;
  }
  return (clamp(roughness, REFERENCE_ENV_MID_ROUGHNESS, 1.0) - REFERENCE_ENV_MID_ROUGHNESS) / (1.0 - REFERENCE_ENV_MID_ROUGHNESS) + 2.0;
}

// Radiance (display-encoded, in (0, 1)) along direction r for roughness: the sigmoid comes after the trilinear
// interpolation of logits, never before. `atlas` is the environment's bordered 2D atlas of its mips
// (src/ibl/cube-atlas.ts; `env_sampler` linear, clamped): the seamless trilinear read of cube-load.wgsl in two hardware
// bilinear samples (hardware cube filtering is not trusted).
fn sample_reference_env(atlas: texture_2d<f32>, env_sampler: sampler, r: vec3f, roughness: f32) -> vec3f {
  return sigmoid(cube_atlas_trilinear(atlas, env_sampler, r, reference_env_mip(roughness), REFERENCE_ENV_LAST_LEVEL));
}
