// Runtime lookup of the `studio` environment (src/ibl/studio-env.ts): linear radiance, stored pre-multiplied by a
// power of two `scale` (so the brightest texel fits f16); the caller passes inv_scale = 1/scale from a uniform.
// Prelude constant (src/ibl/studio-env-levels.ts, studioEnvWgslConstants): STUDIO_ENV_MAX_LOD = level count − 1.
#include "common/cube-load.wgsl"

// Filament's runtime mapping, the exact inverse of the build's pr = 1 − sqrt(1 − lod/MAX_LOD):
// lod = MAX_LOD · r · (2 − r), roughness r (perceptual, α = r²) clamped to [0, 1].
fn studio_env_lod(roughness: f32) -> f32 {
  let r = clamp(roughness, 0.0, 1.0);
  return STUDIO_ENV_MAX_LOD * r * (2.0 - r);
}

// Prefiltered radiance along r for roughness. `levels` is the environment's 2d-array view of all mips, read by the
// seamless trilinear cube_load_trilinear (the same on every device; hardware cube filtering is not trusted).
fn sample_studio_env(levels: texture_2d_array<f32>, r: vec3f, roughness: f32, inv_scale: f32) -> vec3f {
  return cube_load_trilinear(levels, r, studio_env_lod(roughness)) * inv_scale;
}
