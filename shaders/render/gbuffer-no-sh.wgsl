// Scenes with degree-0 SH only: no SH stream, no binding.
fn sh_rest_color(index: u32, dir: vec3f) -> vec3f {
  return vec3f(0.0);
}
