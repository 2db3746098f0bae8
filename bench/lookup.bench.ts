// The studio lookup's error at every roughness, per candidate schedule, on every bundled map
// (src/ibl/verification/lookup-sweep.ts), with each schedule's build time: the error-against-time table of
// bench/README.md ("lookup").
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createSafariLikeDevice, describeGpu } from '../src/node/dawn-node.ts';
import { decodeRgbe } from '../src/ibl/rgbe/rgbe-decoder.ts';
import { buildStudioEnvironment } from '../src/ibl/studio-env.ts';
import { timeStudioShade, type ShadeTiming } from './lookup-shade.ts';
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
  /** The studio shading pass's frame for the draw-time rows (lookup-shade.ts); null: no draw times. */
  readonly shadeSize?: readonly [number, number] | null;
}

/** Roughness values of the draw-time rows: the mirror, inside the mirror-tail range, and between filtered levels. */
const SHADE_ROUGHNESS = [0, 0.05, 0.1, 0.3] as const;

export async function runLookupBench(options: LookupBenchOptions): Promise<{
  markdown: string;
  json: { adapter: string; sweeps: Record<string, LookupSweep>; shade: Record<string, ShadeTiming[]> };
}> {
  // BENCH_LOOKUP_MAPS (comma-separated), _STEPS, _DIRECTIONS, _REPEATS override the options: the GPU machine's time is
  // short, so its run splits into a timing pass (few roughness values, every repeat) and error passes (one per map).
  const env = process.env;
  options = {
    ...options,
    ...(env.BENCH_LOOKUP_MAPS ? { maps: env.BENCH_LOOKUP_MAPS.split(',') } : {}),
    ...(env.BENCH_LOOKUP_STEPS ? { steps: Number(env.BENCH_LOOKUP_STEPS) } : {}),
    ...(env.BENCH_LOOKUP_DIRECTIONS ? { directions: Number(env.BENCH_LOOKUP_DIRECTIONS) } : {}),
    ...(env.BENCH_LOOKUP_REPEATS ? { repeats: Number(env.BENCH_LOOKUP_REPEATS) } : {}),
    // BENCH_LOOKUP_SHADE: "WxH" for the draw-time rows, or "none".
    ...(env.BENCH_LOOKUP_SHADE
      ? {
          shadeSize:
            env.BENCH_LOOKUP_SHADE === 'none'
              ? null
              : (env.BENCH_LOOKUP_SHADE.split('x').map(Number) as [number, number]),
        }
      : {}),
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
  const shade: Record<string, ShadeTiming[]> = {};
  const parts: string[] = [];
  try {
    // Draw times on the first map, each schedule's environment built once (BENCH_LOOKUP_MAPS=<map> picks it).
    const size = options.shadeSize;
    if (size && maps.length > 0) {
      const image = decodeRgbe(new Uint8Array(readFileSync(join(options.root, 'public/hdri', `${maps[0]}.hdr`))));
      for (const c of candidates) {
        const built = buildStudioEnvironment(device, image, c.options);
        try {
          shade[c.name] = await timeStudioShade(device, built, SHADE_ROUGHNESS, size[0], size[1], options.repeats);
        } finally {
          built.destroy();
        }
      }
    }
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
  const shadeRows = Object.keys(shade).length
    ? [
        `Studio shading pass at ${options.shadeSize![0]}×${options.shadeSize![1]}, every pixel covered, ${maps[0]}.hdr (GPU ms, median of ${options.repeats}):`,
        '',
        `| schedule | ${SHADE_ROUGHNESS.map((r) => `r = ${r}`).join(' | ')} |`,
        `|---|${SHADE_ROUGHNESS.map(() => '---:').join('|')}|`,
        ...Object.entries(shade).map(([name, t]) => `| ${name} | ${t.map((x) => x.ms.toFixed(3)).join(' | ')} |`),
      ].join('\n')
    : '';
  return {
    markdown: [summary.join('\n'), ...(shadeRows ? [shadeRows] : []), ...parts].join('\n\n'),
    json: { adapter, sweeps, shade },
  };
}
