// G-buffer pass for surfels (2DGS, Ref-Gaussian): instanced quads from the back-to-front order buffer, the exact
// 2DGS ray–splat intersection per fragment (refgaussian.md §2.2, §6), premultiplied "over" blending into the
// G-buffer targets (src = one, dst = one − src_alpha on every target), so each target ends as Σ w·value with
// w = α·T, and base.a = 1 − T: the reference's unnormalised sums.
//
// Per splat (vertex stage): M = ndc2pix · view_proj · [σ₀t_u | σ₁t_v | p] maps splat-local (u, v, 1) to pixel
// coordinates (x·w, y·w, w), pixel index space (pixel i's centre at index i), rows T0, T1, T2. Its 3σ bounding box
// (compute_aabb) bounds the quad, shrunk for faint splats to what can reach α ≥ 1/255. Per fragment: the pixel's
// two planes k = x·T2 − T0, l = y·T2 − T1 meet the splat at (u, v) = p.xy/p.z, p = k × l;
// ρ = min(u² + v², 2·|centre − pixel|²); α = min(0.99, o·exp(−ρ/2)), discarded below 1/255 and where the hit (the
// centre, where the low-pass term wins) is nearer than 0.2.
// Prelude: splatLayoutWgsl (RECORD_WORDS, HAS_MATERIAL, SH_*), SURFEL_NEAR and GBUFFER_BASE_RANGE.
#include "render/gbuffer-common.wgsl"
#include "render/gbuffer-layout-select.wgsl"

struct VsOut {
  @builtin(position) position: vec4f,
  @location(0) @interpolate(flat) t0: vec3f,
  @location(1) @interpolate(flat) t1: vec3f,
  @location(2) @interpolate(flat) t2: vec3f,
  // xy: centre of the 3σ box in pixels; z: opacity.
  @location(3) @interpolate(flat) center_opacity: vec3f,
  @location(4) @interpolate(flat) base: vec3f,
  @location(5) @interpolate(flat) normal: vec3f,
  // x: reflectance, y: roughness.
  @location(6) @interpolate(flat) material: vec2f,
  @location(7) @interpolate(flat) albedo: vec3f,
  // The pixel box the reference evaluates (lo.xy, hi.xy): a projected-square quad may reach past it.
  @location(8) @interpolate(flat) box: vec4f,
}

fn culled() -> VsOut {
  var out: VsOut;
  out.position = CULLED_POSITION;
  return out;
}

struct ProjectedBox {
  center: vec2f,
  // Squared half-extent per axis (≤ 0 where the circle's projection has no finite box).
  half_extent: vec2f,
}

// compute_aabb: the pixel box of the projected circle u² + v² = cutoff_sq (the caller checks the divisor ≠ 0).
fn projected_box(t0: vec3f, t1: vec3f, t2: vec3f, cutoff_sq: f32) -> ProjectedBox {
  let temp = vec3f(cutoff_sq, cutoff_sq, -1.0);
  let f = temp / dot(t2 * t2, temp);
  let center = vec2f(dot(f, t0 * t2), dot(f, t1 * t2));
  return ProjectedBox(center, center * center - vec2f(dot(f, t0 * t0), dot(f, t1 * t1)));
}

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance: u32) -> VsOut {
  let quad = quad_vertex(vertex_index, instance);
  if (quad.past_end) {
    return culled();
  }
  let index = quad.index;
  let s = fetch_splat(index);
  let view_depth = -(frame.view * vec4f(s.position, 1.0)).z;
  if (!(view_depth > SURFEL_NEAR)) {
    return culled();
  }
  let axes = quat_to_mat3(s.rotation);
  let a = clip_to_pixel(frame.view_proj * vec4f(axes[0] * s.scale.x, 0.0));
  let b = clip_to_pixel(frame.view_proj * vec4f(axes[1] * s.scale.y, 0.0));
  let c = clip_to_pixel(frame.view_proj * vec4f(s.position, 1.0));
  let t0 = vec3f(a.x, b.x, c.x);
  let t1 = vec3f(a.y, b.y, c.y);
  let t2 = vec3f(a.z, b.z, c.z);
  // compute_aabb with cutoff 3: the box of the projected 3σ circle, and its centre (the reference's point_image,
  // the low-pass term's centre).
  let distance = dot(t2 * t2, vec3f(9.0, 9.0, -1.0));
  if (distance == 0.0) {
    return culled();
  }
  let box3 = projected_box(t0, t1, t2, 9.0);
  let center = box3.center;
  // At least 3·0.7071 px (the reference's cutoff · FilterSize): the low-pass blob of a sub-pixel splat.
  let radius3 = max(sqrt(max(vec2f(1e-4), box3.half_extent)), vec2f(3.0 * 0.70710678));
  var lo = center - radius3;
  var hi = center + radius3;
  // Only ρ ≤ 2·ln(255·o) can reach α ≥ 1/255: for a faint splat, the box of that smaller circle united with the
  // low-pass disk (2·|d|² ≤ ρ), kept inside the 3σ box, holds every pixel the 3σ box would draw.
  let radius_sq = visible_radius_sq(s.opacity, 9.0);
  if (!(radius_sq > 0.0)) {
    return culled();
  }
  // The low-pass disk's radius in pixels: 2·|d|² ≤ radius_sq.
  let disk = sqrt(0.5 * radius_sq);
  if (radius_sq < 9.0 && dot(t2 * t2, vec3f(radius_sq, radius_sq, -1.0)) != 0.0) {
    let box = projected_box(t0, t1, t2, radius_sq);
    if (all(box.half_extent > vec2f(0.0))) {
      let reach = sqrt(box.half_extent);
      lo = max(lo, min(box.center - reach, center - disk));
      hi = min(hi, max(box.center + reach, center + disk));
    }
  }

  // The normal faces the camera (per splat, from the centre); edge-on splats are dropped.
  var n = axes[2];
  let facing = dot(s.position - frame.camera.xyz, n);
  if (facing == 0.0) {
    return culled();
  }
  n = select(n, -n, facing > 0.0);

  var out: VsOut;
  out.position = quad_corner(quad.corner, 0.5 * (lo + hi), 0.5 * (hi - lo));
  // Tighter still, for a splat seen at an angle: the splat-local square |u|, |v| ≤ k (k² = radius_sq) projected
  // through M holds the projected circle u² + v² ≤ k² (a homography keeps the inscribed conic inscribed), so its four
  // corners make the quad, where all four lie in front of the camera and the quadrilateral also holds the low-pass
  // disk; otherwise the box above. Fragments outside the box are discarded (`intersect`), as the reference never
  // evaluates them (where its compute_aabb box degenerates, the square could otherwise draw more).
  let k = sqrt(radius_sq);
  let w = vec4f(dot(t2, vec3f(-k, -k, 1.0)), dot(t2, vec3f(k, -k, 1.0)), dot(t2, vec3f(-k, k, 1.0)), dot(t2, vec3f(k, k, 1.0)));
  if (all(w > vec4f(1e-6 * abs(t2.z)))) {
    let p0 = vec2f(dot(t0, vec3f(-k, -k, 1.0)), dot(t1, vec3f(-k, -k, 1.0))) / w.x;
    let p1 = vec2f(dot(t0, vec3f(k, -k, 1.0)), dot(t1, vec3f(k, -k, 1.0))) / w.y;
    let p2 = vec2f(dot(t0, vec3f(-k, k, 1.0)), dot(t1, vec3f(-k, k, 1.0))) / w.z;
    let p3 = vec2f(dot(t0, vec3f(k, k, 1.0)), dot(t1, vec3f(k, k, 1.0))) / w.w;
    // The low-pass disk about its centre must lie inside every edge (0→1→3→2, either winding).
    let e = array<vec4f, 4>(vec4f(p0, p1), vec4f(p1, p3), vec4f(p3, p2), vec4f(p2, p0));
    var inside_min = 1e30;
    var inside_max = -1e30;
    for (var i = 0u; i < 4u; i++) {
      let d = e[i].zw - e[i].xy;
      let side = (d.x * (center.y - e[i].y) - d.y * (center.x - e[i].x)) / max(length(d), 1e-20);
      inside_min = min(inside_min, side);
      inside_max = max(inside_max, side);
    }
    if (inside_min >= disk || inside_max <= -disk) {
      let corners = array<vec2f, 4>(p0, p1, p2, p3);
      out.position = pixel_to_clip(corners[quad.corner]);
    }
  }
  out.box = vec4f(lo, hi);
  out.t0 = t0;
  out.t1 = t1;
  out.t2 = t2;
  out.center_opacity = vec3f(center, s.opacity);
  out.base = splat_base_color(index, s);
  out.normal = n;
  out.material = vec2f(s.reflectance, s.roughness);
  out.albedo = s.albedo;
  return out;
}

struct Hit {
  alpha: f32,
  depth: f32,
}

// α and depth of the splat at this fragment's pixel; α = 0 where the reference skips the pixel.
fn intersect(in: VsOut) -> Hit {
  let pixel = in.position.xy - 0.5;
  let k = pixel.x * in.t2 - in.t0;
  let l = pixel.y * in.t2 - in.t1;
  let p = cross(k, l);
  var hit = Hit(0.0, 0.0);
  if (p.z == 0.0 || any(pixel < in.box.xy) || any(pixel > in.box.zw)) {
    return hit;
  }
  let uv = p.xy / p.z;
  let d = in.center_opacity.xy - pixel;
  let rho3d = dot(uv, uv);
  let rho2d = 2.0 * dot(d, d);
  let rho = min(rho3d, rho2d);
  // Where the low-pass term wins, the reference takes the centre's depth (forward.cu).
  hit.depth = select(in.t2.z, uv.x * in.t2.x + uv.y * in.t2.y + in.t2.z, rho3d <= rho2d);
  let alpha = min(0.99, in.center_opacity.z * exp(-0.5 * rho));
  if (hit.depth >= SURFEL_NEAR && alpha >= 1.0 / 255.0) {
    hit.alpha = alpha;
  }
  return hit;
}

// The G-buffer layout's targets (render/gbuffer-layout-select.wgsl picks the precise or compact encoding).
struct MaterialTargets {
  @location(0) base: vec4f,
  @location(1) normal: vec4f,
  @location(2) albedo: vec4f,
  @location(3) surface: vec4f,
}

@fragment
fn fs_material(in: VsOut) -> MaterialTargets {
  let hit = intersect(in);
  if (hit.alpha == 0.0) {
    discard;
  }
  let t = gbuffer_encode(in.base, in.normal, in.albedo, in.material, hit.depth * frame.viewport.z, hit.alpha);
  return MaterialTargets(t.base, t.normal, t.albedo, t.surface);
}

// Scenes without material: the colour target alone.
@fragment
fn fs_color(in: VsOut) -> @location(0) vec4f {
  let hit = intersect(in);
  if (hit.alpha == 0.0) {
    discard;
  }
  return vec4f(in.base * hit.alpha, hit.alpha);
}
