// cubemap_mip: level k+1 of the unfiltered logit chain is the 2×2 average of level k, face by face.
struct Params {
  size: u32,       // destination face size
  src_offset: u32,
  dst_offset: u32,
}

@group(0) @binding(0) var<storage, read_write> cube: array<vec4f>;
@group(0) @binding(1) var<uniform> params: Params;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let n = params.size;
  if (id.x >= n || id.y >= n) {
    return;
  }
  let m = 2u * n;
  let src = params.src_offset + (id.z * m + 2u * id.y) * m + 2u * id.x;
  let sum = cube[src] + cube[src + 1u] + cube[src + m] + cube[src + m + 1u];
  cube[params.dst_offset + (id.z * n + id.y) * n + id.x] = 0.25 * sum;
}
