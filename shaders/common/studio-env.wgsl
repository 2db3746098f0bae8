// Runtime lookup of the `studio` environment (src/ibl/studio-env.ts): linear radiance, stored pre-multiplied by a
// power of two `scale` (so the brightest texel fits f16); the caller passes inv_scale = 1/scale from a uniform.
// Prelude constant (src/ibl/studio-env-levels.ts, studioEnvWgslConstants): STUDIO_ENV_MAX_LOD = level count − 1.
#include "common/cube-atlas.wgsl"

// Filament's runtime mapping, the exact inverse of the build's pr = 1 − sqrt(1 − lod/MAX_LOD):
// lod = MAX_LOD · r · (2 − r), roughness r (perceptual, α = r²) clamped to [0, 1].
fn studio_env_lod(roughness: f32) -> f32 {
  let r = clamp(roughness, 0.0, 1.0);
  return STUDIO_ENV_MAX_LOD * r * (2.0 - r);
}

// Prefiltered radiance along r for roughness, trilinear between the levels. `atlas` is the environment's bordered
// 2D atlas of its mips (src/ibl/cube-atlas.ts; `env_sampler` linear, clamped): two hardware bilinear samples, the seamless
// cube_load_trilinear of the precompute up to the GPU's filtering-weight precision (hardware cube filtering is not
// trusted: see cube-load.wgsl).
fn sample_studio_env(atlas: texture_2d<f32>, env_sampler: sampler, r: vec3f, roughness: f32, inv_scale: f32) -> vec3f {
  return cube_atlas_trilinear(atlas, env_sampler, r, studio_env_lod(roughness), STUDIO_ENV_MAX_LOD) * inv_scale;
}
