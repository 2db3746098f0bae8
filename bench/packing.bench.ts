// Packing: error against cost. guitar.ply stored in each encoding of bench/lib/cloud-variants.ts (ours = the GPU
// record), decoded back to floats and drawn by the float64 CPU reference rasteriser (tests/render/cpu-reference, the
// renderer's independent oracle) from three views; PSNR against the same frames drawn from the float32 attributes.
// The renderer is the same for every row, so the difference is the encoding's alone. Cost: GPU bytes per splat
// (what every frame reads) and, for ours, the time to pack on this CPU.
import { existsSync, readFileSync } from 'node:fs';
import { parsePly } from '../src/loader/ply-parser.ts';
import { packSplats } from '../src/loader/splat-packing.ts';
import type { SplatCloud } from '../src/loader/splat-cloud.ts';
import type { PinholeCamera } from '../src/render/camera.ts';
import { renderGaussiansCpu } from '../tests/render/cpu-reference/gaussian-raster.ts';
import { cloudVariants } from './lib/cloud-variants.ts';
import { fmt, spread, table, timeRuns } from './lib/stats.ts';

export interface PackingBenchOptions {
  readonly guitarPath: string;
  readonly size: number;
  readonly runs: number;
}

/** The capture composited over white, clamped to [0, 1] as a display shows it. */
function draw(cloud: SplatCloud, camera: PinholeCamera): Float64Array {
  const r = renderGaussiansCpu(cloud, camera);
  const out = new Float64Array(r.color.length);
  for (let i = 0; i < r.alpha.length; i++)
    for (let c = 0; c < 3; c++) out[3 * i + c] = Math.min(1, Math.max(0, r.color[3 * i + c] + 1 - r.alpha[i]));
  return out;
}

function psnr(a: Float64Array, b: Float64Array): number {
  let se = 0;
  for (let i = 0; i < a.length; i++) se += (a[i] - b[i]) ** 2;
  return se === 0 ? Infinity : 10 * Math.log10(a.length / se);
}

export async function runPackingBench(
  o: PackingBenchOptions,
): Promise<{ markdown: string; json: Record<string, unknown> }> {
  if (!existsSync(o.guitarPath))
    return { markdown: 'Skipped: tests/fixtures/scenes/guitar.ply is missing.', json: { skipped: true } };
  const cloud = parsePly(new Uint8Array(readFileSync(o.guitarPath))).cloud;
  const target: [number, number, number] = [0.08, -2.0, 0.2];
  const cameras: PinholeCamera[] = (
    [
      [1.5, -2.4, 5.5],
      [-4.5, -3.0, 1.0],
      [0.5, -6.5, -3.5],
    ] as [number, number, number][]
  ).map((eye) => ({
    eye,
    target,
    up: [0, -1, 0],
    fovyDeg: 45,
    width: o.size,
    height: o.size,
  }));
  const reference = cameras.map((c) => draw(cloud, c));
  const packMs = timeRuns(() => packSplats(cloud), o.runs);
  const rows = cloudVariants(cloud).map((v) => {
    const decoded = v.decode(cloud);
    return {
      encoding: v.name,
      bytesPerSplat: v.bytesPerSplat,
      psnrDb: cameras.map((c, i) => psnr(draw(decoded, c), reference[i])),
    };
  });
  const dB = (x: number) => (Number.isFinite(x) ? fmt(x, 1) : '∞');
  const markdown =
    `guitar.ply (${cloud.count.toLocaleString('en')} splats, SH degree ${cloud.shDegree}) drawn by the float64 CPU rasteriser at ${o.size}×${o.size} from 3 views, ` +
    `over white; PSNR against the float32 attributes (∞ = identical). Packing ours takes ${spread(packMs)} ms here (median of ${o.runs}, one core).\n\n` +
    table(
      ['encoding', 'GPU B/splat', 'PSNR view 1 / 2 / 3 (dB)'],
      rows.map((r) => [r.encoding, r.bytesPerSplat, r.psnrDb.map(dB).join(' / ')]),
    );
  return { markdown, json: { scene: 'guitar.ply', size: o.size, packMs, rows } };
}
