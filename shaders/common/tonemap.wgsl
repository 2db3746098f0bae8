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

// AgX (Troy Sobotka's, Blender 4's default; base contrast, no look) in Filament's and three.js's matrix + log2 +
// sigmoid form, linear Rec. 709 in and out. A mat3x3f built from a matrix's ROWS and applied as `c * m` is m·c
// (vector × matrix dots c with each column). Constants and sources: src/render/tonemap.ts. The input is capped at
// 1e4 (past the log window's top, 2^4.03 ≈ 16.3, so the same output) so that the matrices cannot overflow f32.
fn tonemap_agx(c_in: vec3f) -> vec3f {
  const rec709_to_rec2020 = mat3x3f(
    vec3f(0.627403895934699, 0.3292830383778838, 0.04331306568741722),
    vec3f(0.06909728935823199, 0.919540395075459, 0.011362315566309157),
    vec3f(0.016391438875150228, 0.08801330787722578, 0.895595253247624),
  );
  const rec2020_to_rec709 = mat3x3f(
    vec3f(1.6604910021084347, -0.5876411387885495, -0.07284986331988486),
    vec3f(-0.12455047452159052, 1.1328998971259598, -0.008349422604369487),
    vec3f(-0.01815076335490522, -0.10057889800800736, 1.1187296613629125),
  );
  const inset = mat3x3f(
    vec3f(0.856627153315983, 0.0951212405381588, 0.0482516061458583),
    vec3f(0.137318972929847, 0.761241990602591, 0.101439036467562),
    vec3f(0.11189821299995, 0.0767994186031903, 0.811302368396859),
  );
  const outset = mat3x3f(
    vec3f(1.1271005818144368, -0.11060664309660322, -0.01649393871783457),
    vec3f(-0.1413297634984383, 1.1578237022162718, -0.016493938717834257),
    vec3f(-0.14132976349843826, -0.11060664309660294, 1.2519364065950402),
  );
  // log2(0.18) − 10 and log2(0.18) + 6.5 stops.
  const min_ev = -12.473931188332411;
  const max_ev = 4.026068811667588;
  let c = min(c_in, vec3f(1e4)) * rec709_to_rec2020 * inset;
  let x = clamp((log2(max(c, vec3f(1e-10))) - min_ev) / (max_ev - min_ev), vec3f(0.0), vec3f(1.0));
  // Wrensch's 6th-order fit of the base-contrast sigmoid, in Horner form.
  let s = ((((((15.5 * x - 40.14) * x + 31.96) * x - 6.868) * x + 0.4298) * x + 0.1191) * x) - 0.00232;
  let display = pow(max(s * outset, vec3f(0.0)), vec3f(2.2));
  return clamp(display * rec2020_to_rec709, vec3f(0.0), vec3f(1.0));
}

// Reinhard's simple operator c/(1 + c) per channel; the cap keeps 1 + c finite (the result is 1 to f32 there).
fn tonemap_reinhard(c_in: vec3f) -> vec3f {
  let c = min(c_in, vec3f(1e30));
  return c / (1.0 + c);
}

// No curve: the clamp to [0, 1] alone.
fn tonemap_linear(c: vec3f) -> vec3f {
  return clamp(c, vec3f(0.0), vec3f(1.0));
}
