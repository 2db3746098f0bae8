// The `precise` G-buffer layout (src/render/gbuffer-pass.ts, 24 B per pixel): base and normal rgba16float, albedo
// and surface rgb10a2unorm.
//   base    = (Σw·base, α)                        f16: the base colour is unbounded above
//   normal  = (Σw·n, α)                           f16: the reflection direction's precision
//   albedo  = (Σw·albedo, ·)                      10-bit unorm
//   surface = (Σw·refl, Σw·rough, Σw·depth/far)   10-bit unorm (depth past `far` saturates: the depth view only)
// Every target blends with the fragment's own α, so the 2-bit alpha of the unorm targets is never read.
#include "render/gbuffer-sample.wgsl"

// One fragment's premultiplied contribution (a = its α).
fn gbuffer_encode(base: vec3f, n: vec3f, albedo: vec3f, material: vec2f, depth_over_far: f32, a: f32) -> GBufferTexels {
  return GBufferTexels(vec4f(base * a, a), vec4f(n * a, a), vec4f(albedo * a, a), vec4f(material * a, depth_over_far * a, a));
}

fn gbuffer_decode(t: GBufferTexels) -> GBufferSample {
  return GBufferSample(t.base.rgb, t.normal.xyz, t.albedo.rgb, t.surface.xy, t.base.a, t.surface.z);
}
