// Display transforms of `studio` mode; float64 twins and sources: src/render/tonemap.ts. Colours are linear
// Rec. 709 / sRGB primaries. Names avoid common/reference-env.wgsl's `srgb_oetf`, so both may share a module.

// sRGB EOTF (IEC 61966-2-1), display-encoded → linear: x/12.92 up to 0.04045, else ((x + 0.055)/1.055)^2.4
// (continued past 1 along the power curve). The max() only keeps pow's argument positive in the unused lane.
fn srgb_to_linear(x: vec3f) -> vec3f {
  let curve = pow((max(x, vec3f(0.04045)) + 0.055) / 1.055, vec3f(2.4));
  return select(curve, x / 12.92, x <= vec3f(0.04045));
}

// sRGB OETF, linear → display-encoded: 12.92x up to 0.0031308, else 1.055·x^(1/2.4) − 0.055.
fn linear_to_srgb(x: vec3f) -> vec3f {
  let curve = 1.055 * pow(max(x, vec3f(0.0031308)), vec3f(1.0 / 2.4)) - 0.055;
  return select(curve, 12.92 * x, x <= vec3f(0.0031308));
}

// Khronos PBR Neutral (KhronosGroup/ToneMapping, PBR_Neutral/pbrNeutral.glsl), input non-negative linear, output
// linear in [0, 1]: offset f = x − 6.25x² (x = min channel < 0.08) else 0.04; c − f below the compression start
// 0.8 − 0.04; above it the peak p goes to 1 − d²/(p + d − Ks) (d = 1 − Ks), and the colour is mixed towards that
// grey by 1 − 1/(0.15·(p − p_new) + 1).
fn tonemap_pbr_neutral(color_in: vec3f) -> vec3f {
  const start_compression = 0.8 - 0.04;
  const desaturation = 0.15;
  let x = min(color_in.r, min(color_in.g, color_in.b));
  let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
  var color = color_in - offset;
  let peak = max(color.r, max(color.g, color.b));
  if (peak < start_compression) {
    return color;
  }
  const d = 1.0 - start_compression;
  let new_peak = 1.0 - d * d / (peak + d - start_compression);
  color *= new_peak / peak;
  let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
  return mix(color, vec3f(new_peak), g);
}

// Narkowicz's ACES fit (2016), as published (pre-exposed: 1 → 0.80): saturate(x(2.51x + 0.03)/(x(2.43x + 0.59) +
// 0.14)). The curve reaches 1 at x ≈ 7.24 and stays saturated; the input is capped at 1e4 (same output) so that
// x² cannot overflow f32.
fn tonemap_aces_narkowicz(x_in: vec3f) -> vec3f {
  let x = min(x_in, vec3f(1e4));
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), vec3f(0.0), vec3f(1.0));
}
