// Studio background = the uniform's solid colour, already linear (or nothing, when it is transparent: w = 0).
fn background_linear(ray: vec3f, env: mat3x3f) -> vec3f {
  return u.background.rgb;
}
