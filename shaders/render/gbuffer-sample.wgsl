// What one pixel of the relit G-buffer holds, whatever its layout (render/gbuffer-layout-*.wgsl): the reference's
// unnormalised sums (refgaussian.md §2.2), each Σ w·x with w = α·T, and α = 1 − T.
struct GBufferSample {
  // Σw·base (the SH colour + 0.5, training images' sRGB domain, unbounded above).
  base: vec3f,
  // Σw·n_world (normals faced to the camera per splat).
  normal_sum: vec3f,
  // Σw·albedo.
  albedo: vec3f,
  // Σw·reflectance, Σw·roughness.
  material: vec2f,
  alpha: f32,
  // Σw·depth/far; 0 in a layout without depth (the compact one: only the depth view reads it).
  depth: f32,
}

// The four targets' texels in src/render/gbuffer-pass.ts's order (base, normal, albedo, surface).
struct GBufferTexels {
  base: vec4f,
  normal: vec4f,
  albedo: vec4f,
  surface: vec4f,
}
