// Quaternion helpers. Quaternions are vec4f(w, x, y, z): w is the real part, as rot_0 in the PLY.

// Local +Z axis of the rotation: the surfel normal (refgaussian.md §1.3).
fn quat_local_z(q: vec4f) -> vec3f {
  let w = q.x; let x = q.y; let y = q.z; let z = q.w;
  return vec3f(2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y));
}

// Rotation matrix (columns = local axes in world space).
fn quat_to_mat3(q: vec4f) -> mat3x3f {
  let w = q.x; let x = q.y; let y = q.z; let z = q.w;
  return mat3x3f(
    vec3f(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)),
    vec3f(2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)),
    vec3f(2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)),
  );
}
