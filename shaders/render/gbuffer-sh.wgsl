// Higher SH bands from the scene's SH stream (f16 pairs, coefficient-major RGB: half j = 3k + c of a splat at word
// j/2, high half when j is odd; src/format/splat-layout.ts). Bound only when the scene has SH above degree 0.
#include "common/sh.wgsl"

@group(0) @binding(4) var<storage, read> sh_rest: array<u32>;

fn sh_half(index: u32, j: u32) -> f32 {
  let pair = unpack2x16float(sh_rest[index * SH_WORDS + (j >> 1u)]);
  return select(pair.x, pair.y, (j & 1u) == 1u);
}

fn sh_rest_color(index: u32, dir: vec3f) -> vec3f {
  let basis = sh_basis(dir);
  var c = vec3f(0.0);
  for (var k = 0u; k < SH_REST_PER_CHANNEL; k++) {
    c += basis[k] * vec3f(sh_half(index, 3u * k), sh_half(index, 3u * k + 1u), sh_half(index, 3u * k + 2u));
  }
  return c;
}
