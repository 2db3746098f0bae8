// Decodes packed splat records to floats, so tests can compare the GPU decoder with the CPU one and
// prove that the TS packer and the WGSL reader agree on the layout.
#include "common/splat-record.wgsl"

const DECODED_FLOATS: u32 = 24u;

@group(0) @binding(0) var<storage, read> records: array<u32>;
@group(0) @binding(1) var<uniform> quantization: Quantization;
@group(0) @binding(2) var<storage, read_write> decoded: array<f32>;
@group(0) @binding(3) var<uniform> count: vec4u;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let i = id.x;
  if (i >= count.x) {
    return;
  }
  var w: array<u32, MAX_RECORD_WORDS>;
  for (var k = 0u; k < RECORD_WORDS; k++) {
    w[k] = records[i * RECORD_WORDS + k];
  }
  let s = decode_splat(w, quantization);
  let n = quat_local_z(s.rotation);
  let o = i * DECODED_FLOATS;
  decoded[o + 0u] = s.position.x; decoded[o + 1u] = s.position.y; decoded[o + 2u] = s.position.z;
  decoded[o + 3u] = s.rotation.x; decoded[o + 4u] = s.rotation.y; decoded[o + 5u] = s.rotation.z; decoded[o + 6u] = s.rotation.w;
  decoded[o + 7u] = s.scale.x; decoded[o + 8u] = s.scale.y; decoded[o + 9u] = s.scale.z;
  decoded[o + 10u] = s.color.x; decoded[o + 11u] = s.color.y; decoded[o + 12u] = s.color.z;
  decoded[o + 13u] = s.opacity;
  decoded[o + 14u] = s.reflectance; decoded[o + 15u] = s.roughness;
  decoded[o + 16u] = s.albedo.x; decoded[o + 17u] = s.albedo.y; decoded[o + 18u] = s.albedo.z;
  decoded[o + 19u] = n.x; decoded[o + 20u] = n.y; decoded[o + 21u] = n.z;
  decoded[o + 22u] = 0.0; decoded[o + 23u] = 0.0;
}
