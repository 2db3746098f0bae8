// Studio profile, stage 2: level k+1 of the source cube is the 2×2 box average of level k, face by face (the mip
// chain filtered importance sampling reads; ibl.md §1, Filament's downsampleCubemapLevelBoxFilter).
@group(0) @binding(0) var src: texture_2d_array<f32>;
@group(0) @binding(1) var dst: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let n = textureDimensions(dst).x;
  if (id.x >= n || id.y >= n) {
    return;
  }
  let p = vec2i(id.xy) * 2;
  let face = i32(id.z);
  let sum = textureLoad(src, p, face, 0) + textureLoad(src, p + vec2i(1, 0), face, 0)
    + textureLoad(src, p + vec2i(0, 1), face, 0) + textureLoad(src, p + vec2i(1, 1), face, 0);
  textureStore(dst, id.xy, id.z, 0.25 * sum);
}
