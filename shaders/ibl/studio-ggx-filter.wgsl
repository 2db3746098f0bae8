// Studio profile, stage 3: one GGX-prefiltered level. Each texel (N = V = R = its direction n) is
//   Σ L(l_i, lod_i)·(n·l_i) / Σ (n·l_i)
// over the level's kernel (src/ibl/studio-env-kernel.ts: l_i about +Z, n·l_i, and its filtered-importance-sampling
// source lod), rotated into the frame of n and turned about n by a per-texel pseudo-random angle. The source chain
// is read trilinearly and seamlessly by cube_load_trilinear; accumulation is f32 (only the result is rounded to f16).
// The source is the map without its brightest pixels; they are added exactly (ibl/studio-bright-lights.wgsl).
#include "common/cube-load.wgsl"
#include "ibl/studio-bright-lights.wgsl"

struct Params {
  size: u32,
  count: u32, // kernel entries
}

@group(0) @binding(0) var source: texture_2d_array<f32>;
@group(0) @binding(1) var<storage, read> kernel: array<vec4f>;
@group(0) @binding(2) var output: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(3) var<uniform> params: Params;

// PCG hash (Jarzynski & Olano 2020), for the per-texel rotation.
fn pcg_hash(v: u32) -> u32 {
  let state = v * 747796405u + 2891336453u;
  let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

// Orthonormal t, b with t × b = n, continuous except on one half-plane (Duff et al. 2017, "Building an
// orthonormal basis, revisited").
fn tangent_frame(n: vec3f) -> mat2x3f {
  let s = select(-1.0, 1.0, n.z >= 0.0);
  let a = -1.0 / (s + n.z);
  let b = n.x * n.y * a;
  return mat2x3f(vec3f(1.0 + s * n.x * n.x * a, s * b, -s * n.x), vec3f(b, s + n.y * n.y * a, -n.y));
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let size = params.size;
  if (id.x >= size || id.y >= size) {
    return;
  }
  let n = cube_texel_direction(id.z, id.xy, size);
  let frame = tangent_frame(n);
  let angle = f32(pcg_hash((id.z * size + id.y) * size + id.x)) * (6.283185307179586 / 4294967296.0);
  let c = cos(angle);
  let s = sin(angle);
  // Rotating the kernel by `angle` about n = using the turned tangents.
  let t = c * frame[0] + s * frame[1];
  let b = c * frame[1] - s * frame[0];
  var sum = vec3f(0.0);
  var weight = 0.0;
  for (var i = 0u; i < params.count; i++) {
    let k = kernel[i];
    let l = k.x * t + k.y * b + k.z * n;
    sum += cube_load_trilinear(source, l, k.w) * k.z;
    weight += k.z;
  }
  textureStore(output, id.xy, id.z, vec4f(sum / weight + bright_light_radiance(n), 1.0));
}
