// Background = the environment itself along the camera ray, rotated by the same matrix as the reflections, so sky
// and reflections always agree. Reference mode draws clamp(sRGB(hdr), 0.001, 0.999) (refgaussian.md §6): the value
// the reference's environment holds before the logit. Bound only when the sky is the background.
#include "common/equirect.wgsl"
#include "common/reference-env.wgsl"

@group(0) @binding(8) var sky: texture_2d<f32>;

fn background_color(ray: vec3f, env: mat3x3f) -> vec3f {
  let hdr = equirect_bilinear_load(sky, env * ray);
  return clamp(srgb_oetf(hdr), vec3f(REFERENCE_ENV_MIN_VALUE), vec3f(REFERENCE_ENV_MAX_VALUE));
}
