// What both fullscreen shading passes (shade-reference.wgsl, shade-studio.wgsl) read, at the same bindings: the
// four G-buffer targets, the environment's mips, the BRDF LUT and its sampler; the debug-view numbering (the order
// of DEBUG_VIEWS in src/render/shade-pass.ts) and the fullscreen vertex stage. Each pass declares its own uniform
// at binding 7; both start with the fields src/render/shade-uniform.ts writes (camera basis and position,
// environment rotation, background, viewport).
#include "common/shade-common.wgsl"

// The debug view, a pipeline constant: each view is its own pipeline, so no pixel pays for a branch.
override VIEW: u32 = 0u;

const VIEW_SHADED: u32 = 0u;
const VIEW_BASE: u32 = 1u;
const VIEW_NORMAL: u32 = 2u;
const VIEW_ROUGHNESS: u32 = 3u;
const VIEW_REFLECTANCE: u32 = 4u;
const VIEW_ALBEDO: u32 = 5u;
const VIEW_ENV_AT_R: u32 = 6u;
const VIEW_ALPHA: u32 = 7u;
const VIEW_DEPTH: u32 = 8u;

@group(0) @binding(0) var gbuffer_base: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var gbuffer_surface: texture_2d<f32>;
@group(0) @binding(4) var env_levels: texture_2d_array<f32>;
@group(0) @binding(5) var brdf_lut: texture_2d<f32>;
@group(0) @binding(6) var lut_sampler: sampler;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  return fullscreen_triangle(i);
}
