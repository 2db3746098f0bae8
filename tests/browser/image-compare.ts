// Perceptual image comparison of the screenshot tests (goldens).
/**
 * Perceptual comparison: pixels differ when their colour distance (CIE76 ΔE on sRGB → Lab) is above 3 (about
 * twice the just-noticeable difference); a render matches when under 0.5 % of its pixels differ and none by
 * more than ΔE 20. Software rasterisers and GPUs differ in the last bit of f16 blending and filtering, which this
 * absorbs; a wrong formula, a flipped axis or a missing splat does not pass.
 */
export const DELTA_E = 3,
  MAX_DIFFERENT = 0.005,
  MAX_DELTA_E = 20;

function toLab(r: number, g: number, b: number): [number, number, number] {
  const lin = (c: number) => {
    const x = c / 255;
    return x <= 0.04045 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4;
  };
  const [R, G, B] = [lin(r), lin(g), lin(b)];
  const X = (0.4124 * R + 0.3576 * G + 0.1805 * B) / 0.95047,
    Y = 0.2126 * R + 0.7152 * G + 0.0722 * B,
    Z = (0.0193 * R + 0.1192 * G + 0.9505 * B) / 1.08883;
  const f = (t: number) => (t > 216 / 24389 ? Math.cbrt(t) : ((24389 / 27) * t + 16) / 116);
  return [116 * f(Y) - 16, 500 * (f(X) - f(Y)), 200 * (f(Y) - f(Z))];
}

export function compareImages(
  a: Uint8Array,
  b: Uint8Array,
  pixels: number,
  channelsA: number,
  channelsB: number,
): { different: number; worst: number } {
  let different = 0,
    worst = 0;
  for (let i = 0; i < pixels; i++) {
    const p = toLab(a[i * channelsA], a[i * channelsA + 1], a[i * channelsA + 2]);
    const q = toLab(b[i * channelsB], b[i * channelsB + 1], b[i * channelsB + 2]);
    const d = Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
    if (d > DELTA_E) different++;
    worst = Math.max(worst, d);
  }
  return { different: different / pixels, worst };
}
