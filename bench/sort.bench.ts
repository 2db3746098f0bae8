// Depth-sort time and order error, per precision mode, for growing splat counts: error against run time.
import { mat4 } from 'gl-matrix';
import {
  DepthSorter,
  orderErrorFraction,
  type SortImplementation,
  type SortPrecision,
} from '../src/loader/depth-sort.ts';
import { balancedKeyBits } from '../src/loader/wasm-depth-sort.ts';
import { mortonCodes } from '../src/loader/morton-reorder.ts';
import { RadixSorter } from '../src/loader/radix-sort.ts';
import { spread, summarize, table, fmt, timeRuns, type Sample } from './lib/stats.ts';
import { mulberry32 } from '../scripts/scenes/prng.ts';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { existsSync, readFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';
import { runSortImageBench, type OrderSource } from './sort-image.bench.ts';
import { gs3dSorter } from './lib/gs3d-sorter.ts';
import { sparkSorter } from './lib/spark-sorter.ts';

export interface SortBenchOptions {
  readonly counts: readonly number[];
  readonly runs: number;
  /** guitar.ply, for the image difference the order errors cause (skipped when missing or without a GPU adapter). */
  readonly guitarPath: string;
}

/** Centres of a captured object: a noisy shell plus a filled core, in Morton order as the loader leaves them. */
function objectCenters(n: number, seed: number): Float32Array {
  const random = mulberry32(seed);
  const c = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) {
    const u = random() * 2 - 1,
      phi = random() * Math.PI * 2;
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
  /** wasm or js: which code sorted this precision. */
  implementation: string;
  keyBits: number;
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
    const j = Math.floor((((i * 2654435761) >>> 0) / 4294967296) * (i + 1));
    const t = places[i];
    places[i] = places[j];
    places[j] = t;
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

/** A worker-style message target: PlayCanvas's SortWorker(myself) listens on it and posts the order back. */
interface FakeWorkerScope {
  addEventListener(type: 'message', listener: (message: { data: unknown }) => void): void;
  postMessage(message: { order: ArrayBuffer; count: number; sortTime: number }, transfer?: ArrayBuffer[]): void;
}

interface PeerSorter {
  readonly name: string;
  /** The peer's own draw order: back to front, or near to far (reversed outside the timing, free for a renderer). */
  readonly backToFront: boolean;
  /** Untimed set-up for a view: what the peer computes on the GPU before its CPU sort (Spark's readback metric). */
  prepare?(view: Float32Array): void;
  /** Timed: the peer's CPU sort for the view (a worker RPC may answer on the microtask queue). */
  sort(view: Float32Array): Uint32Array | Promise<Uint32Array>;
}

/** The projection the gaussian-splats-3d peer's view-projection uses (it sorts by clip-space depth). */
const PEER_PROJECTION = mat4.perspective(new Float32Array(16), Math.PI / 4, 1, 0.1, 1000) as Float32Array;

/** Key bits a mode sorts by where it ran: `balanced` in JS falls back to `precise`'s 32. */
function keyBitsOf(precision: SortPrecision, implementation: SortImplementation, count: number): number {
  if (precision === 'fast') return 16;
  return precision === 'balanced' && implementation === 'wasm' ? balancedKeyBits(count) : 32;
}

/** gaussian-splats-3d's WASM sort (bench/lib/gs3d-sorter.ts) behind the same interface, given view matrices. */
async function gaussianSplats3dSorter(centers: Float32Array): Promise<PeerSorter | null> {
  const peer = await gs3dSorter(centers);
  if (!peer) return null;
  const viewProjection = new Float32Array(16);
  return {
    name: peer.name,
    backToFront: true,
    sort: (view) => peer.sort(mat4.multiply(viewProjection, PEER_PROJECTION, view) as Float32Array),
  };
}

/**
 * Spark's sort worker (bench/lib/spark-sorter.ts): its WASM `sort32_splats` on the float32 metric its GPU pass reads
 * back (distance along the view direction + 100); the metric is made outside the timing. Its order is back to front.
 */
async function sparkPeerSorter(centers: Float32Array): Promise<PeerSorter | null> {
  const peer = await sparkSorter(centers);
  if (!peer) return null;
  return { name: peer.name, backToFront: true, prepare: (view) => peer.prepare(view), sort: () => peer.sort() };
}

/**
 * PlayCanvas's gsplat sort worker (the engine's `SortWorker`, a counting sort over 10–20-bit keys along the camera
 * direction with 32 adaptive bins), driven in isolation through a stand-in for its worker scope, on the same centres
 * and views. Its order is near to far; reversed here (free for a renderer) to compare with back to front.
 */
async function playcanvasSorter(centers: Float32Array): Promise<PeerSorter | null> {
  const require = createRequire(import.meta.url);
  let file: string;
  try {
    file = join(dirname(require.resolve('playcanvas')), 'playcanvas/src/scene/gsplat/gsplat-sort-worker.js');
  } catch {
    return null;
  }
  if (!existsSync(file)) return null;
  const { SortWorker } = (await import(pathToFileURL(file).href)) as { SortWorker: (scope: FakeWorkerScope) => void };
  let listener: ((message: { data: unknown }) => void) | null = null;
  let result: Uint32Array | null = null;
  SortWorker({
    addEventListener: (_type, fn) => (listener = fn),
    postMessage: (m) => (result = new Uint32Array(m.order)),
  });
  listener!({ data: { centers: centers.slice().buffer } });
  const n = centers.length / 3;
  const version = JSON.parse(readFileSync(join(dirname(require.resolve('playcanvas')), '..', 'package.json'), 'utf8'))
    .version as string;
  return {
    name: `playcanvas ${version} SortWorker`,
    backToFront: false,
    sort: (view) => {
      // Camera position and forward direction from the view matrix (camera looks down −Z).
      const forward = { x: -view[2], y: -view[6], z: -view[10] };
      const t = [view[12], view[13], view[14]];
      const position = {
        x: -(view[0] * t[0] + view[1] * t[1] + view[2] * t[2]),
        y: -(view[4] * t[0] + view[5] * t[1] + view[6] * t[2]),
        z: -(view[8] * t[0] + view[9] * t[1] + view[10] * t[2]),
      };
      result = null;
      listener!({ data: { order: new Uint32Array(n).buffer, cameraPosition: position, cameraDirection: forward } });
      return result!;
    },
  };
}

/** A peer's sort as an order source for the image bench: drawn back to front like ours, all splats (peers cull nothing). */
function peerOrder(make: (centers: Float32Array) => Promise<PeerSorter | null>) {
  return async (centers: Float32Array): Promise<OrderSource | null> => {
    const peer = await make(centers);
    if (!peer) return null;
    return {
      name: peer.name,
      order: async (view: Float32Array) => {
        peer.prepare?.(view);
        const order = await peer.sort(view);
        return { indices: peer.backToFront ? order.slice() : order.slice().reverse(), visible: centers.length / 3 };
      },
    };
  };
}

interface PeerSortRow {
  splats: number;
  peer: string;
  ms: Sample;
  oursPreciseMs: Sample;
  oursBalancedMs: Sample;
  oursFastMs: Sample;
  orderError: number;
}

export async function runSortBench(options: SortBenchOptions) {
  const rows: SortRow[] = [];
  const peerRows: PeerSortRow[] = [];
  const limits = options.counts.map((n) => ({ splats: n, ...floors(n, options.runs) }));
  for (const n of options.counts) {
    const centers = objectCenters(n, 3);
    const sorter = new DepthSorter(centers);
    const out = new Uint32Array(n);
    const views = Array.from({ length: options.runs + 1 }, (_, i) => {
      const angle = (i / (options.runs + 1)) * Math.PI * 2;
      return mat4.lookAt(
        new Float32Array(16),
        [4 * Math.cos(angle), 1.5, 4 * Math.sin(angle)],
        [0, 0, 0],
        [0, 1, 0],
      ) as Float32Array;
    });
    for (const precision of ['precise', 'balanced', 'fast'] as const) {
      const times: number[] = [];
      views.forEach((view, i) => {
        const t0 = performance.now();
        sorter.sort(view, precision, out);
        const dt = performance.now() - t0;
        if (i > 0) times.push(dt);
      });
      // Order error for one view, against the exact float64 order.
      const { indices } = sorter.sort(views[1], precision, out);
      rows.push({
        splats: n,
        precision,
        implementation: sorter.implementation(precision),
        keyBits: keyBitsOf(precision, sorter.implementation(precision), n),
        ms: summarize(times),
        orderError: orderErrorFraction(centers, views[1], indices),
      });
    }
    for (const make of [playcanvasSorter, gaussianSplats3dSorter, sparkPeerSorter]) {
      const peer = await make(centers);
      if (!peer) continue;
      // Alternate ours (every mode) and the peer view by view, so all see the same machine.
      const oursTimes: number[] = [],
        balancedTimes: number[] = [],
        fastTimes: number[] = [],
        peerTimes: number[] = [];
      let peerOrder = new Uint32Array(0);
      for (const [i, view] of views.entries()) {
        peer.prepare?.(view);
        const t0 = performance.now();
        sorter.sort(view, 'precise', out);
        const t1 = performance.now();
        const order = await peer.sort(view);
        const t2 = performance.now();
        sorter.sort(view, 'fast', out);
        const t3 = performance.now();
        sorter.sort(view, 'balanced', out);
        const t4 = performance.now();
        if (i > 0) {
          oursTimes.push(t1 - t0);
          peerTimes.push(t2 - t1);
          fastTimes.push(t3 - t2);
          balancedTimes.push(t4 - t3);
        }
        if (i === 1) peerOrder = peer.backToFront ? order.slice() : order.slice().reverse();
      }
      peerRows.push({
        splats: n,
        peer: peer.name,
        ms: summarize(peerTimes),
        oursPreciseMs: summarize(oursTimes),
        oursBalancedMs: summarize(balancedTimes),
        oursFastMs: summarize(fastTimes),
        orderError: orderErrorFraction(centers, views[1], peerOrder),
      });
    }
  }
  const image = await runSortImageBench(options.guitarPath, [
    peerOrder(playcanvasSorter),
    peerOrder(gaussianSplats3dSorter),
    peerOrder(sparkPeerSorter),
  ]);
  const markdown = [
    `### Depth sort: time against order error (one core, ${options.runs} views, median (min–max))`,
    '',
    table(
      ['splats', 'mode', 'code', 'key bits', 'sort ms', 'Msplats/s', 'order error (pairs out of order)'],
      rows.map((r) => [
        r.splats.toLocaleString('en'),
        r.precision,
        r.implementation,
        r.keyBits,
        spread(r.ms, 2),
        fmt(r.splats / 1e3 / r.ms.median, 1),
        r.orderError.toExponential(2),
      ]),
    ),
    '',
    'Floors measured in the same run (no sort can beat one pass over the centres; a radix pass costs up to one random scatter):',
    '',
    table(
      ['splats', 'one streaming pass ms', 'one random scatter ms'],
      limits.map((l) => [l.splats.toLocaleString('en'), spread(l.streamMs, 2), spread(l.scatterMs, 2)]),
    ),
    '',
    'Order error is the fraction of all splat pairs drawn in the wrong order against an exact float64 depth sort. ' +
      'Each sort is one pass over the centres (depth, near-plane cull, key, histograms) plus LSD radix scatters: ' +
      "two 16-bit passes for precise's 32-bit keys, an 11-bit and a 10-bit one for balanced's 21-bit keys, one for fast's 16-bit keys.",
    ...(peerRows.length
      ? [
          '',
          '### Against the peers (same centres and views, alternating view by view; median (min–max))',
          '',
          table(
            [
              'splats',
              'peer',
              'peer ms',
              'peer order error',
              'ours fast ms (same loop)',
              'peer ÷ ours fast',
              'ours balanced ms',
              'peer ÷ ours balanced',
              'ours precise ms',
              'peer ÷ ours precise',
            ],
            peerRows.map((r) => [
              r.splats.toLocaleString('en'),
              r.peer,
              spread(r.ms, 2),
              r.orderError.toExponential(2),
              spread(r.oursFastMs, 2),
              fmt(r.ms.median / r.oursFastMs.median, 2),
              spread(r.oursBalancedMs, 2),
              fmt(r.ms.median / r.oursBalancedMs.median, 2),
              spread(r.oursPreciseMs, 2),
              fmt(r.ms.median / r.oursPreciseMs.median, 2),
            ]),
          ),
        ]
      : []),
    ...(image ? ['', image.markdown] : []),
  ].join('\n');
  return { markdown, json: { sort: rows, floors: limits, peers: peerRows, image: image?.json ?? null } };
}
