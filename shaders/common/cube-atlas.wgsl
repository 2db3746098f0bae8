// Hardware-filtered reads of a cube mip chain laid out as a 2D atlas with a one-texel border around every face
// (src/ibl/cube-atlas.ts builds it; cubeAtlasTileOrigin there is the layout's source of truth): level L's six faces
// sit side by side in row y_L = 2·B − 2·(B >> L) + 2·L (B = the base face size, a power of two; the atlas is
// 6·(B + 2) wide), each tile (B >> L) + 2 texels square. A border texel holds what cube_load_texel reads for that
// off-face tap, so one bilinear sample here is the seamless cube_load_bilinear of common/cube-load.wgsl up to the
// GPU's filtering-weight precision: one sample instead of four loads and their edge tests.
#include "common/cube-load.wgsl"

// Top-left texel (border included) of `face`'s tile at `level`, for base face size `base`.
fn cube_atlas_tile_origin(base: u32, level: u32, face: u32) -> vec2u {
  let size = base >> level;
  return vec2u(face * (size + 2u), 2u * base - 2u * size + 2u * level);
}

fn cube_atlas_bilinear(atlas: texture_2d<f32>, env_sampler: sampler, face: u32, coords: vec2f, level: u32) -> vec3f {
  let dims = vec2f(textureDimensions(atlas));
  let base = u32(dims.x) / 6u - 2u;
  let size = base >> level;
  let origin = vec2f(cube_atlas_tile_origin(base, level, face));
  // cube_load_bilinear's taps sit at floor(p − 0.5) with p = (coords/2 + 1/2)·size; the tile's texel k is face texel k − 1.
  let p = (coords * 0.5 + 0.5) * f32(size);
  return textureSampleLevel(atlas, env_sampler, (origin + 1.0 + p) / dims, 0.0).rgb;
}

// Trilinear between levels floor(lod) and floor(lod) + 1 of `last_level` + 1, lod clamped to the chain (as cube_load_trilinear).
fn cube_atlas_trilinear(atlas: texture_2d<f32>, env_sampler: sampler, d: vec3f, lod: f32, last_level: f32) -> vec3f {
  let face = cube_face_of(d);
  let coords = cube_face_coords(face, d);
  let l = clamp(lod, 0.0, last_level);
  let l0 = floor(l);
  let lo = cube_atlas_bilinear(atlas, env_sampler, face, coords, u32(l0));
  if (l - l0 <= 0.0) {
    return lo;
  }
  return mix(lo, cube_atlas_bilinear(atlas, env_sampler, face, coords, u32(l0) + 1u), l - l0);
}
