import type { HdrImage } from './rgbe/rgbe-image.ts';

/**
 * Exact solid angles of cube texels and equirect pixels (the equirect one also weighs the studio build's bright
 * pixels, studio-env-lights.ts), and the radiant integral ∫ L dΩ of a cube level or an equirect (per channel), for
 * energy checks: a GGX prefilter with N = V = R is a normalised rotation-invariant convolution, so it leaves ∫ L dΩ
 * over the sphere unchanged.
 */
const faceAreaTo = (x: number, y: number) => Math.atan2(x * y, Math.sqrt(x * x + y * y + 1));

/** Exact solid angle of texel (x, y) of an N×N cube face (the GPU build uses the centre-Jacobian approximation). */
export function cubeTexelSolidAngle(x: number, y: number, size: number): number {
  const x0 = (2 * x) / size - 1,
    y0 = (2 * y) / size - 1,
    x1 = x0 + 2 / size,
    y1 = y0 + 2 / size;
  return faceAreaTo(x0, y0) - faceAreaTo(x0, y1) - faceAreaTo(x1, y0) + faceAreaTo(x1, y1);
}

/** ∫ L dΩ of a cube level given as `channels` values per texel (layer-major, rows top to bottom); rgb only. */
export function cubeRadiantIntegral(data: ArrayLike<number>, size: number, channels: number): [number, number, number] {
  const out: [number, number, number] = [0, 0, 0];
  for (let y = 0; y < size; y++) {
    for (let x = 0; x < size; x++) {
      const omega = cubeTexelSolidAngle(x, y, size);
      for (let f = 0; f < 6; f++) {
        const o = ((f * size + y) * size + x) * channels;
        for (let c = 0; c < 3; c++) out[c] += data[o + c] * omega;
      }
    }
  }
  return out;
}

/** Exact solid angle of a pixel in row `row` of a `width`×`height` equirect: Δφ = 2π/W times cos θ0 − cos θ1. */
export function equirectPixelSolidAngle(row: number, width: number, height: number): number {
  return ((2 * Math.PI) / width) * (Math.cos((Math.PI * row) / height) - Math.cos((Math.PI * (row + 1)) / height));
}

/** ∫ L dΩ of an equirect: pixel (row, col) spans Δφ = 2π/W and cos θ from cos(π·row/H) to cos(π(row+1)/H). */
export function equirectRadiantIntegral(image: HdrImage): [number, number, number] {
  const { width: w, height: h, data } = image;
  const out: [number, number, number] = [0, 0, 0];
  for (let r = 0; r < h; r++) {
    const omega = equirectPixelSolidAngle(r, w, h);
    for (let c = 0; c < w; c++) for (let k = 0; k < 3; k++) out[k] += data[(r * w + c) * 3 + k] * omega;
  }
  return out;
}
