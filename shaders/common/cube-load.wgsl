// Seamless trilinear reads of a cube mip chain from textureLoad (bound as texture_2d_array, all mips): the same
// value on every device, with exact f32 weights. Hardware cube filtering is not trusted for the precompute: the
// harness's SwiftShader blends face edges and every texel of the smallest mips with zeros (a constant cube samples
// far below its value there), and the build must give the same numbers on the harness as on a phone.
// A bilinear tap that falls off its face is re-projected onto the face its direction enters (Vulkan's and D3D's
// cube edge rule); at a corner two taps may land on the same texel.
#include "common/cube.wgsl"

// The face a direction points into: its largest |component| (ties → +X/−X first, then ±Y), as cube sampling does.
fn cube_face_of(d: vec3f) -> u32 {
  let a = abs(d);
  if (a.x >= a.y && a.x >= a.z) {
    return select(1u, 0u, d.x >= 0.0);
  }
  if (a.y >= a.z) {
    return select(3u, 2u, d.y >= 0.0);
  }
  return select(5u, 4u, d.z >= 0.0);
}

// Face coordinates (fx, fy) of d on `face` (the inverse of cube_texel_direction's m + fx·a + fy·b).
fn cube_face_coords(face: u32, d: vec3f) -> vec2f {
  let b = cube_face_basis(face);
  return vec2f(dot(d, b[0]), dot(d, b[1])) / dot(d, b[2]);
}

fn cube_load_texel(tex: texture_2d_array<f32>, face: u32, texel: vec2i, size: i32, level: i32) -> vec3f {
  if (all(texel >= vec2i(0)) && all(texel < vec2i(size))) {
    return textureLoad(tex, texel, face, level).rgb;
  }
  let b = cube_face_basis(face);
  let f = (2.0 * (vec2f(texel) + 0.5)) / f32(size) - 1.0;
  let d = b[2] + f.x * b[0] + f.y * b[1];
  let other = cube_face_of(d);
  let t = clamp(vec2i(floor((cube_face_coords(other, d) * 0.5 + 0.5) * f32(size))), vec2i(0), vec2i(size - 1));
  return textureLoad(tex, t, other, level).rgb;
}

fn cube_load_bilinear(tex: texture_2d_array<f32>, d: vec3f, level: i32) -> vec3f {
  let size = i32(textureDimensions(tex, level).x);
  let face = cube_face_of(d);
  let p = (cube_face_coords(face, d) * 0.5 + 0.5) * f32(size) - 0.5;
  let p0 = floor(p);
  let t = p - p0;
  let i0 = vec2i(p0);
  let top = mix(cube_load_texel(tex, face, i0, size, level), cube_load_texel(tex, face, i0 + vec2i(1, 0), size, level), t.x);
  let bottom = mix(cube_load_texel(tex, face, i0 + vec2i(0, 1), size, level), cube_load_texel(tex, face, i0 + vec2i(1, 1), size, level), t.x);
  return mix(top, bottom, t.y);
}

// Trilinear between mips floor(lod) and floor(lod) + 1, lod clamped to the chain.
fn cube_load_trilinear(tex: texture_2d_array<f32>, d: vec3f, lod: f32) -> vec3f {
  let last = f32(textureNumLevels(tex) - 1u);
  let l = clamp(lod, 0.0, last);
  let l0 = floor(l);
  let lo = cube_load_bilinear(tex, d, i32(l0));
  if (l - l0 <= 0.0) {
    return lo;
  }
  return mix(lo, cube_load_bilinear(tex, d, i32(l0) + 1), l - l0);
}
