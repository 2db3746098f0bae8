// Copies one level of a cube (2d-array, six layers; mip `level` of a chain, or a level texture's only mip) into its row of the atlas read by
// common/cube-atlas.wgsl, border texels included: tile texel (i, j) of face f holds cube_load_texel(f, (i − 1, j − 1)),
// which re-projects an off-face texel onto the face its direction enters. One invocation per tile texel.
#include "common/cube-atlas.wgsl"

struct AtlasLevel {
  // x: the source mip, y: its face size, z: the atlas row of its tiles (cube_atlas_tile_origin's y for a halving
  // chain, levelAtlasRows' for levels of their own sizes: src/ibl/cube-atlas.ts).
  level: vec4u,
}

@group(0) @binding(0) var source: texture_2d_array<f32>;
@group(0) @binding(1) var atlas: texture_storage_2d<rgba16float, write>;
@group(0) @binding(2) var<uniform> params: AtlasLevel;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let level = params.level.x;
  let size = params.level.y;
  let row = params.level.z;
  if (id.x >= size + 2u || id.y >= size + 2u) {
    return;
  }
  let face = id.z;
  let value = cube_load_texel(source, face, vec2i(id.xy) - 1, i32(size), i32(level));
  textureStore(atlas, vec2u(face * (size + 2u), row) + id.xy, vec4f(value, 1.0));
}
