// The `compact` G-buffer layout (src/render/gbuffer-pass.ts, 16 B per pixel): four rgb10a2unorm targets, 12 values.
//   base    = Σw·base / GBUFFER_BASE_RANGE        the base colour's sum clamps at GBUFFER_BASE_RANGE per pixel
//   normal  = Σw·(n/2 + 1/2) = (Σw·n + α)/2       unorm holds [0, 1]: the shading takes 2·x − α back
//   albedo  = Σw·albedo
//   surface = (Σw·refl, Σw·rough, α)              α here, so no target needs an alpha channel; no depth (depth view: precise layout)
// Each blend step rounds to 1/1023 of a target's range (the normal's 2/1023): the cost in accuracy that
// bench/README.md's draw table measures against the precise layout.
// Prelude: GBUFFER_BASE_RANGE.
#include "render/gbuffer-sample.wgsl"

fn gbuffer_encode(base: vec3f, n: vec3f, albedo: vec3f, material: vec2f, depth_over_far: f32, a: f32) -> GBufferTexels {
  return GBufferTexels(vec4f(base * (a / GBUFFER_BASE_RANGE), a), vec4f((n * 0.5 + 0.5) * a, a), vec4f(albedo * a, a), vec4f(material * a, a, a));
}

fn gbuffer_decode(t: GBufferTexels) -> GBufferSample {
  let alpha = t.surface.z;
  return GBufferSample(t.base.rgb * GBUFFER_BASE_RANGE, 2.0 * t.normal.xyz - alpha, t.albedo.rgb, t.surface.xy, alpha, 0.0);
}
