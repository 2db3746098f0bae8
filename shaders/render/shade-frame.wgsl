// The uniform of the reference shading pass and the colour composite pass (written by src/render/shade-uniform.ts
// writeShadeFrameHead, plus the background): 10 vec4f. The studio pass has its own, with the same head and a `light`.
struct ShadeFrame {
  // Columns of the camera → world rotation (xyz), camera centre in w of the first three.
  camera_x: vec4f,
  camera_y: vec4f,
  camera_z: vec4f,
  camera_pos: vec4f,
  // Environment rotation (world → environment), columns.
  env_x: vec4f,
  env_y: vec4f,
  env_z: vec4f,
  // rgb: solid background colour; w: 1 to draw a background (solid or sky), 0 for transparent.
  background: vec4f,
  // x, y: size in pixels; z: focal length in pixels; w: unused.
  viewport: vec4f,
  // x: reflectance, y: roughness of the material override (read only when MATERIAL_OVERRIDE).
  material: vec4f,
}
