// Cube-map face convention of Ref-Gaussian / nvdiffrec, identical to WebGPU's (src/ibl/cube-faces.ts has the
// float64 twin). Faces +X, -X, +Y, -Y, +Z, -Z; texel (x, y) has fx = 2(x + .5)/N - 1, fy = 2(y + .5)/N - 1 and
// direction m + fx·a + fy·b.

// Columns a (increasing fx), b (increasing fy), m (major axis).
fn cube_face_basis(face: u32) -> mat3x3f {
  switch face {
    case 0u: { return mat3x3f(vec3f(0.0, 0.0, -1.0), vec3f(0.0, -1.0, 0.0), vec3f(1.0, 0.0, 0.0)); }
    case 1u: { return mat3x3f(vec3f(0.0, 0.0, 1.0), vec3f(0.0, -1.0, 0.0), vec3f(-1.0, 0.0, 0.0)); }
    case 2u: { return mat3x3f(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 0.0, 1.0), vec3f(0.0, 1.0, 0.0)); }
    case 3u: { return mat3x3f(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 0.0, -1.0), vec3f(0.0, -1.0, 0.0)); }
    case 4u: { return mat3x3f(vec3f(1.0, 0.0, 0.0), vec3f(0.0, -1.0, 0.0), vec3f(0.0, 0.0, 1.0)); }
    default: { return mat3x3f(vec3f(-1.0, 0.0, 0.0), vec3f(0.0, -1.0, 0.0), vec3f(0.0, 0.0, -1.0)); }
  }
}

fn cube_texel_coordinate(i: u32, size: u32) -> f32 {
  return 2.0 * (f32(i) + 0.5) / f32(size) - 1.0;
}

// Unit direction through the centre of texel (x, y) of `face` on a size×size cube.
fn cube_texel_direction(face: u32, texel: vec2u, size: u32) -> vec3f {
  let basis = cube_face_basis(face);
  return normalize(basis[2] + cube_texel_coordinate(texel.x, size) * basis[0] + cube_texel_coordinate(texel.y, size) * basis[1]);
}

// nvdiffrec's `pixel_area` (see nvdiffrecTexelArea in src/ibl/cube-faces.ts for its quirks): the texel weight of
// Ref-Gaussian's GGX filter, product of angular extents with x' = |x - N/2|.
fn cube_texel_area_nvdiffrec(texel: vec2u, size: u32) -> f32 {
  return cube_texel_extent_nvdiffrec(texel.x, size) * cube_texel_extent_nvdiffrec(texel.y, size);
}

// One factor of cube_texel_area_nvdiffrec: atan((i' + 1)/H) - atan(i'/H), H = N/2, i' = |i - H| (1 when N = 1).
fn cube_texel_extent_nvdiffrec(i: u32, size: u32) -> f32 {
  if (size <= 1u) {
    return 1.0;
  }
  let h = f32(size / 2u);
  let d = f32(abs(i32(i) - i32(size / 2u)));
  return atan((d + 1.0) / h) - atan(d / h);
}
