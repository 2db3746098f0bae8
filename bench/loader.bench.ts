// Parse + pack throughput of the PLY path, GPU bytes per splat, and the error the packing introduces.
import { readFileSync, existsSync } from 'node:fs';
import { parseChunked } from './lib/parse-chunked.ts';
import { packSplats, quaternionNormal, unpackSplat } from '../src/loader/splat-packing.ts';
import { mortonReorder } from '../src/loader/morton-reorder.ts';
import { guessUpAxis } from '../src/loader/up-axis.ts';
import { streamingPackSink } from '../src/loader/streaming-pack.ts';
import { bytesPerSplat } from '../src/format/splat-layout.ts';
import { baseColorBound } from '../src/loader/base-color-bound.ts';
import type { SplatKind } from '../src/format/splat-kind.ts';
import type { SplatCloud } from '../src/loader/splat-cloud.ts';
import { syntheticPly } from './lib/synthetic-ply.ts';
import { fmt, spread, summarize, table, timeRuns, type Sample } from './lib/stats.ts';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { PEER_LOADERS, type PeerLoader } from './lib/peer-loaders.ts';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { build } from 'esbuild';
import type { LoadMemory } from './lib/load-memory.ts';
import { formatMemoryTable, measureFormatMemory } from './lib/loader-format-memory.ts';

export interface LoaderBenchOptions {
  readonly splats: number;
  readonly runs: number;
  readonly guitarPath: string;
}

interface ThroughputRow {
  scene: string;
  kind: SplatKind;
  splats: number;
  fileBytes: number;
  parseMs: Sample;
  /** The worker's up-axis guess on the parsed splats (part of every load, outside parse + pack). */
  upAxisMs: Sample;
  packMs: Sample;
  /** Parse and pack in one pass, as the loader worker runs them (StreamingPackSink), same chunks. */
  streamedMs: Sample;
  reorderMs: Sample;
  /** Ref-Gaussian only: the worker's base-colour bound for the G-buffer choice (src/loader/base-color-bound.ts). */
  baseBoundMs: Sample | null;
  totalMs: Sample;
  parsePackMBps: number;
  /** One copy of the file's bytes (read + write), the same run: the memory-bandwidth floor no parser can beat. */
  copyMBps: number;
  parsePackSplatsPerS: number;
  gpuBytesPerSplat: number;
  fileBytesPerSplat: number;
}

function measure(scene: string, bytes: Uint8Array, runs: number): ThroughputRow {
  const parse: number[] = [],
    upAxis: number[] = [],
    pack: number[] = [],
    streamed: number[] = [],
    reorder: number[] = [],
    total: number[] = [],
    bound: number[] = [];
  let cloud: SplatCloud | null = null;
  let gpuBytes = 0;
  for (let r = 0; r < runs + 1; r++) {
    const t0 = performance.now();
    cloud = parseChunked(bytes);
    const tParsed = performance.now();
    guessUpAxis(cloud);
    const t1 = performance.now();
    const packed = packSplats(cloud);
    const t2 = performance.now();
    const reordered = mortonReorder(packed);
    const t3 = performance.now();
    gpuBytes = bytesPerSplat(reordered.kind, reordered.shDegree);
    const t4 = performance.now();
    parseChunked(bytes, streamingPackSink());
    const t5 = performance.now();
    if (reordered.kind === 'ref-gaussian') baseColorBound(reordered);
    const t6 = performance.now();
    if (r === 0) continue; // warm-up
    bound.push(t6 - t5);
    parse.push(tParsed - t0);
    upAxis.push(t1 - tParsed);
    pack.push(t2 - t1);
    reorder.push(t3 - t2);
    total.push(t3 - t0);
    streamed.push(t5 - t4);
  }
  const c = cloud!;
  const parsePack = summarize(parse.map((p, i) => p + pack[i]));
  const copy = timeRuns(() => void bytes.slice(), runs);
  return {
    scene,
    kind: c.kind,
    splats: c.count,
    fileBytes: bytes.length,
    parseMs: summarize(parse),
    upAxisMs: summarize(upAxis),
    packMs: summarize(pack),
    streamedMs: summarize(streamed),
    reorderMs: summarize(reorder),
    baseBoundMs: c.kind === 'ref-gaussian' ? summarize(bound) : null,
    totalMs: summarize(total),
    parsePackMBps: bytes.length / 1e6 / (parsePack.median / 1000),
    copyMBps: bytes.length / 1e6 / (copy.median / 1000),
    parsePackSplatsPerS: c.count / (parsePack.median / 1000),
    gpuBytesPerSplat: gpuBytes,
    fileBytesPerSplat: bytes.length / c.count,
  };
}

interface PackingErrorRow {
  attribute: string;
  encoding: string;
  maxError: number;
  rmsError: number;
  unit: string;
}

/** Attribute error of the packed layout against the float32 values, over a real or synthetic scene. */
function packingErrors(cloud: SplatCloud): PackingErrorRow[] {
  const packed = packSplats(cloud);
  const acc = new Map<string, { max: number; sum2: number; n: number }>();
  const add = (k: string, e: number) => {
    const a = acc.get(k) ?? { max: 0, sum2: 0, n: 0 };
    a.max = Math.max(a.max, e);
    a.sum2 += e * e;
    a.n++;
    acc.set(k, a);
  };
  const ext = Math.max(...packed.quantization.extent);
  const s = cloud.scaleComponents;
  for (let i = 0; i < cloud.count; i++) {
    const d = unpackSplat(packed, i);
    let pe = 0;
    for (let a = 0; a < 3; a++) pe = Math.max(pe, Math.abs(d.position[a] - cloud.positions[i * 3 + a]) / ext);
    add('position', pe);
    const q = cloud.rotations.subarray(i * 4, i * 4 + 4);
    const n0 = quaternionNormal(q[0], q[1], q[2], q[3]);
    const n1 = quaternionNormal(...d.rotation);
    add('normal', (Math.acos(Math.min(1, Math.abs(n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2]))) * 180) / Math.PI);
    for (let k = 0; k < s; k++) add('scale', Math.abs(d.scale[k] / cloud.scales[i * s + k] - 1));
    for (let c = 0; c < 3; c++) add('colour', Math.abs(d.color[c] - cloud.colors[i * 3 + c]));
    add('opacity', Math.abs(d.opacity - cloud.opacities[i]));
    if (cloud.material && d.material) {
      add('reflectance', Math.abs(d.material.reflectance - cloud.material.reflectance[i]));
      add('roughness', Math.abs(d.material.roughness - cloud.material.roughness[i]));
      for (let c = 0; c < 3; c++) add('albedo', Math.abs(d.material.albedo[c] - cloud.material.albedo[i * 3 + c]));
    }
    if (cloud.shRest) {
      const per = cloud.shRest.length / cloud.count;
      for (let j = 0; j < d.shRest.length; j++) add('SH rest', Math.abs(d.shRest[j] - cloud.shRest[i * per + j]));
    }
  }
  const encodings: Record<string, [string, string]> = {
    position: ['21/21/22-bit fixed point in the bounds', 'fraction of the largest extent'],
    normal: ['smallest-three quaternion, 3×10 bit', 'degrees'],
    scale: ['f16 (linear σ)', 'relative'],
    colour: ['f16', 'absolute'],
    opacity: ['unorm16', 'absolute'],
    reflectance: ['unorm16', 'absolute'],
    roughness: ['unorm16', 'absolute'],
    albedo: ['unorm8', 'absolute'],
    'SH rest': ['f16', 'absolute'],
  };
  return [...acc.entries()].map(([k, a]) => ({
    attribute: k,
    encoding: encodings[k][0],
    maxError: a.max,
    rmsError: Math.sqrt(a.sum2 / a.n),
    unit: encodings[k][1],
  }));
}

interface PeerRow {
  scene: string;
  peer: string;
  splats: number;
  fileBytes: number;
  oursMs: Sample;
  peerMs: Sample | null;
  peerNote: string;
}

/** The peer's version, from its package.json (found above its resolved entry: its exports hide package.json). */
function peerVersion(name: string): string {
  try {
    let dir = dirname(createRequire(import.meta.url).resolve(name));
    for (let i = 0; i < 6; i++, dir = dirname(dir)) {
      const file = join(dir, 'package.json');
      if (existsSync(file)) {
        const pkg = JSON.parse(readFileSync(file, 'utf8')) as { name?: string; version?: string };
        if (pkg.name === name && pkg.version) return pkg.version;
      }
    }
  } catch {
    // not installed
  }
  return 'unknown';
}

/**
 * Our parse (header, decoding, activation into float arrays) against one peer's loader (bench/lib/peer-loaders.ts),
 * alternating the two in the same loop so machine drift hits both alike.
 */
async function peerParse(scene: string, bytes: Uint8Array, runs: number, peer: PeerLoader): Promise<PeerRow> {
  const ours: number[] = [],
    theirs: number[] = [];
  let splats = 0,
    note = '';
  try {
    await peer.setUp?.();
  } catch (e) {
    note = `failed to start: ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`;
  }
  for (let r = 0; r < runs + 1; r++) {
    const t0 = performance.now();
    splats = parseChunked(bytes).count;
    const t1 = performance.now();
    let t2 = t1,
      t3 = t1;
    if (!note) {
      try {
        t2 = performance.now();
        const loaded = await peer.load(bytes);
        t3 = performance.now();
        if (loaded.splats !== splats) note = `read ${loaded.splats} splats, not ${splats}`;
      } catch (e) {
        note = `failed: ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`;
      }
    }
    if (r === 0) continue;
    ours.push(t1 - t0);
    if (!note) theirs.push(t3 - t2);
  }
  return {
    scene,
    peer: peerName(peer),
    splats,
    fileBytes: bytes.length,
    oursMs: summarize(ours),
    peerMs: note ? null : summarize(theirs),
    peerNote: note,
  };
}

const peerName = (peer: PeerLoader) => `${peer.packageName} ${peerVersion(peer.packageName)}`;

interface MemoryRow {
  scene: string;
  splats: number;
  fileBytes: number;
  loader: string;
  /** Median over the runs (fresh process each). */
  peakBytes: number;
  runs: number;
}

/**
 * Peak resident memory added by one load, ours (parse + pack + Morton reorder, the worker's path) and the peer's
 * reader, each in a fresh Node process running bench/lib/load-memory.ts bundled by esbuild (no module compilation
 * before the load to inflate the peak). Median of `runs` processes per loader.
 */
async function loadMemory(
  files: { scene: string; path: string; fileBytes: number }[],
  runs: number,
): Promise<MemoryRow[]> {
  const dir = mkdtempSync(join(tmpdir(), 'relight-load-memory-'));
  try {
    const script = join(dir, 'load-memory.mjs');
    await build({
      entryPoints: [fileURLToPath(new URL('./lib/load-memory.ts', import.meta.url))],
      bundle: true,
      platform: 'node',
      format: 'esm',
      outfile: script,
      logLevel: 'warning',
    });
    const rows: MemoryRow[] = [];
    for (const f of files) {
      for (const loader of ['ours', ...PEER_LOADERS.map((p) => p.id)]) {
        const samples: LoadMemory[] = [];
        for (let r = 0; r < runs; r++)
          samples.push(
            JSON.parse(
              execFileSync(process.execPath, ['--expose-gc', script, loader, f.path], { encoding: 'utf8' }),
            ) as LoadMemory,
          );
        rows.push({
          scene: f.scene,
          splats: samples[0].splats,
          fileBytes: f.fileBytes,
          loader,
          peakBytes: summarize(samples.map((x) => x.peakBytes)).median,
          runs,
        });
      }
    }
    return rows;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

export async function runLoaderBench(options: LoaderBenchOptions) {
  const rows: ThroughputRow[] = [];
  const peers: PeerRow[] = [];
  const kinds: SplatKind[] = ['ref-gaussian', '3dgs', '2dgs'];
  let refCloud: SplatCloud | null = null;
  const memoryFiles: { scene: string; path: string; fileBytes: number }[] = [];
  let memoryFile: string | null = null;
  for (const kind of kinds) {
    let bytes: Uint8Array | null = syntheticPly(kind, options.splats, 7);
    rows.push(measure(`synthetic ${kind} (SH3)`, bytes, options.runs));
    if (kind === '3dgs') {
      for (const peer of PEER_LOADERS) peers.push(await peerParse(`synthetic 3dgs (SH3)`, bytes, options.runs, peer));
      memoryFile = join(mkdtempSync(join(tmpdir(), 'relight-bench-')), 'synthetic-3dgs.ply');
      writeFileSync(memoryFile, bytes);
      memoryFiles.push({ scene: 'synthetic 3dgs (SH3)', path: memoryFile, fileBytes: bytes.length });
    }
    if (kind === 'ref-gaussian') refCloud = parseChunked(bytes);
    bytes = null;
  }
  let guitarErrors: PackingErrorRow[] = [];
  if (existsSync(options.guitarPath)) {
    const guitar = new Uint8Array(readFileSync(options.guitarPath));
    rows.push(measure('guitar.ply (real 3DGS)', guitar, Math.max(options.runs, 5)));
    for (const peer of PEER_LOADERS)
      peers.push(await peerParse('guitar.ply (real 3DGS)', guitar, Math.max(options.runs, 5), peer));
    guitarErrors = packingErrors(parseChunked(guitar));
    memoryFiles.push({ scene: 'guitar.ply (real 3DGS)', path: options.guitarPath, fileBytes: guitar.length });
  }
  let memory: MemoryRow[];
  try {
    memory = await loadMemory(memoryFiles, 3);
  } finally {
    if (memoryFile) rmSync(dirname(memoryFile), { recursive: true, force: true });
  }
  const loaderName = (id: string) => (id === 'ours' ? 'ours' : peerName(PEER_LOADERS.find((p) => p.id === id)!));
  const refErrors = packingErrors(refCloud!);

  const markdown = [
    `### Parse + pack throughput (${options.runs} runs after one warm-up; median (min–max))`,
    '',
    table(
      [
        'scene',
        'splats',
        'file MB',
        'parse ms',
        'up-axis guess ms',
        'pack ms',
        'parse+pack streamed ms',
        'Morton reorder ms',
        'base bound ms',
        'parse+pack MB/s',
        'copy floor MB/s',
        'parse+pack Msplats/s',
        'file B/splat',
        'GPU B/splat',
      ],
      rows.map((r) => [
        r.scene,
        r.splats,
        fmt(r.fileBytes / 1e6, 1),
        spread(r.parseMs, 1),
        spread(r.upAxisMs, 1),
        spread(r.packMs, 1),
        spread(r.streamedMs, 1),
        spread(r.reorderMs, 1),
        r.baseBoundMs ? spread(r.baseBoundMs, 1) : '—',
        fmt(r.parsePackMBps, 0),
        fmt(r.copyMBps, 0),
        fmt(r.parsePackSplatsPerS / 1e6, 2),
        fmt(r.fileBytesPerSplat, 0),
        r.gpuBytesPerSplat,
      ]),
    ),
    '',
    `GPU bytes/splat without higher SH: ref-gaussian ${bytesPerSplat('ref-gaussian', 0)}, 3dgs ${bytesPerSplat('3dgs', 0)}, 2dgs ${bytesPerSplat('2dgs', 0)}; each SH degree-3 splat adds ${bytesPerSplat('3dgs', 3) - bytesPerSplat('3dgs', 0)}.`,
    '',
    "### Parse against the peers' loaders (same run, alternating with ours; median (min–max))",
    '',
    `Ours: header + decoding + activation into float arrays. ${PEER_LOADERS.map((p) => `${p.packageName}: ${p.what}.`).join(' ')}`,
    '',
    table(
      ['scene', 'splats', 'peer', 'ours ms', 'ours MB/s', 'peer ms', 'peer MB/s', 'peer time ÷ ours'],
      peers.map((p) => [
        p.scene,
        p.splats,
        p.peer,
        spread(p.oursMs, 1),
        fmt(p.fileBytes / 1e6 / (p.oursMs.median / 1000), 0),
        p.peerMs ? spread(p.peerMs, 1) : p.peerNote,
        p.peerMs ? fmt(p.fileBytes / 1e6 / (p.peerMs.median / 1000), 0) : '–',
        p.peerMs ? fmt(p.peerMs.median / p.oursMs.median, 2) : '–',
      ]),
    ),
    '',
    `### Memory during load, ours against the peers (fresh process per load, median of ${memory[0]?.runs ?? 0})`,
    '',
    "Peak: the process's resident high-water mark (VmHWM) minus its resident memory just before the load (the file already in memory): " +
      'JS heap, ArrayBuffers and everything else the load touched.',
    '',
    table(
      ['scene', 'file MB', 'loader', 'peak MB', 'peak B/splat'],
      memory.map((m) => [
        m.scene,
        fmt(m.fileBytes / 1e6, 1),
        loaderName(m.loader),
        fmt(m.peakBytes / 1e6, 1),
        fmt(m.peakBytes / m.splats, 0),
      ]),
    ),
    '',
    '### Packing error against float32 (synthetic Ref-Gaussian scene)',
    '',
    table(
      ['attribute', 'encoding', 'max error', 'RMS error', 'unit'],
      refErrors.map((e) => [e.attribute, e.encoding, e.maxError.toExponential(2), e.rmsError.toExponential(2), e.unit]),
    ),
    ...(guitarErrors.length
      ? [
          '',
          '### Packing error on guitar.ply',
          '',
          table(
            ['attribute', 'encoding', 'max error', 'RMS error', 'unit'],
            guitarErrors.map((e) => [
              e.attribute,
              e.encoding,
              e.maxError.toExponential(2),
              e.rmsError.toExponential(2),
              e.unit,
            ]),
          ),
        ]
      : []),
  ].join('\n');
  return {
    markdown,
    json: {
      throughput: rows,
      peers: { parse: { rows: peers }, memory: { rows: memory.map((m) => ({ ...m, loader: loaderName(m.loader) })) } },
      packingError: { syntheticRefGaussian: refErrors, guitar: guitarErrors },
    },
  };
}

export interface LoaderMemoryBenchOptions {
  readonly root: string;
  readonly guitarPath: string;
  /** Splats of the generated SH3 3DGS PLY measured beside the guitar's formats. */
  readonly sh3Splats: number;
  /** Fresh processes per file and measure. */
  readonly runs: number;
}

/**
 * Peak memory per splat of the loader worker's load for every format (bench/lib/loader-format-memory.ts), against
 * issue 18's goal: 1.5 × the packed scene plus the file's own bytes.
 */
export async function runLoaderMemoryBench(options: LoaderMemoryBenchOptions) {
  const dir = mkdtempSync(join(tmpdir(), 'relight-loader-memory-sh3-'));
  try {
    const path = join(dir, 'sh3.ply'),
      warmPath = join(dir, 'sh3-warm.ply');
    writeFileSync(path, syntheticPly('3dgs', options.sh3Splats, 7));
    writeFileSync(warmPath, syntheticPly('3dgs', 4096, 8));
    const rows = await measureFormatMemory(options.root, options.guitarPath, options.runs, [
      { scene: `synthetic 3DGS (SH3)`, label: 'PLY (binary)', path, warmPath },
    ]);
    const markdown = [
      `### Peak memory per splat of a load, every format (fresh process per load, median of ${options.runs})`,
      '',
      "The loader worker's own code in one Node process (LoaderWorkerCore, fetch answered from memory in 64 KiB " +
        'chunks). *Live*: heap + external (ArrayBuffers, WebAssembly memory) above the baseline, collected before ' +
        'each sample at every allocation ≥ 64 KiB and every millisecond. *As collected*: the same samples without ' +
        'forcing collections. *Resident*: VmHWM above the resident memory at the baseline. *Packed*: the records and ' +
        'SH sent for the GPU plus the float centres kept for sorting; *goal*: 1.5 × packed + the file.',
      '',
      formatMemoryTable(rows),
    ].join('\n');
    return { markdown, json: { rows } };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
