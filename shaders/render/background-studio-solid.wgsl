// Studio background = the uniform's solid colour in display sRGB, composited after the display transform (rgb is 0
// when transparent, so the result stays premultiplied).
fn studio_composite(shaded: vec3f, alpha: f32, ray: vec3f, env: mat3x3f) -> vec3f {
  return display(shaded / max(alpha, 1e-6)) * alpha + u.background.rgb * (1.0 - alpha);
}
