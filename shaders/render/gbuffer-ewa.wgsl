// G-buffer pass for 3D Gaussians (standard 3DGS): the EWA splatting of Zwicker et al. as 3DGS rasterises it
// (refgaussian.md §6), as instanced quads from the back-to-front order buffer, premultiplied "over" blending into
// the colour target alone (3DGS scenes have no material).
//
// Per splat (vertex stage), in view space t (looking down −z, depth d = −t.z): culled unless d > 0.2; the
// perspective Jacobian at t with x/d and y/d clamped to ±1.3·tan(fov/2) (3DGS's guard against huge off-screen
// footprints), J rows (f/d, 0, f·x/d²) and (0, −f/d, −f·y/d²) (pixel y runs down); Σ2D = J·W·Σ3D·Wᵀ·Jᵀ + 0.3·I
// (the 0.3-pixel dilation) with Σ3D = R·S²·Rᵀ; conic = Σ2D⁻¹. Per fragment, with d = centre − pixel:
// power = −½·dᵀ·conic·d; α = min(0.99, o·exp(power)), discarded below 1/255 and outside the 3σ ellipse
// (power < −4.5), so the result does not depend on the quad's shape. The quad is the box, along the ellipse's own
// axes, of the part that can pass both tests (dᵀ·conic·d ≤ min(9, 2·ln(255·o))): the same pixels as 3DGS's
// axis-aligned 3σ box, with far fewer fragments for thin diagonal or faint splats.
// Prelude: splatLayoutWgsl (RECORD_WORDS, HAS_SCALE2, SH_*) and SURFEL_NEAR.
#include "render/gbuffer-common.wgsl"

const EWA_DILATION: f32 = 0.3;
const EWA_FRUSTUM_GUARD: f32 = 1.3;
const EWA_CUTOFF_POWER: f32 = -4.5;

struct VsOut {
  @builtin(position) position: vec4f,
  // The conic (Σ2D⁻¹: xx, xy, yy).
  @location(0) @interpolate(flat) conic: vec3f,
  // xy: projected centre in pixels (index space); z: opacity.
  @location(1) @interpolate(flat) center_opacity: vec3f,
  @location(2) @interpolate(flat) base: vec3f,
}

fn culled() -> VsOut {
  var out: VsOut;
  out.position = CULLED_POSITION;
  return out;
}

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance: u32) -> VsOut {
  let quad = quad_vertex(vertex_index, instance);
  if (quad.past_end) {
    return culled();
  }
  let index = quad.index;
  let s = fetch_splat(index);
  let t = (frame.view * vec4f(s.position, 1.0)).xyz;
  let depth = -t.z;
  if (!(depth > SURFEL_NEAR)) {
    return culled();
  }
  let focal = frame.viewport.w;
  let limit = EWA_FRUSTUM_GUARD * 0.5 * frame.viewport.xy / focal;
  let txy = clamp(t.xy / depth, -limit, limit);
  let j0 = vec3f(focal / depth, 0.0, focal * txy.x / depth);
  let j1 = vec3f(0.0, -focal / depth, -focal * txy.y / depth);
  // The scaled axes in view space: Σ3D = M·Mᵀ with M = W·R·S.
  let w = mat3x3f(frame.view[0].xyz, frame.view[1].xyz, frame.view[2].xyz);
  let axes = quat_to_mat3(s.rotation);
  let m0 = w * (axes[0] * s.scale.x);
  let m1 = w * (axes[1] * s.scale.y);
  let m2 = w * (axes[2] * s.scale.z);
  let a = vec3f(dot(j0, m0), dot(j0, m1), dot(j0, m2));
  let b = vec3f(dot(j1, m0), dot(j1, m1), dot(j1, m2));
  let cov = vec3f(dot(a, a) + EWA_DILATION, dot(a, b), dot(b, b) + EWA_DILATION);
  // det = |a|²|b|² − (a·b)² + ε(|a|² + |b|²) + ε², with the first two terms as |a × b|² (Lagrange's identity):
  // cov.x·cov.z − cov.y² cancels catastrophically in f32 for needles (|a| ~ 1e5 px, det ~ 0.3·|a|²).
  let ab = cross(a, b);
  let det = dot(ab, ab) + EWA_DILATION * (dot(a, a) + dot(b, b)) + EWA_DILATION * EWA_DILATION;
  if (!(det > 0.0)) {
    return culled();
  }
  let radius_sq = visible_radius_sq(s.opacity, -2.0 * EWA_CUTOFF_POWER);
  if (!(radius_sq > 0.0)) {
    return culled();
  }
  let c = clip_to_pixel(frame.view_proj * vec4f(s.position, 1.0));
  let center = c.xy / c.z;
  // Eigen-decomposition of Σ2D without cancellation: λ₁ = mid + r, λ₂ = det/λ₁, and λ₁'s eigenvector from the
  // row whose entry (λ₁ − diagonal) is at least r.
  let half_diff = 0.5 * (cov.x - cov.z);
  let r = sqrt(half_diff * half_diff + cov.y * cov.y);
  let lambda1 = 0.5 * (cov.x + cov.z) + r;
  let lambda2 = det / lambda1;
  var v1 = select(vec2f(cov.y, lambda1 - cov.x), vec2f(lambda1 - cov.z, cov.y), cov.x >= cov.z);
  let v1_len = length(v1);
  v1 = select(vec2f(1.0, 0.0), v1 / v1_len, v1_len > 0.0);
  let v2 = vec2f(-v1.y, v1.x);

  var out: VsOut;
  out.position = oriented_quad_corner(quad.corner, center, v1 * sqrt(radius_sq * lambda1), v2 * sqrt(radius_sq * lambda2));
  out.conic = vec3f(cov.z, -cov.y, cov.x) / det;
  out.center_opacity = vec3f(center, s.opacity);
  out.base = splat_base_color(index, s);
  return out;
}

@fragment
fn fs_color(in: VsOut) -> @location(0) vec4f {
  let d = in.center_opacity.xy - (in.position.xy - 0.5);
  let power = -0.5 * (in.conic.x * d.x * d.x + in.conic.z * d.y * d.y) - in.conic.y * d.x * d.y;
  let alpha = min(0.99, in.center_opacity.z * exp(power));
  if (power < EWA_CUTOFF_POWER || alpha < 1.0 / 255.0) {
    discard;
  }
  return vec4f(in.base * alpha, alpha);
}
