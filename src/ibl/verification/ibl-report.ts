import type { HdrImage } from '../rgbe/rgbe-image.ts';
import type { Vec3 } from '../cube-faces.ts';
import { cubeProbes, type CubeProbe } from './cube-probes.ts';
import { prefilteredRadiance } from './prefilter-reference.ts';
import {
  downsampleCube,
  equirectToLogitCube,
  ggxFilterTexel,
  sigmoid,
  splitSumDfg,
  type CpuCube,
} from './cpu-reference.ts';
import { planStudioEnvironment, STUDIO_ENV_FAST_OPTIONS, type StudioEnvironmentOptions } from '../studio-env.ts';
import { STUDIO_ENV_LEVEL_COUNT, studioEnvLevels, type StudioEnvMethod } from '../studio-env-levels.ts';
import { prepareStudioSource } from '../studio-env-source.ts';
import { buildReferenceEnvironmentFromImage } from '../reference-env.ts';
import { BRDF_LUT_SIZE, createBrdfLut } from '../brdf-lut.ts';
import { readHalfTextureLevel } from '../../gpu/read-half-texture.ts';
import { timeStages, type TimingMethod } from '../../gpu/stage-timer.ts';
import { formatLookupSweep, lookupSweep, type LookupCandidate, type LookupSweep } from './lookup-sweep.ts';

/** How much of the report to run (iblReport). */
export interface IblReportOptions {
  /** Probe texels per level (default 64; the cube corners and face centres first). */
  readonly probes?: number;
  /** GGX sample counts for the filtered-importance-sampling rows (default 64 … 4096). */
  readonly sampleCounts?: readonly number[];
  /** Full-sum rows only where the level's texel reads (6·size² × source texels) ≤ this (default 1e9: 64² and below). */
  readonly maxSumReads?: number;
  /** Timed repeats per configuration (median). */
  readonly repeats?: number;
  readonly baseSize?: number;
  /** Progress lines (stderr in the CLI). */
  readonly log?: (line: string) => void;
  /** Roughness values of the lookup sweep, evenly over [0, 1] (default 64). */
  readonly lookupSteps?: number;
  /** Directions per roughness in the lookup sweep (default: `probes`). */
  readonly lookupDirections?: number;
  /** Schedules the lookup sweep scores (default: the defaults and the fast preset). */
  readonly lookupCandidates?: readonly LookupCandidate[];
}

export interface StudioRow {
  readonly level: number;
  readonly size: number;
  readonly roughness: number;
  readonly method: StudioEnvMethod;
  /** GGX samples per texel, or source texels summed per texel for 'integrate'. */
  readonly samples: number;
  readonly relRmse: number;
  readonly gpuMs: number;
}

export interface ReferenceRow {
  readonly level: number;
  readonly size: number;
  readonly roughness: number;
  readonly relRmse: number;
}

export interface LutBand {
  readonly nov: readonly [number, number];
  readonly maxAbsError: number;
}

export interface ProfileBuild {
  readonly profile: 'studio' | 'reference' | 'brdf-lut';
  /** Decoded image (or nothing, for the LUT) to GPU done, median. */
  readonly wallMs: number;
  /** Sum of its stages' GPU times (studio); the LUT and reference builds are one submission each: = wall. */
  readonly gpuMs: number;
  /** Worst level's relative RMSE (studio and reference) or the LUT's largest absolute error. */
  readonly worstError: number;
}

export interface IblReport {
  readonly width: number;
  readonly height: number;
  readonly maxRadiance: number;
  readonly scale: number;
  readonly timing: TimingMethod;
  readonly probes: number;
  readonly studio: readonly StudioRow[];
  /** The default studio schedule, level by level, as built. */
  readonly studioDefault: readonly StudioRow[];
  /** The same schedule with the bright-pixel split off (`lights: 0`): what the split buys, at the same sample counts. */
  readonly studioDefaultNoLights: readonly StudioRow[];
  /** STUDIO_ENV_FAST_OPTIONS, as built. */
  readonly studioFast: readonly StudioRow[];
  /** Bright pixels the defaults take out of this map, and their share of its energy. */
  readonly lights: { readonly count: number; readonly energyShare: number };
  readonly reference: readonly ReferenceRow[];
  readonly lut: readonly LutBand[];
  readonly builds: readonly ProfileBuild[];
  /** The studio lookup's error at every roughness, per schedule (lookup-sweep.ts). */
  readonly lookup: LookupSweep;
}

const median = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor((xs.length - 1) / 2)];

/** Relative RMSE sqrt(Σ|got − want|² / Σ|want|²) over RGB pairs: the IBL report's error measure (also the PMREM peer's). */
export function relRmse(pairs: readonly (readonly [ArrayLike<number>, ArrayLike<number>])[]): number {
  let num = 0,
    den = 0;
  for (const [got, want] of pairs) {
    for (let c = 0; c < 3; c++) {
      num += (got[c] - want[c]) ** 2;
      den += want[c] ** 2;
    }
  }
  return den > 0 ? Math.sqrt(num / den) : Math.sqrt(num);
}

function texelOf(data: Float32Array, probe: CubeProbe, size: number, scale: number): Vec3 {
  const o = ((probe.face * size + probe.y) * size + probe.x) * 4;
  return [data[o] / scale, data[o + 1] / scale, data[o + 2] / scale];
}

async function wallMs(device: GPUDevice, repeats: number, run: () => { destroy(): void }): Promise<number> {
  const times: number[] = [];
  for (let r = 0; r < repeats; r++) {
    await device.queue.onSubmittedWorkDone();
    const t0 = performance.now();
    const made = run();
    await device.queue.onSubmittedWorkDone();
    times.push(performance.now() - t0);
    made.destroy();
  }
  return median(times);
}

/**
 * Error against run time of the environment precompute (`relight ibl-report`, `npm run bench -- ibl`):
 *
 * - studio profile: for every level and GGX sample count (and the full sum over the source mip where its cost is
 *   bounded), the relative RMSE of the level's texels at fixed probe texels against the float64 prefiltered
 *   radiance (prefilter-reference.ts: deterministic quadrature over the source equirect), and the level's GPU time;
 * - reference profile: each level against a float64 port of Ref-Gaussian's brute-force cone filter (cpu-reference.ts),
 *   in radiance after the sigmoid;
 * - the BRDF LUT against a 2^18-point float64 estimate, by n·v band;
 * - the total build time of each profile with its defaults (wall time from the decoded image to the GPU being done,
 *   and the GPU time of its stages).
 *
 * Relative RMSE = sqrt(Σ|gpu − ref|² / Σ|ref|²) over the probes and rgb.
 */
export async function iblReport(
  device: GPUDevice,
  image: HdrImage,
  options: IblReportOptions = {},
): Promise<IblReport> {
  const log = options.log ?? (() => {});
  const probeCount = options.probes ?? 64;
  const sampleCounts = options.sampleCounts ?? [64, 128, 256, 512, 1024, 2048, 4096];
  const maxSumReads = options.maxSumReads ?? 1e9;
  const repeats = options.repeats ?? 3;
  const baseSize = options.baseSize;
  const source = prepareStudioSource(image);
  const sanitized = { width: image.width, height: image.height, data: source.image.data.map((v) => v / source.scale) };
  const levels = studioEnvLevels(baseSize, STUDIO_ENV_LEVEL_COUNT, 1, STUDIO_ENV_LEVEL_COUNT);

  // Float64 reference per level at its probes (the slow part on the CPU: ~1.3e5 bilinear reads per probe).
  log(`ibl-report: float64 reference at ${probeCount} probes on each of ${levels.length} studio levels`);
  const probes = levels.map((l) => cubeProbes(l.size, probeCount));
  const want = levels.map((l, k) => probes[k].map((p) => prefilteredRadiance(sanitized, p.direction, l.roughness)));

  let timing: TimingMethod = 'wall-clock';
  type StudioBuild = { rows: StudioRow[]; lights: IblReport['lights'] };
  const runStudio = async (opts: StudioEnvironmentOptions): Promise<StudioBuild> => {
    const plan = planStudioEnvironment(device, image, { ...opts, baseSize });
    try {
      const times = await timeStages(device, plan.stages, repeats);
      timing = times.method;
      const env = plan.environment;
      const rows: StudioRow[] = [];
      for (const l of env.levels) {
        const data = await readHalfTextureLevel(device, env.levelTextures[l.level], 4, 0);
        const err = relRmse(
          probes[l.level].map((p, i) => [texelOf(data, p, l.size, env.scale), want[l.level][i]] as const),
        );
        const stage = plan.stages.findIndex((s) => s.name === (l.level === 0 ? 'resample' : `level${l.level}`));
        rows.push({
          level: l.level,
          size: l.size,
          roughness: l.roughness,
          method: l.method,
          samples: l.samples,
          relRmse: err,
          gpuMs: times.ms[stage],
        });
      }
      return { rows, lights: { count: env.lights, energyShare: env.lightEnergyShare } };
    } finally {
      plan.release();
      plan.environment.destroy();
    }
  };

  const studio: StudioRow[] = [];
  for (const n of sampleCounts) {
    log(`ibl-report: studio, filtered importance sampling with ${n} samples on every level`);
    const { rows } = await runStudio({ samples: n, integrateFrom: STUDIO_ENV_LEVEL_COUNT });
    studio.push(...rows.filter((r) => r.level > 0 || n === sampleCounts[0]));
  }
  const summed = studioEnvLevels(baseSize, STUDIO_ENV_LEVEL_COUNT, 1, 1);
  const sumFrom = summed.find((l) => l.level > 0 && 6 * l.size * l.size * l.samples <= maxSumReads)?.level;
  if (sumFrom !== undefined) {
    log(`ibl-report: studio, full sum over the source mip from level ${sumFrom}`);
    studio.push(
      ...(await runStudio({ samples: sampleCounts[0], integrateFrom: sumFrom })).rows.filter(
        (r) => r.method === 'integrate',
      ),
    );
  }
  log('ibl-report: studio defaults');
  const { rows: studioDefault, lights } = await runStudio({});
  log('ibl-report: studio defaults without the bright-pixel split');
  const studioDefaultNoLights = (await runStudio({ lights: 0 })).rows;
  log('ibl-report: studio fast preset');
  const studioFast = (await runStudio(STUDIO_ENV_FAST_OPTIONS)).rows;
  const studioWall = await wallMs(device, repeats, () => {
    const plan = planStudioEnvironment(device, image, { baseSize });
    const encoder = device.createCommandEncoder({ label: 'iblReport.studio' });
    for (const s of plan.stages) s.encode(encoder);
    device.queue.submit([encoder.finish()]);
    plan.release();
    return plan.environment;
  });

  log('ibl-report: reference profile against the float64 port of its filter');
  const refWall = await wallMs(device, repeats, () => buildReferenceEnvironmentFromImage(device, image));
  const refEnv = buildReferenceEnvironmentFromImage(device, image);
  const reference: ReferenceRow[] = [];
  try {
    let cube: CpuCube = equirectToLogitCube(image, refEnv.levels[0].size);
    for (const l of refEnv.levels) {
      if (l.level > 0) cube = downsampleCube(cube);
      const data = await readHalfTextureLevel(device, refEnv.texture, 4, l.level);
      const pairs = cubeProbes(l.size, probeCount).map((p) => {
        const g = texelOf(data, p, l.size, 1).map(sigmoid);
        const c = ggxFilterTexel(cube, p.face, p.x, p.y, l.roughness, l.coneCosine).map(sigmoid);
        return [g, c] as const;
      });
      reference.push({ level: l.level, size: l.size, roughness: l.roughness, relRmse: relRmse(pairs) });
    }
  } finally {
    refEnv.destroy();
  }

  log('ibl-report: BRDF LUT against a 2^18-point float64 estimate');
  const lutWall = await wallMs(device, repeats, () => createBrdfLut(device));
  const lutTexture = createBrdfLut(device);
  const lutData = await readHalfTextureLevel(device, lutTexture, 2, 0);
  lutTexture.destroy();
  const bands: [number, number][] = [
    [0, 0.05],
    [0.05, 0.25],
    [0.25, 1],
  ];
  const lutErr = bands.map(() => 0);
  const n = BRDF_LUT_SIZE;
  for (let row = 0; row < n; row += 17) {
    for (let col = 0; col < n; col += col < 16 ? 1 : 15) {
      const nov = (col + 0.5) / n,
        rough = (row + 0.5) / n;
      const [a, b] = splitSumDfg(nov, rough, 1 << 18);
      const o = (row * n + col) * 2;
      const e = Math.max(Math.abs(lutData[o] - a), Math.abs(lutData[o + 1] - b));
      const k = bands.findIndex(([lo, hi]) => nov >= lo && nov < hi);
      lutErr[k] = Math.max(lutErr[k], e);
    }
  }

  const lookup = await lookupSweep(device, image, {
    steps: options.lookupSteps,
    directions: options.lookupDirections ?? probeCount,
    candidates: options.lookupCandidates,
    baseSize,
    repeats,
    log,
  });

  const worst = (rows: readonly { relRmse: number }[]) => Math.max(...rows.map((r) => r.relRmse));
  return {
    width: image.width,
    height: image.height,
    maxRadiance: source.maxRadiance,
    scale: source.scale,
    timing,
    probes: probeCount,
    studio,
    studioDefault,
    studioDefaultNoLights,
    studioFast,
    lights,
    reference,
    lut: bands.map((nov, k) => ({ nov, maxAbsError: lutErr[k] })),
    builds: [
      {
        profile: 'studio',
        wallMs: studioWall,
        gpuMs: studioDefault.reduce((s, r) => s + r.gpuMs, 0),
        worstError: worst(studioDefault),
      },
      { profile: 'reference', wallMs: refWall, gpuMs: refWall, worstError: worst(reference) },
      { profile: 'brdf-lut', wallMs: lutWall, gpuMs: lutWall, worstError: Math.max(...lutErr) },
    ],
    lookup,
  };
}

const pct = (x: number) => `${(100 * x).toFixed(x < 0.001 ? 4 : 2)} %`;
const ms = (x: number) => (x < 10 ? x.toFixed(2) : x.toFixed(1));

/** Markdown tables of a report. */
export function formatIblReport(r: IblReport, adapter: string): string {
  const lines: string[] = [];
  lines.push(
    `Environment ${r.width}×${r.height}, brightest channel ${r.maxRadiance.toPrecision(4)} (stored × ${r.scale}); adapter ${adapter}; GPU times by ${r.timing}; ${r.probes} probe texels per level.`,
    '',
  );
  lines.push(
    '### studio profile: relative RMSE against the float64 prefiltered radiance (every row with the bright pixels summed exactly)',
    '',
  );
  lines.push(
    '| level | face | roughness | method | samples | rel. RMSE | GPU ms |',
    '|---:|---:|---:|---|---:|---:|---:|',
  );
  const row = (s: StudioRow) =>
    `| ${s.level} | ${s.size}² | ${s.roughness.toFixed(3)} | ${s.method} | ${s.method === 'integrate' ? `all ${s.samples}` : s.samples} | ${pct(s.relRmse)} | ${ms(s.gpuMs)} |`;
  const sorted = [...r.studio].sort(
    (a, b) => a.level - b.level || (a.method === b.method ? a.samples - b.samples : a.method === 'integrate' ? 1 : -1),
  );
  for (const s of sorted) lines.push(row(s));
  const head = [
    '| level | face | roughness | method | samples | rel. RMSE | GPU ms |',
    '|---:|---:|---:|---|---:|---:|---:|',
  ];
  lines.push(
    '',
    `### studio profile: the defaults, as built (${r.lights.count} bright pixels summed exactly, ${(100 * r.lights.energyShare).toFixed(1)} % of the map's energy)`,
    '',
  );
  lines.push(...head);
  for (const s of r.studioDefault) lines.push(row(s));
  lines.push('', '### studio profile: the defaults without the bright-pixel split (lights: 0), same samples', '');
  lines.push(...head);
  for (const s of r.studioDefaultNoLights) lines.push(row(s));
  lines.push('', '### studio profile: the fast preset (STUDIO_ENV_FAST_OPTIONS), as built', '');
  lines.push(...head);
  for (const s of r.studioFast) lines.push(row(s));
  lines.push(
    '',
    '### reference profile: relative RMSE (radiance after the sigmoid) against a float64 port of its filter',
    '',
  );
  lines.push('| level | face | roughness | rel. RMSE |', '|---:|---:|---:|---:|');
  for (const s of r.reference)
    lines.push(`| ${s.level} | ${s.size}² | ${s.roughness.toFixed(3)} | ${pct(s.relRmse)} |`);
  lines.push('', '### BRDF LUT: largest absolute error of A and B against 2^18 float64 samples', '');
  lines.push('| n·v | max abs error |', '|---|---:|');
  for (const b of r.lut) lines.push(`| [${b.nov[0]}, ${b.nov[1]}) | ${b.maxAbsError.toExponential(2)} |`);
  lines.push('', '### build time with the defaults', '');
  lines.push('| profile | wall ms (image → GPU done) | GPU ms | worst error |', '|---|---:|---:|---:|');
  for (const b of r.builds)
    lines.push(
      `| ${b.profile} | ${ms(b.wallMs)} | ${ms(b.gpuMs)} | ${b.profile === 'brdf-lut' ? b.worstError.toExponential(2) : pct(b.worstError)} |`,
    );
  lines.push('', formatLookupSweep(r.lookup));
  return lines.join('\n');
}
