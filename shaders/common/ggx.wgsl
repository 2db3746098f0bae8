// GGX microfacet terms shared by the BRDF LUT and the environment filter. `alpha_sq` is α² with α = roughness²
// (so α² = roughness⁴); the float64 twins are in src/ibl/verification/cpu-reference.ts.

const GGX_PI: f32 = 3.141592653589793;

// D_GGX(h) = α² / (π ((n·h)² (α² - 1) + 1)²), written as α² / (π (|n×h|² + (n·h)² α²)²) so the denominator keeps
// its precision when n·h → 1 and α² is tiny (nvdiffrec's ndfGGX loses it there). n·h is clamped to [0, 1].
fn ggx_ndf(n: vec3f, h: vec3f, alpha_sq: f32) -> f32 {
  let c = cross(n, h);
  let nh = clamp(dot(n, h), 0.0, 1.0);
  let d = dot(c, c) + nh * nh * alpha_sq;
  return alpha_sq / (GGX_PI * d * d);
}

// (n·l)·D_GGX(h) up to the constant α²/π, for the half vector h of n and a unit l, from n·l alone: (n·h)² =
// (1 + n·l)/2 and |n×h|² = (1 − n·l)/2, so ggx_ndf's denominator is c.x + c.y·(n·l) with c from
// ggx_lobe_constants. The environment sum evaluates it per texel pair; the constant cancels in Σ w·L / Σ w·Ω.
// Near n·l = 1 the sum cancels down to about α², so its relative error is about 1e-7/α²: fine for the summed levels
// (α² ≥ 0.007), not for a near-mirror lobe (ggx_ndf there).
fn ggx_lobe_constants(alpha_sq: f32) -> vec2f {
  return vec2f(0.5 * (1.0 + alpha_sq), 0.5 * (alpha_sq - 1.0));
}

fn ggx_lobe_of_nl(nl: f32, c: vec2f) -> f32 {
  let d = c.x + c.y * nl;
  return nl / (d * d);
}

// Height-correlated Smith visibility V = G₂ / (4 n·v n·l) (Heitz 2014, Filament's V_SmithGGXCorrelated).
fn smith_ggx_correlated_visibility(nov: f32, nol: f32, alpha_sq: f32) -> f32 {
  let gv = nol * sqrt(nov * nov * (1.0 - alpha_sq) + alpha_sq);
  let gl = nov * sqrt(nol * nol * (1.0 - alpha_sq) + alpha_sq);
  return 0.5 / max(gv + gl, 1e-30);
}

// Point i of an n-point Hammersley set: (i/n, radical inverse of i). Exact in f32 for n ≤ 2^24.
fn hammersley(i: u32, n: u32) -> vec2f {
  return vec2f(f32(i) / f32(n), f32(reverseBits(i)) * 2.3283064365386963e-10);
}

// GGX-distributed half vector about +Z for the sample point xi: φ = 2π ξ.x, and from the GGX CDF
// cos²θ = (1 - ξ.y) / (1 + (α² - 1) ξ.y), written as (1 - ξ.y) / ((1 - ξ.y) + α² ξ.y) with the matching
// sin²θ = α² ξ.y / (...): 1 - ξ.y is exact in f32 and nothing cancels, even for α² ≈ 1e-11 at roughness → 0.
fn ggx_sample_half_vector(xi: vec2f, alpha_sq: f32) -> vec3f {
  let phi = 2.0 * GGX_PI * xi.x;
  let rest = 1.0 - xi.y;
  let denom = rest + alpha_sq * xi.y;
  let cos_theta = sqrt(rest / denom);
  let sin_theta = sqrt(alpha_sq * xi.y / denom);
  return vec3f(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}
