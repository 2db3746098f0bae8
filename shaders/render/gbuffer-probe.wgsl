// Reads the relit G-buffer at a few pixels (src/render/gbuffer-probe.ts: hotspot occlusion and picking) through
// the layout's own decode (render/gbuffer-layout-select.wgsl), so no texel format is decoded on the CPU.
#include "render/gbuffer-layout-select.wgsl"

@group(0) @binding(0) var gbuffer_base: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var gbuffer_surface: texture_2d<f32>;
// Pixel indices to read, already inside the targets.
@group(0) @binding(4) var<storage, read> pixels: array<vec2u>;
// Two texels per pixel: (α, Σw·depth/far, 0, 0) and (Σw·n, 0).
@group(0) @binding(5) var<storage, read_write> samples: array<vec4f>;

@compute @workgroup_size(64)
fn probe(@builtin(global_invocation_id) id: vec3u) {
  let i = id.x;
  if (i >= arrayLength(&pixels)) {
    return;
  }
  let texel = vec2i(pixels[i]);
  let g = gbuffer_decode(GBufferTexels(
    textureLoad(gbuffer_base, texel, 0), textureLoad(gbuffer_normal, texel, 0),
    textureLoad(gbuffer_albedo, texel, 0), textureLoad(gbuffer_surface, texel, 0)));
  samples[2u * i] = vec4f(g.alpha, g.depth, 0.0, 0.0);
  samples[2u * i + 1u] = vec4f(g.normal_sum, 0.0);
}
