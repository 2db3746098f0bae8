// Studio profile, stage 3 (rough levels): one GGX-prefiltered level integrated over EVERY texel of a coarse source
// mip instead of sampled (ibl.md §8, as three.js's newest PMREM does for its roughest levels): deterministic, so a
// small bright light cannot become a firefly, and exact up to the source mip's resolution. Each texel n is
//   Σ L_j · w_j / Σ w_j,  w_j = max(n·l_j, 0) · D_GGX(n·h_j) · Ω_j,  h_j = normalize(n + l_j),
// l_j and Ω_j the centre direction and solid angle of source texel j (the kernel of prefilteredRadiance).
#include "common/cube.wgsl"
#include "common/ggx.wgsl"

struct Params {
  size: u32,
  alpha_sq: f32,
}

@group(0) @binding(0) var source: texture_2d_array<f32>;
@group(0) @binding(1) var output: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(2) var<uniform> params: Params;

// Solid angle of texel (x, y) of an N×N face from the Jacobian at its centre: (2/N)² / (1 + fx² + fy²)^(3/2).
// Within 0.4 % of the exact value for N ≥ 16, 0.1 % for N ≥ 32 (src/ibl/cube-solid-angle.ts: the exact float64 form), smooth, and
// free of the cancellation of the exact four-atan2 form, which SwiftShader returned as negative on some texels.
fn cube_texel_solid_angle(texel: vec2u, size: u32) -> f32 {
  let step = 2.0 / f32(size);
  let f = (vec2f(texel) + 0.5) * step - 1.0;
  let r2 = 1.0 + dot(f, f);
  return step * step / (r2 * sqrt(r2));
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let size = params.size;
  if (id.x >= size || id.y >= size) {
    return;
  }
  let n = cube_texel_direction(id.z, id.xy, size);
  let src_size = textureDimensions(source).x;
  var sum = vec3f(0.0);
  var weight = 0.0;
  for (var face = 0u; face < 6u; face++) {
    for (var y = 0u; y < src_size; y++) {
      for (var x = 0u; x < src_size; x++) {
        let l = cube_texel_direction(face, vec2u(x, y), src_size);
        let nl = dot(n, l);
        if (nl > 0.0) {
          let w = nl * ggx_ndf(n, normalize(n + l), params.alpha_sq) * cube_texel_solid_angle(vec2u(x, y), src_size);
          sum += w * textureLoad(source, vec2u(x, y), face, 0).rgb;
          weight += w;
        }
      }
    }
  }
  textureStore(output, id.xy, id.z, vec4f(sum / weight, 1.0));
}
