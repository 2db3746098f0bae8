/** PSNR (peak 1) of an RGBA8 GPU readback against a float RGB image in [0, 1] (alpha ignored), and its non-finite count. */
export function psnr(gpu: Uint8Array, cpu: Float64Array): { psnr: number; nonFinite: number } {
  let se = 0,
    nonFinite = 0;
  const n = cpu.length / 3;
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < 3; k++) {
      const c = cpu[i * 3 + k];
      if (!Number.isFinite(c)) nonFinite++;
      se += (gpu[i * 4 + k] / 255 - c) ** 2;
    }
  }
  return { psnr: 10 * Math.log10(1 / Math.max(se / (3 * n), 1e-12)), nonFinite };
}
