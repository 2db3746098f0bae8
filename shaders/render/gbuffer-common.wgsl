// What both G-buffer passes (gbuffer-surfel.wgsl, gbuffer-ewa.wgsl) share: the splat buffers and the frame uniform
// (src/render/gbuffer-pass.ts writes it), record fetch, the SH base colour and the quad's corners.
// Prelude: splatLayoutWgsl (RECORD_WORDS, HAS_MATERIAL, SH_*) and SURFEL_NEAR.
#include "common/splat-record.wgsl"
#include "render/gbuffer-sh-select.wgsl"

struct Frame {
  view_proj: mat4x4f,
  view: mat4x4f,
  // xyz: camera centre in world space; w: the bits of the u32 count of splats to draw (the visible prefix of order).
  camera: vec4f,
  // x, y: target size in pixels; z: 1/far, the scale of the stored depth (f16 holds at most 65504); w: focal length
  // in pixels (the EWA projection's Jacobian).
  viewport: vec4f,
}

@group(0) @binding(0) var<storage, read> records: array<u32>;
@group(0) @binding(1) var<uniform> quantization: Quantization;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<uniform> frame: Frame;

// Clip-space point or vector → pixel-index homogeneous coordinates (x·w, y·w, w): ndc2pix with WebGPU's y up.
fn clip_to_pixel(c: vec4f) -> vec3f {
  let size = frame.viewport.xy;
  return vec3f(0.5 * size.x * c.x + 0.5 * (size.x - 1.0) * c.w, -0.5 * size.y * c.y + 0.5 * (size.y - 1.0) * c.w, c.w);
}

// Outside the clip volume: a splat whose four corners are here makes no fragments.
const CULLED_POSITION = vec4f(2.0, 2.0, 2.0, 1.0);

fn fetch_splat(index: u32) -> Splat {
  var w: array<u32, MAX_RECORD_WORDS>;
  for (var k = 0u; k < RECORD_WORDS; k++) {
    w[k] = records[index * RECORD_WORDS + k];
  }
  return decode_splat(w, quantization);
}

// Quads are drawn QUADS_PER_INSTANCE to an instance from one shared index buffer (src/render/gbuffer-pass.ts), not
// one 4-vertex instance per splat: per-instance overhead dominates tiny instances on some implementations
// (bench/README.md, draw: "What brought ours here"). A vertex's splat (its index from the order buffer), quad
// corner (0–3), and whether its slot is past the drawn count (the last instance's tail: no splat).
struct QuadVertex {
  index: u32,
  corner: u32,
  past_end: bool,
}

fn quad_vertex(vertex: u32, instance: u32) -> QuadVertex {
  let slot = instance * QUADS_PER_INSTANCE + vertex / 4u;
  let past_end = slot >= bitcast<u32>(frame.camera.w);
  var index = 0u;
  if (!past_end) {
    index = order[slot];
  }
  return QuadVertex(index, vertex & 3u, past_end);
}

// The SH colour seen from the camera (degree as the scene has), clamped at 0 as the reference does.
fn splat_base_color(index: u32, s: Splat) -> vec3f {
  return max(s.color + sh_rest_color(index, normalize(s.position - frame.camera.xyz)), vec3f(0.0));
}

// Pixel (index space) → clip position.
fn pixel_to_clip(pixel: vec2f) -> vec4f {
  let size = frame.viewport.xy;
  return vec4f((2.0 * pixel.x + 1.0) / size.x - 1.0, 1.0 - (2.0 * pixel.y + 1.0) / size.y, 0.5, 1.0);
}

// Corner `vertex` (0–3, triangle strip) of the pixel rectangle center ± half_size, as a clip position.
fn quad_corner(vertex: u32, center: vec2f, half_size: vec2f) -> vec4f {
  let corner = vec2f(f32(vertex & 1u), f32(vertex >> 1u)) * 2.0 - 1.0;
  return pixel_to_clip(center + corner * half_size);
}

// Corner `vertex` of the rectangle center ± axis0 ± axis1 (an ellipse's box along its own axes).
fn oriented_quad_corner(vertex: u32, center: vec2f, axis0: vec2f, axis1: vec2f) -> vec4f {
  let corner = vec2f(f32(vertex & 1u), f32(vertex >> 1u)) * 2.0 - 1.0;
  return pixel_to_clip(center + corner.x * axis0 + corner.y * axis1);
}

// The squared Mahalanobis radius inside which a splat of opacity `opacity` reaches α ≥ 1/255, at most
// `cutoff_sq`: α = o·exp(−r²/2) ≥ 1/255 ⟺ r² ≤ 2·ln(255·o). Fragments beyond it are discarded anyway, so a quad
// sized by it draws exactly the same pixels as one sized by the cutoff alone, with fewer fragments for faint
// splats; ≤ 0 when no fragment can pass (o < 1/255).
fn visible_radius_sq(opacity: f32, cutoff_sq: f32) -> f32 {
  return min(cutoff_sq, 2.0 * log(255.0 * opacity));
}

