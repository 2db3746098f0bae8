// Studio profile, stage 3 (rough levels): one GGX-prefiltered level integrated over EVERY texel of a coarse source
// mip instead of sampled (ibl.md §8, as three.js's newest PMREM does for its roughest levels): deterministic, so a
// small bright light cannot become a firefly, and exact up to the source mip's resolution. Each texel n is
//   Σ L_j · w_j / Σ w_j,  w_j = max(n·l_j, 0) · D_GGX(n·h_j) · Ω_j,  h_j = normalize(n + l_j),
// l_j and Ω_j the centre direction and solid angle of source texel j (the kernel of prefilteredRadiance). The
// source is the map without its brightest pixels; they are added exactly (ibl/studio-bright-lights.wgsl).
#include "common/cube.wgsl"
#include "common/ggx.wgsl"
#include "ibl/studio-bright-lights.wgsl"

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

// The 64 invocations of a workgroup share the source: each tile of 64 source texels is read once per workgroup
// (direction, Ω and Ω·L into workgroup memory), not once per output texel, and D comes from n·l alone.
const TILE: u32 = 64u;
var<workgroup> tile_dir_omega: array<vec4f, TILE>;
var<workgroup> tile_radiance: array<vec3f, TILE>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u, @builtin(local_invocation_index) local: u32) {
  let size = params.size;
  // Every invocation takes part in the tile loads and barriers; only those inside the face write a texel.
  let inside = id.x < size && id.y < size;
  let n = cube_texel_direction(id.z, min(id.xy, vec2u(size - 1u)), size);
  let src_size = textureDimensions(source).x;
  let texels = 6u * src_size * src_size;
  let lobe = ggx_lobe_constants(params.alpha_sq);
  var sum = vec3f(0.0);
  var weight = 0.0;
  for (var start = 0u; start < texels; start += TILE) {
    let j = start + local;
    var entry = vec4f(0.0);
    var radiance = vec3f(0.0);
    if (j < texels) {
      let face = j / (src_size * src_size);
      let texel = vec2u(j % src_size, (j / src_size) % src_size);
      let omega = cube_texel_solid_angle(texel, src_size);
      entry = vec4f(cube_texel_direction(face, texel, src_size), omega);
      radiance = omega * textureLoad(source, texel, face, 0).rgb;
    }
    workgroupBarrier();
    tile_dir_omega[local] = entry;
    tile_radiance[local] = radiance;
    workgroupBarrier();
    for (var k = 0u; k < TILE; k++) {
      let e = tile_dir_omega[k];
      // max(n·l, 0) in place of a branch: the lanes of a SIMD group would take both sides anyway.
      let w = ggx_lobe_of_nl(max(dot(n, e.xyz), 0.0), lobe);
      sum += w * tile_radiance[k];
      weight += w * e.w;
    }
  }
  if (inside) {
    textureStore(output, id.xy, id.z, vec4f(sum / weight + bright_light_radiance(n), 1.0));
  }
}
