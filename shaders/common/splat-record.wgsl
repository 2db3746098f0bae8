// Decoding of one packed splat record. The layout and its constants (RECORD_WORDS, WORD_*, HAS_MATERIAL, …)
// come from src/format/splat-layout.ts, which generates them as a prelude; this file only reads them.
#include "common/quaternion.wgsl"

struct Quantization {
  // Box the fixed-point positions are relative to (xyz; w unused).
  box_min: vec4f,
  box_extent: vec4f,
}

struct Splat {
  position: vec3f,
  rotation: vec4f,   // (w, x, y, z), unit length
  scale: vec3f,      // σ per local axis; z is 0 for surfels
  color: vec3f,      // degree-0 SH colour, 0.5 + C0·f_dc, unclamped
  opacity: f32,
  reflectance: f32,  // 0 without material
  roughness: f32,
  albedo: vec3f,
}

fn decode_position(lo: u32, hi: u32, q: Quantization) -> vec3f {
  let qx = lo & 0x1fffffu;
  let qy = (lo >> 21u) | ((hi & 0x3ffu) << 11u);
  let qz = hi >> 10u;
  let steps = vec3f(f32((1u << POSITION_BITS.x) - 1u), f32((1u << POSITION_BITS.y) - 1u), f32((1u << POSITION_BITS.z) - 1u));
  return q.box_min.xyz + vec3f(f32(qx), f32(qy), f32(qz)) / steps * q.box_extent.xyz;
}

// Smallest-three code: bits 0–1 = index of the dropped (largest, positive) component, then 3 × 10 bits.
fn decode_rotation(code: u32) -> vec4f {
  let inv_sqrt2 = 0.70710678118654752;
  let big = code & 3u;
  let c = (vec3f(f32((code >> 2u) & 1023u), f32((code >> 12u) & 1023u), f32((code >> 22u) & 1023u)) / 1023.0 * 2.0 - 1.0) * inv_sqrt2;
  let d = sqrt(max(0.0, 1.0 - dot(c, c)));
  // The three stored components fill the slots around the dropped one, in order (selects, not a dynamically
  // indexed local array: shader compilers without register indexing spill those to memory).
  let after = vec3<bool>(big <= 0u, big <= 1u, big <= 2u);
  return vec4f(
    select(c.x, d, big == 0u),
    select(select(c.y, c.x, after.x), d, big == 1u),
    select(select(c.z, c.y, after.y), d, big == 2u),
    select(c.z, d, big == 3u),
  );
}

// `w` holds the splat's record in its first RECORD_WORDS words. Passed by value: WGSL without the
// unrestricted_pointer_parameters extension cannot take a storage pointer as a parameter.
fn decode_splat(w: array<u32, MAX_RECORD_WORDS>, q: Quantization) -> Splat {
  var s: Splat;
  s.position = decode_position(w[WORD_POSITION_LO], w[WORD_POSITION_HI], q);
  s.rotation = decode_rotation(w[WORD_ROTATION]);
  s.scale = vec3f(unpack2x16float(w[WORD_SCALE01]), 0.0);
  if (HAS_SCALE2) {
    s.scale.z = unpack2x16float(w[WORD_SCALE2]).x;
  }
  let b_opacity = w[WORD_COLOR_B_OPACITY];
  s.color = vec3f(unpack2x16float(w[WORD_COLOR_RG]), unpack2x16float(b_opacity).x);
  s.opacity = unpack2x16unorm(b_opacity).y;
  s.reflectance = 0.0;
  s.roughness = 0.0;
  s.albedo = vec3f(0.0);
  if (HAS_MATERIAL) {
    let m = unpack2x16unorm(w[WORD_MATERIAL]);
    s.reflectance = m.x;
    s.roughness = m.y;
    s.albedo = unpack4x8unorm(w[WORD_ALBEDO]).xyz;
  }
  return s;
}
