// The loader bench's per-format peak memory: every format of bench/lib/loader-memory-files.ts loaded through the
// loader worker's own code, each load in a fresh Node process (bench/lib/loader-peak-memory.ts, bundled by esbuild),
// against the goal of issue 18: a peak of at most 1.5 × the packed scene plus the file's own bytes.
import { join } from 'node:path';
import { withMemoryProbe } from './memory-probe.ts';
import type { LoaderPeakMemory } from './loader-peak-memory.ts';
import { MEMORY_FORMATS, prepareMemorySources, type MemoryFormat } from './loader-memory-files.ts';
import { fmt, summarize, table } from './stats.ts';

export interface FormatMemoryRow {
  readonly scene: string;
  readonly format: MemoryFormat | 'ply-sh3';
  readonly label: string;
  readonly splats: number;
  readonly shDegree: number;
  readonly fileBytes: number;
  readonly packedBytes: number;
  /** Medians over the runs, bytes. */
  readonly livePeakBytes: number;
  readonly collectedPeakBytes: number;
  readonly residentPeakBytes: number;
  readonly retainedBytes: number;
  /** 1.5 × packed + file. */
  readonly goalBytes: number;
  readonly runs: number;
}

/** An extra scene beside the guitar's formats (the bench's generated SH3 PLY), with its warm-up file. */
export interface ExtraMemoryFile {
  readonly scene: string;
  readonly label: string;
  readonly path: string;
  readonly warmPath: string;
}

export async function measureFormatMemory(
  root: string,
  guitarPath: string,
  runs: number,
  extra: readonly ExtraMemoryFile[] = [],
): Promise<FormatMemoryRow[]> {
  const { guitar, warm } = await prepareMemorySources(root, guitarPath);
  return withMemoryProbe(root, new URL('./loader-peak-memory.ts', import.meta.url), (run) => {
    const jobs = [
      ...MEMORY_FORMATS.map((f) => ({
        scene: guitar.label,
        format: f.id as FormatMemoryRow['format'],
        label: f.label,
        path: join(guitar.dir, f.file),
        warmPath: join(warm.dir, f.file),
        siblings: f.siblings,
      })),
      ...extra.map((e) => ({ ...e, format: 'ply-sh3' as const, siblings: false })),
    ];
    const rows: FormatMemoryRow[] = [];
    for (const job of jobs) {
      const samples = { live: [] as LoaderPeakMemory[], 'as-collected': [] as LoaderPeakMemory[] };
      for (let r = 0; r < runs; r++) {
        for (const mode of ['live', 'as-collected'] as const) {
          const args = [mode, job.path, job.warmPath, ...(job.siblings ? ['--siblings'] : [])];
          samples[mode].push(run<LoaderPeakMemory>(args));
        }
      }
      const first = samples.live[0];
      const median = (xs: number[]) => summarize(xs).median;
      const all = [...samples.live, ...samples['as-collected']];
      rows.push({
        scene: job.scene,
        format: job.format,
        label: job.label,
        splats: first.splats,
        shDegree: first.shDegree,
        fileBytes: first.fileBytes,
        packedBytes: first.packedBytes,
        livePeakBytes: median(samples.live.map((s) => s.trackedPeakBytes)),
        collectedPeakBytes: median(samples['as-collected'].map((s) => s.trackedPeakBytes)),
        residentPeakBytes: median(all.map((s) => s.residentPeakBytes)),
        retainedBytes: median(all.map((s) => s.retainedBytes)),
        goalBytes: 1.5 * first.packedBytes + first.fileBytes,
        runs,
      });
    }
    return rows;
  });
}

/** The table bench/README.md and docs/RELIABILITY.md carry. */
export function formatMemoryTable(rows: readonly FormatMemoryRow[]): string {
  const per = (bytes: number, r: FormatMemoryRow) => fmt(bytes / r.splats, 0);
  return table(
    [
      'scene',
      'format',
      'splats',
      'file B/splat',
      'packed B/splat',
      'goal B/splat',
      'live peak B/splat',
      'live ÷ goal',
      'as collected B/splat',
      'resident B/splat',
      'kept B/splat',
    ],
    rows.map((r) => [
      r.scene,
      r.label,
      r.splats,
      per(r.fileBytes, r),
      per(r.packedBytes, r),
      per(r.goalBytes, r),
      per(r.livePeakBytes, r),
      fmt(r.livePeakBytes / r.goalBytes, 2),
      per(r.collectedPeakBytes, r),
      per(r.residentPeakBytes, r),
      per(r.retainedBytes, r),
    ]),
  );
}
