// Split-sum DFG LUT with height-correlated Smith GGX visibility (the LUT Ref-Gaussian ships, refgaussian.md §2.4).
// Prelude constants: LUT_SIZE (texels per side), SAMPLE_COUNT (Hammersley points per texel), GRAZING_SAMPLE_COUNT
// for the first GRAZING_COLUMNS columns (n·v < 0.25, where the estimator converges slowest; src/ibl/brdf-lut.ts).
// Texel (column i, row j): n·v = (i + .5)/LUT_SIZE, roughness = (j + .5)/LUT_SIZE, α = roughness².
// With V = (sqrt(1 - nv²), 0, nv), H ~ D_GGX(α), L = reflect(-V, H), Fc = (1 - v·h)^5, G' = V_corr · 4 (n·l)(v·h)/(n·h):
//   A = Σ (1 - Fc) G' / N (scale on F0),  B = Σ Fc G' / N (bias); samples with n·l ≤ 0 add 0; N = the column's count.
// Output: one u32 per texel, pack2x16float(A, B), row-major, copied into an rg16float texture.
#include "common/ggx.wgsl"

@group(0) @binding(0) var<storage, read_write> lut: array<u32>;

fn split_sum_dfg(nov: f32, roughness: f32, count: u32) -> vec2f {
  let alpha = roughness * roughness;
  let alpha_sq = alpha * alpha;
  let v = vec3f(sqrt(max(1.0 - nov * nov, 0.0)), 0.0, nov);
  var sum = vec2f(0.0);
  for (var i = 0u; i < count; i++) {
    let h = ggx_sample_half_vector(hammersley(i, count), alpha_sq);
    let voh = dot(v, h);
    let nol = 2.0 * voh * h.z - nov;
    if (nol > 0.0 && voh > 0.0) {
      let g = smith_ggx_correlated_visibility(nov, nol, alpha_sq) * 4.0 * nol * voh / h.z;
      let fc = pow(1.0 - voh, 5.0);
      sum += vec2f((1.0 - fc) * g, fc * g);
    }
  }
  return sum / f32(count);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x >= LUT_SIZE || id.y >= LUT_SIZE) {
    return;
  }
  let nov = (f32(id.x) + 0.5) / f32(LUT_SIZE);
  let roughness = (f32(id.y) + 0.5) / f32(LUT_SIZE);
  let count = select(SAMPLE_COUNT, GRAZING_SAMPLE_COUNT, id.x < GRAZING_COLUMNS);
  lut[id.y * LUT_SIZE + id.x] = pack2x16float(split_sum_dfg(nov, roughness, count));
}
