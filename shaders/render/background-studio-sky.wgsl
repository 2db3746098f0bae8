// Studio background = the environment itself along the camera ray, in linear HDR: the equirect (stored × the
// environment's power-of-two scale, like its cube) × intensity, rotated by the same matrix as the reflections, then
// exposed and tone-mapped with the object. Bound only when the sky is the background.
#include "common/equirect.wgsl"

@group(0) @binding(8) var sky: texture_2d<f32>;

fn studio_composite(shaded: vec3f, alpha: f32, ray: vec3f, env: mat3x3f) -> vec3f {
  let sky_linear = equirect_bilinear_load(sky, env * ray) * (u.light.y * u.light.z);
  return display(shaded + sky_linear * (1.0 - alpha));
}
