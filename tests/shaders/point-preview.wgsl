// Point preview: every splat centre as a small screen-space square, coloured with its decoded degree-0
// colour (clamped to [0, 1]) and opacity. Not a splat renderer: no footprint, no SH, no lighting; it only
// shows that the packed records, the quantisation box and the sorted order reached the GPU intact.
//
// One instance per entry of the back-to-front `order` buffer, so instances rasterise far to near and
// premultiplied "over" blending (src = one, dst = one − src_alpha) composites them correctly.
// Four vertices per instance, drawn as a triangle strip.
#include "common/splat-record.wgsl"

struct PreviewUniforms {
  view_proj: mat4x4f,
  // x, y: target size in pixels; z: point size in pixels; w: unused.
  viewport: vec4f,
}

@group(0) @binding(0) var<storage, read> records: array<u32>;
@group(0) @binding(1) var<uniform> quantization: Quantization;
@group(0) @binding(2) var<storage, read> order: array<u32>;
@group(0) @binding(3) var<uniform> u: PreviewUniforms;

struct VsOut {
  @builtin(position) position: vec4f,
  // Premultiplied colour.
  @location(0) color: vec4f,
}

@vertex
fn vs_main(@builtin(vertex_index) vertex: u32, @builtin(instance_index) instance: u32) -> VsOut {
  let index = order[instance];
  var w: array<u32, MAX_RECORD_WORDS>;
  for (var k = 0u; k < RECORD_WORDS; k++) {
    w[k] = records[index * RECORD_WORDS + k];
  }
  let s = decode_splat(w, quantization);

  var out: VsOut;
  let clip = u.view_proj * vec4f(s.position, 1.0);
  // Strip corners (−1,−1) (1,−1) (−1,1) (1,1); half a point each way, in NDC units, scaled by w so the
  // offset survives the perspective divide.
  let corner = vec2f(f32(vertex & 1u), f32(vertex >> 1u)) * 2.0 - 1.0;
  let ndc_offset = corner * u.viewport.z / max(u.viewport.xy, vec2f(1.0));
  out.position = vec4f(clip.xy + ndc_offset * clip.w, clip.z, clip.w);
  if (clip.w <= 0.0) {
    // Behind the camera: a degenerate point outside the clip volume.
    out.position = vec4f(2.0, 2.0, 2.0, 1.0);
  }
  let alpha = clamp(s.opacity, 0.0, 1.0);
  out.color = vec4f(clamp(s.color, vec3f(0.0), vec3f(1.0)) * alpha, alpha);
  return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4f {
  return in.color;
}
