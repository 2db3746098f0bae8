// Shading pass, `reference` mode: Ref-Gaussian's render_surfel per pixel on the G-buffer's unnormalised sums
// (refgaussian.md §2.3), fullscreen, once per pixel:
//   normal = N/max(α, 1e-6) (not renormalised), w_o = −ray, NdotV = w_o·normal, R = normalize(2·normal·NdotV − w_o),
//   (A, B) = LUT(clamp(NdotV), clamp(rough)), light = sigmoid(trilinear logits at R, get_mip(rough)),
//   final = (1 − refl)·base + light·α·((0.04(1 − refl) + albedo·refl)·A + B) + bg·(1 − α), clamped to [0, 1],
// in the training images' sRGB domain (no tone map, no OETF). Debug views replace `final` (VIEW, below).
#include "common/reference-env.wgsl"
#include "render/shade-inputs.wgsl"

#include "render/shade-frame.wgsl"

@group(0) @binding(7) var<uniform> u: ShadeFrame;

// background_color(ray, env): the sky or the solid colour (render/shade-background-select.wgsl picks one per module).
#include "render/shade-background-select.wgsl"

@fragment
fn fs_main(@builtin(position) frag: vec4f) -> @location(0) vec4f {
  let g = load_gbuffer(vec2i(frag.xy));
  let alpha = g.alpha;
  let sums = material_sums(g, u.material.xy);
  let refl = sums.x;
  let rough = sums.y;

  let w_o = -camera_pixel_ray(frag.xy, u.viewport.xy, u.viewport.z, mat3x3f(u.camera_x.xyz, u.camera_y.xyz, u.camera_z.xyz));
  let geometry = surfel_shading_geometry(g.normal_sum, alpha, w_o);
  let n = geometry.normal;
  let nov = geometry.nov;
  let r = geometry.reflected;
  let env = mat3x3f(u.env_x.xyz, u.env_y.xyz, u.env_z.xyz);
  // Where no splat drew (α = 0) the object term is 0: the environment and LUT are not read, except by the env view.
  var light = vec3f(0.0);
  var fg = vec2f(0.0);
  if (alpha > 0.0 || VIEW == VIEW_ENV_AT_R) {
    light = sample_reference_env(env_atlas, lut_sampler, env * r, rough);
    fg = textureSampleLevel(brdf_lut, lut_sampler, vec2f(clamp(nov, 0.0, 1.0), clamp(rough, 0.0, 1.0)), 0.0).xy;
  }
  let spec_weight = (0.04 * (1.0 - refl) + g.albedo * refl) * fg.x + fg.y;
  let bg = background_color(-w_o, env) * u.background.w;
  var color = (1.0 - refl) * g.base + light * alpha * spec_weight + bg * (1.0 - alpha);
  switch VIEW {
    case VIEW_BASE: { color = g.base; }
    case VIEW_NORMAL: { color = n * 0.5 + 0.5; }
    case VIEW_ROUGHNESS: { color = vec3f(rough); }
    case VIEW_REFLECTANCE: { color = vec3f(refl); }
    case VIEW_ALBEDO: { color = g.albedo; }
    case VIEW_ENV_AT_R: { color = light; }
    case VIEW_ALPHA: { color = vec3f(alpha); }
    case VIEW_DEPTH: { color = vec3f(g.depth / max(alpha, 1e-6)); } // stored as depth/far
    default: {}
  }
  let out_alpha = select(alpha, 1.0, u.background.w > 0.0);
  return vec4f(clamp(color, vec3f(0.0), vec3f(1.0)), out_alpha);
}
