// Studio profile: the map's brightest pixels, taken out of the source and added to every filtered texel exactly
// (src/ibl/studio-env-lights.ts). Each light is a point l_j with e_j = (L_j − T)·Ω_j; its share of the prefiltered
// radiance at n is e_j · max(n·l_j, 0) · D_GGX(h_j) / W(α), with h_j = normalize(n + l_j) and W the lobe's
// normaliser, so the sum is Σ e_j · (n·l_j) / q_j² · norm with norm = α²/(π W) from the host and
// q = |n×h|² + (n·h)² α² = ½ (s + α² (2 − s)), s = 1 − n·l = ½ |n − l|² (no cancellation as l → n).
// The level shaders include this file when the map has lights, studio-no-bright-lights.wgsl otherwise; it holds
// group 1 so their own bindings are the same either way.

struct BrightLights {
  count: u32,
  // Light j: entries[2j] = (direction, 0), entries[2j + 1] = (excess radiance × solid angle, 0).
  entries: array<vec4f, 2u * STUDIO_ENV_MAX_LIGHTS>,
}

struct BrightLightLobe {
  alpha_sq: f32,
  norm: f32,
}

@group(1) @binding(0) var<uniform> bright_lights: BrightLights;
@group(1) @binding(1) var<uniform> bright_light_lobe: BrightLightLobe;

fn bright_light_radiance(n: vec3f) -> vec3f {
  let a2 = bright_light_lobe.alpha_sq;
  var sum = vec3f(0.0);
  for (var j = 0u; j < bright_lights.count; j++) {
    let l = bright_lights.entries[2u * j].xyz;
    let nl = dot(n, l);
    let v = n - l;
    let s = 0.5 * dot(v, v);
    let q = 0.5 * (s + a2 * (2.0 - s));
    sum += bright_lights.entries[2u * j + 1u].rgb * (max(nl, 0.0) / (q * q));
  }
  return sum * bright_light_lobe.norm;
}
