// Per-pixel geometry shared by the fullscreen shading passes of both modes (render_surfel, refgaussian.md §2.3).

// One triangle covering the viewport, for vertex_index 0, 1, 2.
fn fullscreen_triangle(i: u32) -> vec4f {
  return vec4f(f32(i & 1u) * 4.0 - 1.0, f32(i >> 1u) * 4.0 - 1.0, 0.0, 1.0);
}

// World-space unit direction of the camera ray through framebuffer position `pixel` (a pixel centre: col + ½,
// row + ½, row 0 at the top). size: width, height in pixels; focal: focal length in pixels; camera: the
// camera → world rotation (columns: camera x, y, z in world space).
fn camera_pixel_ray(pixel: vec2f, size: vec2f, focal: f32, camera: mat3x3f) -> vec3f {
  let c = vec3f((pixel.x - 0.5 * size.x) / focal, -(pixel.y - 0.5 * size.y) / focal, -1.0);
  return normalize(camera * c);
}

struct SurfelShadingGeometry {
  // N/max(α, 1e-6): the unnormalised sum divided by α, NOT renormalised to unit length.
  normal: vec3f,
  // w_o · normal, with the non-unit normal (clamped only where the LUT reads it).
  nov: f32,
  // normalize(2·normal·NdotV − w_o).
  reflected: vec3f,
}

// From the G-buffer's normal sum Σw·n, its α and w_o = −ray.
fn surfel_shading_geometry(normal_sum: vec3f, alpha: f32, w_o: vec3f) -> SurfelShadingGeometry {
  let n = normal_sum / max(alpha, 1e-6);
  let nov = dot(w_o, n);
  let r = normalize(2.0 * n * nov - w_o);
  return SurfelShadingGeometry(n, nov, r);
}
