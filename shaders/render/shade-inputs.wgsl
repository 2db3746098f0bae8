// What both fullscreen shading passes (shade-reference.wgsl, shade-studio.wgsl) read, at the same bindings: the
// four G-buffer targets, the environment's mips, the BRDF LUT and its sampler; the debug-view numbering (the order
// of DEBUG_VIEWS in src/render/shade-pass.ts) and the fullscreen vertex stage. Each pass declares its own uniform
// at binding 7; both start with the fields src/render/shade-uniform.ts writes (camera basis and position,
// environment rotation, background, viewport).
#include "common/shade-common.wgsl"

#include "render/debug-views.wgsl"

// "Use trained material" off: every splat's reflectance and roughness are the uniform's (a pipeline constant too).
override MATERIAL_OVERRIDE: bool = false;

// The blended (Σw·reflectance, Σw·roughness) the shading uses: the G-buffer's, or, with the override, what the
// G-buffer would hold had every splat the uniform's values (value·α), so edges blend as with trained material.
fn material_sums(surface: vec4f, alpha: f32, override_material: vec2f) -> vec2f {
  if (MATERIAL_OVERRIDE) {
    return override_material * alpha;
  }
  return surface.xy;
}

@group(0) @binding(0) var gbuffer_base: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var gbuffer_surface: texture_2d<f32>;
// The environment's mips as a bordered 2D atlas (src/ibl/cube-atlas.ts), sampled with lut_sampler (linear, clamped).
@group(0) @binding(4) var env_atlas: texture_2d<f32>;
@group(0) @binding(5) var brdf_lut: texture_2d<f32>;
@group(0) @binding(6) var lut_sampler: sampler;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  return fullscreen_triangle(i);
}
