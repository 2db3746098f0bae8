// The studio lookup's mirror read (level 0) with the `equirect` mirror source (StudioEnvMirrorSource in
// src/ibl/studio-env-levels.ts): the sanitised source equirect, stored × the environment's scale like the atlas, read
// bilinearly from textureLoad as the float64 reference reads the map (no second resampling through a cube face).
// Binding 9 is STUDIO_ENV_MIRROR_BINDING, free in every shader that includes common/studio-env.wgsl.
#include "common/equirect.wgsl"

@group(0) @binding(9) var env_mirror: texture_2d<f32>;

fn studio_env_mirror(atlas: texture_2d<f32>, env_sampler: sampler, face: u32, coords: vec2f, r: vec3f) -> vec3f {
  return equirect_bilinear_load(env_mirror, r);
}
