// The studio lookup's error at every roughness, per candidate schedule, on every bundled map
// (src/ibl/verification/lookup-sweep.ts), with each schedule's build time: the error-against-time table of
// bench/README.md ("lookup").
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createSafariLikeDevice, describeGpu } from '../src/node/dawn-node.ts';
import { decodeRgbe } from '../src/ibl/rgbe/rgbe-decoder.ts';
import {
  formatLookupSweep,
  LOOKUP_SCHEDULE_CANDIDATES,
  lookupSweep,
  type LookupSweep,
} from '../src/ibl/verification/lookup-sweep.ts';

export interface LookupBenchOptions {
  readonly root: string;
  /** Bundled maps (public/hdri/<name>.hdr); default every one. */
  readonly maps?: readonly string[];
  readonly steps: number;
  readonly directions: number;
  readonly repeats: number;
}

export async function runLookupBench(
  options: LookupBenchOptions,
): Promise<{ markdown: string; json: { adapter: string; sweeps: Record<string, LookupSweep> } }> {
  // BENCH_LOOKUP_MAPS (comma-separated), _STEPS, _DIRECTIONS, _REPEATS override the options: the GPU machine's time is
  // short, so its run splits into a timing pass (few roughness values, every repeat) and error passes (one per map).
  const env = process.env;
  options = {
    ...options,
    ...(env.BENCH_LOOKUP_MAPS ? { maps: env.BENCH_LOOKUP_MAPS.split(',') } : {}),
    ...(env.BENCH_LOOKUP_STEPS ? { steps: Number(env.BENCH_LOOKUP_STEPS) } : {}),
    ...(env.BENCH_LOOKUP_DIRECTIONS ? { directions: Number(env.BENCH_LOOKUP_DIRECTIONS) } : {}),
    ...(env.BENCH_LOOKUP_REPEATS ? { repeats: Number(env.BENCH_LOOKUP_REPEATS) } : {}),
  };
  const maps =
    options.maps ??
    readdirSync(join(options.root, 'public/hdri'))
      .filter((f) => f.endsWith('.hdr'))
      .map((f) => f.slice(0, -4))
      .sort();
  // BENCH_LOOKUP_ONLY: schedule names separated by '|' (the GPU machine's time is short: measure only those).
  const only = process.env.BENCH_LOOKUP_ONLY?.split('|');
  const candidates = only
    ? LOOKUP_SCHEDULE_CANDIDATES.filter((c) => only.includes(c.name))
    : LOOKUP_SCHEDULE_CANDIDATES;
  const { device } = await createSafariLikeDevice('bench lookup', { timestamps: true });
  const adapter = await describeGpu();
  const sweeps: Record<string, LookupSweep> = {};
  const parts: string[] = [];
  try {
    for (const name of maps) {
      const image = decodeRgbe(new Uint8Array(readFileSync(join(options.root, 'public/hdri', `${name}.hdr`))));
      const sweep = await lookupSweep(device, image, {
        steps: options.steps,
        directions: options.directions,
        repeats: options.repeats,
        candidates,
        log: (line) => process.stderr.write(`${name}: ${line}\n`),
      });
      sweeps[name] = sweep;
      parts.push(`### ${name}.hdr (${image.width}×${image.height})\n\n${formatLookupSweep(sweep)}`);
    }
  } finally {
    device.destroy();
  }
  // Per schedule: the worst roughness over every map, and the median build time over the maps.
  const median = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor((xs.length - 1) / 2)];
  const summary = [
    `Adapter ${adapter}; ${options.steps} roughness values × ${options.directions} directions per map, ${maps.length} maps.`,
    '',
    '| schedule | build wall ms (median of maps) | build GPU ms | worst rel. RMSE over every map and roughness | map, roughness |',
    '|---|---:|---:|---:|---|',
    ...candidates.map((c, i) => {
      const per = maps.map((m) => sweeps[m].candidates[i]);
      const worst = per.reduce((a, b) => (b.worst > a.worst ? b : a));
      const where = maps[per.indexOf(worst)];
      return `| ${c.name} | ${median(per.map((p) => p.wallMs)).toFixed(1)} | ${median(per.map((p) => p.gpuMs)).toFixed(2)} | ${(100 * worst.worst).toFixed(2)} % | ${where}, ${worst.worstAt.toFixed(3)} |`;
    }),
  ];
  return { markdown: [summary.join('\n'), ...parts].join('\n\n'), json: { adapter, sweeps } };
}
