// Studio profile, stage 1: a linear equirect (already multiplied by the power-of-two scale) resampled into one cube
// level: the map into level 0 of the output (the mirror level: no filter), and the map without its brightest
// pixels (src/ibl/studio-env-lights.ts) into the base of the source chain; one dispatch and a copy when it has none.
// Each texel averages SUB×SUB bilinear reads at evenly spaced points of its face square, SUB chosen by the host so
// an equirect denser than the cube is not undersampled (SUB = 1: exactly the bilinear value at the texel centre).
#include "common/cube.wgsl"
#include "common/equirect.wgsl"

struct Params {
  size: u32,
  sub: u32,
}

@group(0) @binding(0) var equirect: texture_2d<f32>;
@group(0) @binding(1) var output: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(2) var<uniform> params: Params;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let n = params.size;
  if (id.x >= n || id.y >= n) {
    return;
  }
  let basis = cube_face_basis(id.z);
  let texel = 2.0 / f32(n);
  let corner = vec2f(id.xy) * texel - 1.0;
  var sum = vec3f(0.0);
  for (var j = 0u; j < params.sub; j++) {
    for (var i = 0u; i < params.sub; i++) {
      let f = corner + (vec2f(f32(i), f32(j)) + 0.5) * (texel / f32(params.sub));
      sum += equirect_bilinear_load(equirect, basis[2] + f.x * basis[0] + f.y * basis[1]);
    }
  }
  textureStore(output, id.xy, id.z, vec4f(sum / f32(params.sub * params.sub), 1.0));
}
