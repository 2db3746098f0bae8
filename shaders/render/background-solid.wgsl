// Background = the uniform's solid colour (or nothing, when it is transparent: w = 0).
fn background_color(ray: vec3f, env: mat3x3f) -> vec3f {
  return u.background.rgb;
}
