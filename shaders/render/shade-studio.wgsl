// Shading pass, `studio` mode: Ref-Gaussian's split-sum structure (refgaussian.md §2.3) evaluated in linear HDR
// on the same G-buffer sums as the reference pass, then background, exposure, tone map and the sRGB OETF.
//
// The G-buffer's base colour (SH + 0.5) and albedo live in the training images' sRGB-encoded domain and are stored
// premultiplied (Σw·x, α = Σw). They are linearised with the exact sRGB EOTF on the normalised value and
// premultiplied again, base_lin = α·EOTF(base/α) (the same for albedo), so the unnormalised-sum semantics of the
// reference stay as they are (interior pixels, α ≈ 1, are simply EOTF(base)). refl and rough are used as the raw
// sums, like the reference. With normal = N/max(α, 1e-6), w_o = −ray, NdotV = w_o·normal, R = normalize(2·normal·NdotV
// − w_o) (common/shade-common.wgsl) and (A, B) = LUT(clamp(NdotV), clamp(rough)):
//   light = intensity · sample_studio_env(R, rough)                      (linear radiance, prefiltered)
//   c     = (1 − refl)·base_lin + light·α·((0.04(1 − refl) + albedo_lin·refl)·A + B)
// The object's display colour is un-premultiplied before the (non-linear) display transform and premultiplied after,
// α·D(c/max(α, 1e-6)), with D(x) = OETF(tonemap(2^EV·max(x, 0))) clamped to [0, 1]; then
//   transparent:  out = (α·D(c/α), α)                          (what the page composites over its own colour)
//   solid bg:     out = (α·D(c/α) + bg·(1 − α), 1)             (bg in display sRGB, not tone-mapped: a white
//                                                              background stays #fff, as on the shop page itself)
//   sky:          out = (D(c + sky·(1 − α)), 1)                (sky = the environment's linear radiance along the
//                 camera ray × intensity, through the reflections' matrix: exposed and tone-mapped with the object). Debug views (VIEW, as the
// reference) replace the result; all but `env` show the raw G-buffer quantities like the reference pass does;
// `env` is D(light).
#include "common/studio-env.wgsl"
#include "render/shade-inputs.wgsl"
#include "common/tonemap.wgsl"

struct StudioShade {
  // Columns of the camera → world rotation (xyz).
  camera_x: vec4f,
  camera_y: vec4f,
  camera_z: vec4f,
  camera_pos: vec4f,
  // Environment rotation (world → environment), columns.
  env_x: vec4f,
  env_y: vec4f,
  env_z: vec4f,
  // rgb: solid background colour (display sRGB); w: 1 to draw a background (solid or sky), 0 for transparent.
  background: vec4f,
  // x, y: size in pixels; z: focal length in pixels; w: unused.
  viewport: vec4f,
  // x: reflectance, y: roughness of the material override (read only when MATERIAL_OVERRIDE).
  material: vec4f,
  // x: exposure scale 2^EV; y: environment intensity; z: 1/environment scale; w: unused.
  light: vec4f,
}

override TONE_MAP: u32 = 0u;


// TONE_MAP_CURVES' order (src/render/tonemap.ts); any other value is PBR Neutral.
const TONE_MAP_NEUTRAL: u32 = 0u;
const TONE_MAP_ACES: u32 = 1u;
const TONE_MAP_AGX: u32 = 2u;
const TONE_MAP_REINHARD: u32 = 3u;
const TONE_MAP_LINEAR: u32 = 4u;

@group(0) @binding(7) var<uniform> u: StudioShade;

// studio_composite(c, α, ray, env): the object's linear colour over the background, as display values (the sky or
// the solid colour / transparent; render/shade-studio-background-select.wgsl picks one per module).
#include "render/shade-studio-background-select.wgsl"

// Linear HDR → display value: × 2^EV, tone map (TONE_MAP), sRGB OETF.
fn display(linear: vec3f) -> vec3f {
  let x = max(linear * u.light.x, vec3f(0.0));
  var mapped: vec3f;
  if (TONE_MAP == TONE_MAP_ACES) {
    mapped = tonemap_aces_narkowicz(x);
  } else if (TONE_MAP == TONE_MAP_AGX) {
    mapped = tonemap_agx(x);
  } else if (TONE_MAP == TONE_MAP_REINHARD) {
    mapped = tonemap_reinhard(x);
  } else if (TONE_MAP == TONE_MAP_LINEAR) {
    mapped = tonemap_linear(x);
  } else {
    mapped = tonemap_pbr_neutral(x);
  }
  return clamp(linear_to_srgb(mapped), vec3f(0.0), vec3f(1.0));
}

@fragment
fn fs_main(@builtin(position) frag: vec4f) -> @location(0) vec4f {
  let g = load_gbuffer(vec2i(frag.xy));
  let alpha = g.alpha;
  let sums = material_sums(g, u.material.xy);
  let refl = sums.x;
  let rough = sums.y;
  let inv_alpha = 1.0 / max(alpha, 1e-6);

  let camera = mat3x3f(u.camera_x.xyz, u.camera_y.xyz, u.camera_z.xyz);
  let w_o = -camera_pixel_ray(frag.xy, u.viewport.xy, u.viewport.z, camera);
  let geo = surfel_shading_geometry(g.normal_sum, alpha, w_o);
  let env = mat3x3f(u.env_x.xyz, u.env_y.xyz, u.env_z.xyz);
  // Where no splat drew (α = 0) the object term is 0: the environment and LUT are not read (most of a product
  // shot's pixels), except by the env view, which shows the lookup everywhere.
  var light = vec3f(0.0);
  var fg = vec2f(0.0);
  if (alpha > 0.0 || VIEW == VIEW_ENV_AT_R) {
    light = u.light.y * sample_studio_env(env_atlas, lut_sampler, env * geo.reflected, rough, u.light.z);
    fg = textureSampleLevel(brdf_lut, lut_sampler, vec2f(clamp(geo.nov, 0.0, 1.0), clamp(rough, 0.0, 1.0)), 0.0).xy;
  }
  let base_lin = alpha * srgb_to_linear(max(g.base, vec3f(0.0)) * inv_alpha);
  let albedo_lin = alpha * srgb_to_linear(max(g.albedo, vec3f(0.0)) * inv_alpha);
  let spec_weight = (0.04 * (1.0 - refl) + albedo_lin * refl) * fg.x + fg.y;
  let shaded = (1.0 - refl) * base_lin + light * alpha * spec_weight;

  let solid = u.background.w > 0.0;
  var color: vec3f;
  switch VIEW {
    case VIEW_BASE: { color = g.base; }
    case VIEW_NORMAL: { color = geo.normal * 0.5 + 0.5; }
    case VIEW_ROUGHNESS: { color = vec3f(rough); }
    case VIEW_REFLECTANCE: { color = vec3f(refl); }
    case VIEW_ALBEDO: { color = g.albedo; }
    case VIEW_ENV_AT_R: { color = display(light); }
    case VIEW_ALPHA: { color = vec3f(alpha); }
    case VIEW_DEPTH: { color = vec3f(g.depth * inv_alpha); } // stored as depth/far
    default: {
      color = studio_composite(shaded, alpha, -w_o, env);
    }
  }
  return vec4f(clamp(color, vec3f(0.0), vec3f(1.0)), select(alpha, 1.0, solid));
}
