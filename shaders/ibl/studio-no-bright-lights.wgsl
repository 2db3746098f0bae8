// Stand-in for ibl/studio-bright-lights.wgsl when the map has no bright pixels to take out: no bindings, nothing added.

fn bright_light_radiance(n: vec3f) -> vec3f {
  return vec3f(0.0);
}
