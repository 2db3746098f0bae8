// Depth-sort time and order error, per precision mode, for growing splat counts: error against run time.
import { mat4 } from 'gl-matrix';
import { DepthSorter, orderErrorFraction, type SortPrecision } from '../src/loader/depth-sort.ts';
import { mortonCodes } from '../src/loader/morton-reorder.ts';
import { RadixSorter } from '../src/loader/radix-sort.ts';
import { spread, summarize, table, fmt, timeRuns, type Sample } from './lib/stats.ts';
import { mulberry32 } from '../scripts/scenes/prng.ts';

export interface SortBenchOptions {
  readonly counts: readonly number[];
  readonly runs: number;
}

/** Centres of a captured object: a noisy shell plus a filled core, in Morton order as the loader leaves them. */
function objectCenters(n: number, seed: number): Float32Array {
  const random = mulberry32(seed);
  const c = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) {
    const u = random() * 2 - 1, phi = random() * Math.PI * 2;
    const r = random() < 0.8 ? 1 + 0.02 * (random() - 0.5) : random();
    const s = Math.sqrt(1 - u * u);
    c[i * 3] = r * s * Math.cos(phi) * 1.5;
    c[i * 3 + 1] = r * u;
    c[i * 3 + 2] = r * s * Math.sin(phi);
  }
  // The worker sorts centres after the loader's Morton reorder, so benchmark that order.
  const order = new RadixSorter(n).sort(mortonCodes(c, n), n, 30);
  const reordered = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) reordered.set(c.subarray(order[i] * 3, order[i] * 3 + 3), i * 3);
  return reordered;
}

interface SortRow {
  splats: number;
  precision: SortPrecision;
  ms: Sample;
  orderError: number;
}

/**
 * What any sort must at least spend here, measured in the same run: one streaming pass over the centres
 * (read 12 B, write 4 B per splat) and one scatter of n indices to random places (what each radix pass does
 * in the worst case).
 */
function floors(n: number, runs: number): { streamMs: Sample; scatterMs: Sample } {
  const c = objectCenters(n, 5);
  const depth = new Float32Array(n);
  const target = new Uint32Array(n);
  const places = new Uint32Array(n);
  for (let i = 0; i < n; i++) places[i] = i;
  for (let i = n - 1; i > 0; i--) {
    const j = Math.floor(((i * 2654435761) >>> 0) / 4294967296 * (i + 1));
    const t = places[i]; places[i] = places[j]; places[j] = t;
  }
  const streamMs = timeRuns(() => streamPass(c, depth, n), runs, 3);
  const scatterMs = timeRuns(() => scatterPass(places, target, n), runs, 3);
  return { streamMs, scatterMs };
}

function streamPass(c: Float32Array, depth: Float32Array, n: number): void {
  for (let i = 0, j = 0; i < n; i++, j += 3) depth[i] = c[j] * 0.3 + c[j + 1] * 0.5 + c[j + 2] * 0.8;
}

function scatterPass(places: Uint32Array, target: Uint32Array, n: number): void {
  for (let i = 0; i < n; i++) target[places[i]] = i;
}

export async function runSortBench(options: SortBenchOptions) {
  const rows: SortRow[] = [];
  const limits = options.counts.map((n) => ({ splats: n, ...floors(n, options.runs) }));
  for (const n of options.counts) {
    const centers = objectCenters(n, 3);
    const sorter = new DepthSorter(centers);
    const out = new Uint32Array(n);
    const views = Array.from({ length: options.runs + 1 }, (_, i) => {
      const angle = (i / (options.runs + 1)) * Math.PI * 2;
      return mat4.lookAt(new Float32Array(16), [4 * Math.cos(angle), 1.5, 4 * Math.sin(angle)], [0, 0, 0], [0, 1, 0]) as Float32Array;
    });
    for (const precision of ['precise', 'fast'] as const) {
      const times: number[] = [];
      views.forEach((view, i) => {
        const t0 = performance.now();
        sorter.sort(view, precision, out);
        const dt = performance.now() - t0;
        if (i > 0) times.push(dt);
      });
      // Order error for one view, against the exact float64 order.
      const { indices } = sorter.sort(views[1], precision, out);
      rows.push({ splats: n, precision, ms: summarize(times), orderError: orderErrorFraction(centers, views[1], indices) });
    }
  }
  const markdown = [
    `### Depth sort: time against order error (one core, ${options.runs} views, median (min–max))`,
    '',
    table(
      ['splats', 'mode', 'key bits', 'sort ms', 'Msplats/s', 'order error (pairs out of order)'],
      rows.map((r) => [r.splats.toLocaleString('en'), r.precision, r.precision === 'precise' ? 32 : 16, spread(r.ms, 2), fmt(r.splats / 1e3 / r.ms.median, 1), r.orderError.toExponential(2)]),
    ),
    '',
    'Floors measured in the same run (no sort can beat one pass over the centres; a radix pass costs up to one random scatter):',
    '',
    table(['splats', 'one streaming pass ms', 'one random scatter ms'], limits.map((l) => [l.splats.toLocaleString('en'), spread(l.streamMs, 2), spread(l.scatterMs, 2)])),
    '',
    'Order error is the fraction of all splat pairs drawn in the wrong order against an exact float64 depth sort. ' +
      'Each sort is one pass over the centres (depth, near-plane cull, key, histograms) plus LSD radix scatters: ' +
      'two 16-bit passes for 32-bit keys, one for 16-bit keys.',
  ].join('\n');
  return { markdown, json: { sort: rows, floors: limits } };
}
