// Ref-Gaussian's equirect convention (refgaussian.md §3); the float64 twin is src/ibl/equirect.ts.
//   u = atan2(d.x, -d.z) / (2π) + 0.5,  v = acos(d.y) / π;  row 0 = +Y, centre column = -Z, u = 0.75 = +X.

const EQUIRECT_PI: f32 = 3.141592653589793;

// acos(d.y) is evaluated as atan2(|d.xz|, d.y): the same angle for a unit d, without acos's loss of precision
// near the poles in f32 (and d need not be normalised).
fn equirect_uv(d: vec3f) -> vec2f {
  return vec2f(atan2(d.x, -d.z) * (0.5 / EQUIRECT_PI) + 0.5, atan2(length(d.xz), d.y) / EQUIRECT_PI);
}

// Inverse: θ = πv, φ = π(2u - 1), d = (sinθ sinφ, cosθ, -sinθ cosφ).
fn equirect_direction(uv: vec2f) -> vec3f {
  let theta = EQUIRECT_PI * uv.y;
  let phi = EQUIRECT_PI * (2.0 * uv.x - 1.0);
  let s = sin(theta);
  return vec3f(s * sin(phi), cos(theta), -s * cos(phi));
}

// Bilinear read of an equirect texture along d from textureLoad (exact f32 weights on every device): texel centres at
// (i + .5)/size, u wraps, rows clamp at the poles (as sampleEquirectBilinear's 'clamp' in src/ibl/verification/prefilter-reference.ts).
fn equirect_bilinear_load(equirect: texture_2d<f32>, d: vec3f) -> vec3f {
  let dims = vec2i(textureDimensions(equirect));
  let p = equirect_uv(d) * vec2f(dims) - 0.5;
  let p0 = floor(p);
  let t = p - p0;
  let i0 = vec2i(p0);
  let c0 = ((i0.x % dims.x) + dims.x) % dims.x;
  let c1 = (c0 + 1) % dims.x;
  let r0 = clamp(i0.y, 0, dims.y - 1);
  let r1 = clamp(i0.y + 1, 0, dims.y - 1);
  let top = mix(textureLoad(equirect, vec2i(c0, r0), 0).rgb, textureLoad(equirect, vec2i(c1, r0), 0).rgb, t.x);
  let bottom = mix(textureLoad(equirect, vec2i(c0, r1), 0).rgb, textureLoad(equirect, vec2i(c1, r1), 0).rgb, t.x);
  return mix(top, bottom, t.y);
}
