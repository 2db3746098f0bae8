// Colour composite, the fullscreen pass of scenes without material (2DGS, standard 3DGS): no lighting at all, the
// blended colour as it was trained (the captured images' sRGB domain) over the background,
//   out = C + bg·(1 − α)  (solid or sky: opaque),   out = (C, α)  (transparent: premultiplied, as C already is),
// clamped to [0, 1]. Debug views: base (C), alpha. Reads only the G-buffer's colour target.
#include "common/shade-common.wgsl"
#include "render/shade-frame.wgsl"

#include "render/debug-views.wgsl"

@group(0) @binding(0) var gbuffer_base: texture_2d<f32>;
@group(0) @binding(7) var<uniform> u: ShadeFrame;

// background_color(ray, env): the sky or the solid colour (render/shade-background-select.wgsl picks one per module).
#include "render/shade-background-select.wgsl"

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  return fullscreen_triangle(i);
}

@fragment
fn fs_main(@builtin(position) frag: vec4f) -> @location(0) vec4f {
  let base = textureLoad(gbuffer_base, vec2i(frag.xy), 0);
  let alpha = base.a;
  let ray = camera_pixel_ray(frag.xy, u.viewport.xy, u.viewport.z, mat3x3f(u.camera_x.xyz, u.camera_y.xyz, u.camera_z.xyz));
  let env = mat3x3f(u.env_x.xyz, u.env_y.xyz, u.env_z.xyz);
  var color = base.rgb + background_color(ray, env) * u.background.w * (1.0 - alpha);
  switch VIEW {
    case VIEW_BASE: { color = base.rgb; }
    case VIEW_ALPHA: { color = vec3f(alpha); }
    default: {}
  }
  return vec4f(clamp(color, vec3f(0.0), vec3f(1.0)), select(alpha, 1.0, u.background.w > 0.0));
}
