// SpecularCubemapFwdKernel (nvdiffrec cubemap.cu, as used by Ref-Gaussian's EnvLight.build_mips): each texel n of
// a level, N = V = R = n, is Σ w·L / Σ w over every texel l of the same (unfiltered, pooled) level with
// n·l ≥ cone_cosine, w = max(n·l, 0) · D_GGX(α² = roughness⁴, n·h) · area(l) / 4, h = normalize(l + n).
//
// Which texels pass is decided texel by texel, as in the reference; only the search is shortened. On a face,
// P(t, s) = m + t·a + s·b, and the test n·P ≥ c|P| reads g(t, s) = n·P − c|P| ≥ 0. For c > 0, g is jointly
// concave, so (1) along a row the passing texels are one run, which contains the row's maximum of g on t ∈ [−1, 1]
// if the row has any, and (2) the row maxima h(s) are concave in s, so the rows with h ≥ 0 are one run around
// h's maximum. The shader finds the best row by binary search on h's (non-increasing) differences, walks rows
// outward while h ≥ 0, and in each row walks texels outward from the row maximum until the test fails.
// Requires cone_cosine > 0 (true for every reference level: the roughest is 0.0157).
#include "common/cube.wgsl"
#include "common/ggx.wgsl"

struct Params {
  size: u32,
  src_offset: u32,
  alpha_sq: f32,
  cone_cosine: f32,
}

@group(0) @binding(0) var<storage, read> cube: array<vec4f>;
@group(0) @binding(1) var output: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(2) var<uniform> params: Params;

struct Sum {
  color: vec3f,
  weight: f32,
}

// Adds texel (x, y) of `face` to `sum` if it passes the cone test; returns whether it passed. `extent_y` is
// row y's factor of the texel area.
fn accumulate(sum: ptr<function, Sum>, face: u32, x: u32, y: u32, extent_y: f32, n_dir: vec3f) -> bool {
  let n = params.size;
  let l = cube_texel_direction(face, vec2u(x, y), n);
  let nl = dot(n_dir, l);
  if (nl < params.cone_cosine) {
    return false;
  }
  let h = normalize(l + n_dir);
  let w = max(nl, 0.0) * ggx_ndf(n_dir, h, params.alpha_sq) * cube_texel_extent_nvdiffrec(x, n) * extent_y * 0.25;
  (*sum).color += w * cube[params.src_offset + (face * n + y) * n + x].rgb;
  (*sum).weight += w;
  return true;
}

struct RowMax {
  t: f32, // where on t ∈ [−1, 1] the row's g is largest
  g: f32, // that largest value
}

// Max of g(t, fy) = p + q t − c·sqrt(s + t²) over t ∈ [−1, 1], with p = n·m + fy n·b, q = n·a, s = 1 + fy²:
// g'(t) = 0 at t = q·sqrt(s)/sqrt(c² − q²) when |q| < c, else g is monotonic.
fn row_max(nm: f32, nb: f32, q: f32, y: u32) -> RowMax {
  let c = params.cone_cosine;
  let fy = cube_texel_coordinate(y, params.size);
  let p = nm + fy * nb;
  let s = 1.0 + fy * fy;
  var t = sign(q) * 2.0;
  if (q * q < c * c) {
    t = q * sqrt(s) / sqrt(c * c - q * q);
  }
  t = clamp(t, -1.0, 1.0);
  return RowMax(t, p + q * t - c * sqrt(s + t * t));
}

// Tolerance on g for f32 rounding: a row this close to the cone may still hold a passing texel.
const ROW_SLACK: f32 = 1e-5;

// Walks row y outward from its maximum, adding texels while they pass.
fn accumulate_row(sum: ptr<function, Sum>, face: u32, y: u32, t_best: f32, n_dir: vec3f) {
  let n = params.size;
  let start = i32(floor((t_best + 1.0) * 0.5 * f32(n) - 0.5));
  let extent_y = cube_texel_extent_nvdiffrec(y, n);
  for (var x = min(start, i32(n) - 1); x >= 0; x--) {
    if (!accumulate(sum, face, u32(x), y, extent_y, n_dir)) {
      break;
    }
  }
  for (var x = max(start + 1, 0); x < i32(n); x++) {
    if (!accumulate(sum, face, u32(x), y, extent_y, n_dir)) {
      break;
    }
  }
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
  let n = params.size;
  if (id.x >= n || id.y >= n) {
    return;
  }
  let c = params.cone_cosine;
  let n_dir = cube_texel_direction(id.z, id.xy, n);
  // A face's texel directions keep an angle ≤ acos(1/√3) from its major axis, so a face farther than that plus
  // the cone's half-angle from n cannot contribute (0.01 rad of slack covers f32 acos).
  let reach = acos(c) + acos(0.57735) + 0.01;
  var sum = Sum(vec3f(0.0), 0.0);
  for (var face = 0u; face < 6u; face++) {
    let basis = cube_face_basis(face);
    let q = dot(n_dir, basis[0]);
    let nb = dot(n_dir, basis[1]);
    let nm = dot(n_dir, basis[2]);
    if (acos(clamp(nm, -1.0, 1.0)) > reach) {
      continue;
    }
    // Best row: the first y whose successor is no better (h concave ⇒ its differences never increase).
    var lo = 0u;
    var hi = n - 1u;
    while (lo < hi) {
      let mid = (lo + hi) / 2u;
      if (row_max(nm, nb, q, mid + 1u).g > row_max(nm, nb, q, mid).g) {
        lo = mid + 1u;
      } else {
        hi = mid;
      }
    }
    for (var y = i32(lo); y >= 0; y--) {
      let r = row_max(nm, nb, q, u32(y));
      if (r.g < -ROW_SLACK) {
        break;
      }
      accumulate_row(&sum, face, u32(y), r.t, n_dir);
    }
    for (var y = lo + 1u; y < n; y++) {
      let r = row_max(nm, nb, q, y);
      if (r.g < -ROW_SLACK) {
        break;
      }
      accumulate_row(&sum, face, y, r.t, n_dir);
    }
  }
  textureStore(output, id.xy, id.z, vec4f(sum.color / sum.weight, 1.0));
}
