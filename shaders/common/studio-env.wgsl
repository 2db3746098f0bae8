// Runtime lookup of the `studio` environment (src/ibl/studio-env.ts): linear radiance, stored pre-multiplied by a
// power of two `scale` (so the brightest texel fits f16); the caller passes inv_scale = 1/scale from a uniform.
// Prelude constant (src/ibl/studio-env-levels.ts, studioEnvWgslConstants): STUDIO_ENV_MAX_LOD = level count − 1.

// Filament's runtime mapping, the exact inverse of the build's pr = 1 − sqrt(1 − lod/MAX_LOD):
// lod = MAX_LOD · r · (2 − r), roughness r (perceptual, α = r²) clamped to [0, 1].
fn studio_env_lod(roughness: f32) -> f32 {
  let r = clamp(roughness, 0.0, 1.0);
  return STUDIO_ENV_MAX_LOD * r * (2.0 - r);
}

// Prefiltered radiance along r for roughness. `samp` must filter linearly in min, mag and mip.
fn sample_studio_env(cube: texture_cube<f32>, samp: sampler, r: vec3f, roughness: f32, inv_scale: f32) -> vec3f {
  return textureSampleLevel(cube, samp, r, studio_env_lod(roughness)).rgb * inv_scale;
}
