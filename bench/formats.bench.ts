// Every splat format the repo reads, ours against the peers' readers of the same file: bytes per splat on the wire,
// load time and peak load memory per splat, on a real capture and a generated SH3 scene.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { withMemoryProbe } from './lib/memory-probe.ts';
import { bytesPerSplat } from '../src/format/splat-layout.ts';
import {
  BENCH_FORMATS,
  decodeOursToFloats,
  FORMAT_PEERS,
  formatInfo,
  loadOurs,
  type BenchFormat,
  type FormatPeer,
} from './lib/format-peers.ts';
import type { FormatLoadMemory } from './lib/format-load-memory.ts';
import { prepareFormatSources, type FormatFile, type FormatSource } from './lib/format-sources.ts';
import { fmt, spread, summarize, table, type Sample } from './lib/stats.ts';

export interface FormatsBenchOptions {
  /** The repository root (the sources and the peers' packages are found from it). */
  readonly root: string;
  /** Splats in the generated SH3 scene. */
  readonly syntheticSplats: number;
  /** Timed runs per format after one warm-up. */
  readonly runs: number;
  /** Fresh processes per loader and file for the memory table. */
  readonly memoryRuns: number;
}

interface PeerTiming {
  peer: string;
  ms: Sample | null;
  /** Why there is no time: the peer does not read the format, or it failed. */
  note: string;
}

interface TimingRow {
  source: string;
  format: BenchFormat;
  formatLabel: string;
  splats: number;
  fileBytes: number;
  fileBytesPerSplat: number;
  /** What our packed scene uploads per splat (src/format/splat-layout.ts). */
  gpuBytesPerSplat: number;
  /** runLoadPipeline: 1 MiB chunks, detect, decode + pack, up axis, Morton reorder: the worker's whole load. */
  oursMs: Sample;
  /** The pipeline's own phase timings (medians): fetch + decode + pack, up-axis decision, Morton reorder. */
  oursPhasesMs: { decodePack: number; upAxis: number; reorder: number };
  /** readSplatSource into SplatCloudBuilder (activated float arrays), the same chunks. */
  oursFloatsMs: Sample;
  peers: PeerTiming[];
}

interface MemoryRow {
  source: string;
  format: BenchFormat;
  splats: number;
  fileBytes: number;
  loader: string;
  /** Median over `runs` fresh processes. */
  peakBytes: Sample;
}

function packageVersion(root: string, name: string): string {
  try {
    const file = join(root, 'node_modules', name, 'package.json');
    return (JSON.parse(readFileSync(file, 'utf8')) as { version: string }).version;
  } catch {
    return 'unknown';
  }
}

const peerName = (root: string, peer: FormatPeer) => `${peer.packageName} ${packageVersion(root, peer.packageName)}`;
const firstLine = (e: unknown) => (e instanceof Error ? e.message : String(e)).split('\n')[0];
const median = (values: number[]) => summarize(values).median;

interface Timed {
  readonly times: number[];
  note: string;
  load(): Promise<void>;
}

/**
 * Ours (the worker's pipeline, and the decode to floats) and each peer that reads the format, in the same loop over
 * the same bytes, each round in a rotated order, so machine drift and one loader's garbage hit all alike. Round 0 is
 * the warm-up.
 */
async function timeFormat(root: string, source: FormatSource, file: FormatFile, runs: number): Promise<TimingRow> {
  const bytes = new Uint8Array(readFileSync(file.path));
  const expect = (who: string, splats: number) => {
    if (splats !== source.splats) throw new Error(`${who} read ${splats} splats, not ${source.splats}`);
  };
  let gpuBytes = 0;
  const phases = { decodePack: [] as number[], upAxis: [] as number[], reorder: [] as number[] };
  let warm = true;
  const ours: Timed = {
    times: [],
    note: '',
    async load() {
      const { held, splats } = await loadOurs(bytes);
      expect('ours', splats);
      gpuBytes = bytesPerSplat(held.packed.kind, held.packed.shDegree);
      if (warm) return;
      phases.decodePack.push(held.timings.fetchParseAndPackMs);
      phases.upAxis.push(held.timings.upAxisMs);
      phases.reorder.push(held.timings.reorderMs);
    },
  };
  const floats: Timed = {
    times: [],
    note: '',
    load: async () => expect('ours', (await decodeOursToFloats(bytes)).splats),
  };
  const peers = FORMAT_PEERS.map((peer) => ({
    peer,
    times: [] as number[],
    note: peer.reads(file.format) ? '' : 'does not read it',
    load: async () => expect(peer.id, (await peer.load(bytes, file.format)).splats),
  }));
  const loaders: Timed[] = [ours, floats, ...peers];
  for (let r = 0; r < runs + 1; r++) {
    warm = r === 0;
    for (let k = 0; k < loaders.length; k++) {
      const l = loaders[(k + r) % loaders.length];
      if (l.note) continue;
      try {
        const t0 = performance.now();
        await l.load();
        const t1 = performance.now();
        if (!warm) l.times.push(t1 - t0);
      } catch (e) {
        // Ours must read every file; a peer that fails is reported in its column.
        if (l === ours || l === floats) {
          throw new Error(`formats bench: ${source.label} as ${file.format}: ${firstLine(e)}`);
        }
        l.note = `failed: ${firstLine(e)}`;
      }
    }
  }
  return {
    source: source.label,
    format: file.format,
    formatLabel: formatInfo(file.format).label,
    splats: source.splats,
    fileBytes: file.bytes,
    fileBytesPerSplat: file.bytes / source.splats,
    gpuBytesPerSplat: gpuBytes,
    oursMs: summarize(ours.times),
    oursPhasesMs: {
      decodePack: median(phases.decodePack),
      upAxis: median(phases.upAxis),
      reorder: median(phases.reorder),
    },
    oursFloatsMs: summarize(floats.times),
    peers: peers.map((p) => ({ peer: peerName(root, p.peer), ms: p.note ? null : summarize(p.times), note: p.note })),
  };
}

/**
 * Peak resident memory added by one load, each in a fresh Node process running bench/lib/format-load-memory.ts,
 * bundled by esbuild with the packages external: the bundle goes under node_modules/.cache so that they resolve
 * (splat-transform and our WebP decoder find their WebAssembly next to their own modules).
 */
async function loadMemory(
  root: string,
  sources: readonly FormatSource[],
  warm: FormatSource,
  runs: number,
): Promise<MemoryRow[]> {
  return withMemoryProbe(root, new URL('./lib/format-load-memory.ts', import.meta.url), (run) => {
    const rows: MemoryRow[] = [];
    for (const source of sources) {
      for (const file of source.files) {
        const warmFile = warm.files.find((f) => f.format === file.format)!;
        const loaders = ['ours', ...FORMAT_PEERS.filter((p) => p.reads(file.format)).map((p) => p.id)];
        for (const loader of loaders) {
          const samples: FormatLoadMemory[] = [];
          for (let r = 0; r < runs; r++) {
            samples.push(run<FormatLoadMemory>([loader, file.format, file.path, warmFile.path]));
          }
          const peer = FORMAT_PEERS.find((p) => p.id === loader);
          rows.push({
            source: source.label,
            format: file.format,
            splats: samples[0].splats,
            fileBytes: file.bytes,
            loader: peer ? peerName(root, peer) : 'ours',
            peakBytes: summarize(samples.map((s) => s.peakBytes)),
          });
        }
      }
    }
    return rows;
  });
}

const ratio = (peer: Sample | null, ours: Sample) => (peer ? fmt(peer.median / ours.median, 2) : '–');

export async function runFormatsBench(options: FormatsBenchOptions) {
  const { root, runs } = options;
  const prepared = prepareFormatSources({ root, syntheticSplats: options.syntheticSplats });
  for (const peer of FORMAT_PEERS) await peer.setUp?.();
  const timings: TimingRow[] = [];
  for (const source of prepared.sources) {
    for (const file of source.files) timings.push(await timeFormat(root, source, file, runs));
  }
  const memory = await loadMemory(root, prepared.sources, prepared.warm, options.memoryRuns);
  const [st, spark] = FORMAT_PEERS.map((p) => peerName(root, p));
  const writer = `@playcanvas/splat-transform ${packageVersion(root, '@playcanvas/splat-transform')}`;

  const timingTable = (source: FormatSource) =>
    table(
      [
        'format',
        'file MB',
        'file B/splat',
        'GPU B/splat',
        'ours load ms',
        'decode+pack / up axis / reorder ms',
        'ours ns/splat',
        'ours to floats ms',
        `${st} ms`,
        '÷ ours load',
        '÷ ours floats',
        `${spark} ms`,
        '÷ ours load',
        '÷ ours floats',
      ],
      timings
        .filter((t) => t.source === source.label)
        .map((t) => [
          t.formatLabel,
          fmt(t.fileBytes / 1e6, 2),
          fmt(t.fileBytesPerSplat, 1),
          t.gpuBytesPerSplat,
          spread(t.oursMs, 1),
          [t.oursPhasesMs.decodePack, t.oursPhasesMs.upAxis, t.oursPhasesMs.reorder].map((x) => fmt(x, 0)).join(' / '),
          fmt((t.oursMs.median * 1e6) / t.splats, 0),
          spread(t.oursFloatsMs, 1),
          ...t.peers.flatMap((p) => [
            p.ms ? spread(p.ms, 1) : p.note,
            ratio(p.ms, t.oursMs),
            ratio(p.ms, t.oursFloatsMs),
          ]),
        ]),
    );
  const memoryTable = (source: FormatSource) =>
    table(
      ['format', 'file B/splat', 'ours peak MB', 'ours B/splat', `${st} B/splat`, `${spark} B/splat`],
      source.files.map((file) => {
        const row = (loader: string) =>
          memory.find((m) => m.source === source.label && m.format === file.format && m.loader === loader);
        const perSplat = (m: MemoryRow | undefined) => (m ? fmt(m.peakBytes.median / m.splats, 0) : '–');
        const ours = row('ours');
        return [
          formatInfo(file.format).label,
          fmt(file.bytes / source.splats, 1),
          ours ? fmt(ours.peakBytes.median / 1e6, 1) : '–',
          perSplat(ours),
          perSplat(row(st)),
          perSplat(row(spark)),
        ];
      }),
    );
  const reused = prepared.sources.every((s) => s.reused);
  const markdown = [
    `Sources: ${prepared.sources.map((s) => `${s.label}, ${s.splats.toLocaleString('en-US')} splats`).join('; ')}. ` +
      `Every format written by ${writer} (\`-g cpu\`; SOG with \`-i 1\`) except \`.splat\` ` +
      `(bench/lib/format-sources.ts); files in ${prepared.sources.map((s) => s.dir).join(', ')}` +
      `${reused ? ' (reused from an earlier run)' : ''}.`,
    '',
    'Ours: `runLoadPipeline` on the file in 1 MiB chunks (detect, decode + pack, up axis, Morton reorder: the ' +
      "worker's whole load; its phases beside it), and `readSplatSource` into `SplatCloudBuilder` (to activated " +
      'float arrays). ' +
      `${FORMAT_PEERS.map((p) => `${p.packageName}: ${p.what}.`).join(' ')} ` +
      '"÷ ours" is the peer\'s time over ours in the same loop (> 1: ours is faster).',
    '',
    ...prepared.sources.flatMap((s) => [
      `### Load time: ${s.label} (${runs} runs after one warm-up, rotated order; median (min–max))`,
      '',
      timingTable(s),
      '',
    ]),
    `Memory: each load in a fresh process (bench/lib/format-load-memory.ts), median of ${options.memoryRuns}; peak ` +
      'is the resident high-water mark (VmHWM, reset just before the load) minus the resident memory then, with the ' +
      'file already in memory and a 4096-splat file of the same format loaded once before (one-time codec starts ' +
      "are not the file's).",
    '',
    ...prepared.sources.flatMap((s) => [`### Peak load memory: ${s.label}`, '', memoryTable(s), '']),
  ].join('\n');
  return {
    markdown,
    json: {
      sources: prepared.sources.map((s) => ({
        name: s.name,
        label: s.label,
        splats: s.splats,
        shDegree: s.shDegree,
        files: s.files.map((f) => ({ format: f.format, bytes: f.bytes })),
      })),
      writer: `${writer} (-g cpu; SOG -i 1); .splat by bench/lib/format-sources.ts`,
      peers: FORMAT_PEERS.map((p) => ({
        name: peerName(root, p),
        what: p.what,
        reads: BENCH_FORMATS.filter((f) => p.reads(f.id)).map((f) => f.id),
      })),
      timing: { runs, rows: timings },
      memory: {
        runs: options.memoryRuns,
        rows: memory.map((m) => ({ ...m, peakBytesPerSplat: m.peakBytes.median / m.splats })),
      },
    },
  };
}
