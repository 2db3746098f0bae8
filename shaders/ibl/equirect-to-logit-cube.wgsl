// EnvLight.load → latlong_to_cubemap: each texel of the level-0 logit cube samples the equirect along its
// direction with nvdiffrast's 'linear' filter and default 'wrap' boundary in u AND v (row -1 is the bottom row,
// as in the reference), the bilinear blend taken over per-texel logits (logit first, then interpolate).
// Manual bilinear from textureLoad: exact f32 weights on every device, like nvdiffrast.
#include "common/cube.wgsl"
#include "common/equirect.wgsl"
#include "common/reference-env.wgsl"

struct Params {
  size: u32,       // cube face size
  dst_offset: u32, // first texel of the level in `cube`
}

@group(0) @binding(0) var equirect: texture_2d<f32>;
@group(0) @binding(1) var<storage, read_write> cube: array<vec4f>;
@group(0) @binding(2) var<uniform> params: Params;

fn logit_tap(p: vec2i, dims: vec2i) -> vec3f {
  let wrapped = ((p % dims) + dims) % dims;
  return reference_env_encode(textureLoad(equirect, wrapped, 0).rgb);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let n = params.size;
  if (id.x >= n || id.y >= n) {
    return;
  }
  let dims = vec2i(textureDimensions(equirect));
  let uv = equirect_uv(cube_texel_direction(id.z, id.xy, n));
  let p = uv * vec2f(dims) - 0.5;
  let p0 = floor(p);
  let t = p - p0;
  let i0 = vec2i(p0);
  let top = mix(logit_tap(i0, dims), logit_tap(i0 + vec2i(1, 0), dims), t.x);
  let bottom = mix(logit_tap(i0 + vec2i(0, 1), dims), logit_tap(i0 + vec2i(1, 1), dims), t.x);
  cube[params.dst_offset + (id.z * n + id.y) * n + id.x] = vec4f(mix(top, bottom, t.y), 1.0);
}
