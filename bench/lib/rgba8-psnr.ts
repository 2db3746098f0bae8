/** PSNR (dB, peak 1) between two RGBA8 images over their RGB channels (alpha ignored); Infinity when they are equal. */
export function rgba8Psnr(a: Uint8Array, b: Uint8Array): number {
  let se = 0;
  for (let i = 0; i < a.length; i++) if ((i & 3) !== 3) se += ((a[i] - b[i]) / 255) ** 2;
  const mse = se / ((a.length / 4) * 3);
  return mse === 0 ? Infinity : 10 * Math.log10(1 / mse);
}
