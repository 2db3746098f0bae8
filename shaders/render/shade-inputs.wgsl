// What both fullscreen shading passes (shade-reference.wgsl, shade-studio.wgsl) read, at the same bindings: the
// four G-buffer targets (decoded by the layout render/gbuffer-layout-select.wgsl picks), the environment's mips,
// the BRDF LUT and its sampler; the debug-view numbering (the order of DEBUG_VIEWS in src/render/shade-pass.ts) and
// the fullscreen vertex stage. Each pass declares its own uniform at binding 7; both start with the fields
// src/render/shade-uniform.ts writes (camera basis and position, environment rotation, background, viewport).
#include "common/shade-common.wgsl"
#include "render/gbuffer-layout-select.wgsl"

#include "render/debug-views.wgsl"

// "Use trained material" off: every splat's reflectance and roughness are the uniform's (a pipeline constant too).
override MATERIAL_OVERRIDE: bool = false;

// The blended (Σw·reflectance, Σw·roughness) the shading uses: the G-buffer's, or, with the override, what the
// G-buffer would hold had every splat the uniform's values (value·α), so edges blend as with trained material.
fn material_sums(g: GBufferSample, override_material: vec2f) -> vec2f {
  if (MATERIAL_OVERRIDE) {
    return override_material * g.alpha;
  }
  return g.material;
}

@group(0) @binding(0) var gbuffer_base: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var gbuffer_surface: texture_2d<f32>;
// The environment's mips as a bordered 2D atlas (src/ibl/cube-atlas.ts), sampled with lut_sampler (linear, clamped).
@group(0) @binding(4) var env_atlas: texture_2d<f32>;
@group(0) @binding(5) var brdf_lut: texture_2d<f32>;
@group(0) @binding(6) var lut_sampler: sampler;

// One pixel's sums, decoded from the layout's four texels.
fn load_gbuffer(texel: vec2i) -> GBufferSample {
  return gbuffer_decode(GBufferTexels(
    textureLoad(gbuffer_base, texel, 0), textureLoad(gbuffer_normal, texel, 0),
    textureLoad(gbuffer_albedo, texel, 0), textureLoad(gbuffer_surface, texel, 0)));
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  return fullscreen_triangle(i);
}
