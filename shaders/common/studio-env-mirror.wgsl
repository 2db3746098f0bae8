// The studio lookup's mirror read (level 0) with the `cube` mirror source (StudioEnvMirrorSource in
// src/ibl/studio-env-levels.ts): level 0's atlas tile, bilinearly. The `equirect` source replaces this file with
// render/studio-env-mirror-equirect.wgsl (studioEnvMirrorSources); both define studio_env_mirror with this signature.
fn studio_env_mirror(atlas: texture_2d<f32>, env_sampler: sampler, face: u32, coords: vec2f, r: vec3f) -> vec3f {
  return studio_env_level_bilinear(atlas, env_sampler, face, coords, 0u);
}
