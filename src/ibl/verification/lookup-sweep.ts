import type { HdrImage } from '../rgbe/rgbe-image.ts';
import type { Vec3 } from '../cube-faces.ts';
import {
  planStudioEnvironment,
  STUDIO_ENV_ACCURATE_OPTIONS,
  STUDIO_ENV_FAST_OPTIONS,
  type StudioEnvironmentOptions,
} from '../studio-env.ts';
import { prepareStudioSource } from '../studio-env-source.ts';
import { studioEnvLobeSizes } from '../studio-env-levels.ts';
import { timeStages } from '../../gpu/stage-timer.ts';
import { probeStudioLookup, type StudioLookupQuery } from './studio-lookup-probe.ts';
import { lookupReference, sphereDirections, upsampleEquirect2x, type LookupReference } from './lookup-reference.ts';

/** A studio build scored by the lookup sweep. */
export interface LookupCandidate {
  readonly name: string;
  readonly options: StudioEnvironmentOptions;
}

/** The schedules every report sweeps: the defaults and the fast preset. */
export const LOOKUP_DEFAULT_CANDIDATES: readonly LookupCandidate[] = [
  { name: 'defaults', options: {} },
  { name: 'fast', options: STUDIO_ENV_FAST_OPTIONS },
];

/**
 * The schedules the `lookup` bench measures (bench/README.md, lookup): the levers one at a time and together.
 * More levels below 8² faces are left out: a 1²–4² face cannot hold a rough lobe (measured at small sizes).
 */
export const LOOKUP_SCHEDULE_CANDIDATES: readonly LookupCandidate[] = [
  ...LOOKUP_DEFAULT_CANDIDATES,
  { name: 'α mix', options: { lodMapping: 'alpha' } },
  { name: '6 levels', options: { levelCount: 6, integrateFrom: 3 } },
  { name: '6 levels, α mix', options: { levelCount: 6, integrateFrom: 3, lodMapping: 'alpha' } },
  { name: '6 levels spaced in α', options: { levelCount: 6, integrateFrom: 3, spacing: 'alpha' } },
  { name: '8 levels, solid-angle (Karis)', options: { levelCount: 8, integrateFrom: 3, spacing: 'solid-angle' } },
  { name: 'base 512, 6 levels', options: { baseSize: 512, levelCount: 6, integrateFrom: 3 } },
  {
    name: 'base 512, 6 levels, α mix',
    options: { baseSize: 512, levelCount: 6, integrateFrom: 3, lodMapping: 'alpha' },
  },
  {
    name: 'base 512, 7 levels, α mix',
    options: { baseSize: 512, levelCount: 7, integrateFrom: 3, lodMapping: 'alpha' },
  },
  {
    name: 'base 512, 6 levels, fast',
    options: { ...STUDIO_ENV_FAST_OPTIONS, baseSize: 512, levelCount: 6, integrateFrom: 3 },
  },
  ...ownSizeCandidates(),
  ...nearMirrorCandidates(),
];

/**
 * Levels of their own face sizes (studioEnvLobeSizes: 4/α texels, within [16, base]) under the solid-angle spacing
 * with P levels per doubling of α, so the rough levels keep ≥ 16² faces however many levels there are; levels with
 * α ≥ 1/16 are sums over the 32² mip, the narrower ones FIS.
 */
function ownSizeCandidates(): LookupCandidate[] {
  const own = (
    name: string,
    base: number,
    levelCount: number,
    perOctave: number,
    samples: number,
    extra: StudioEnvironmentOptions = {},
  ): LookupCandidate => ({
    name,
    options: {
      baseSize: base,
      levelCount,
      spacing: 'solid-angle',
      levelsPerOctave: perOctave,
      integrateFrom: levelCount - 1 - 4 * perOctave,
      samples,
      levelSizes: studioEnvLobeSizes(base, levelCount, 'solid-angle', 4, 16, perOctave),
      ...extra,
    },
  });
  const geometric = { levelBlend: 'geometric' } as const;
  return [
    own('own sizes, 8 levels, solid-angle', 256, 8, 1, 64),
    own('own sizes, 11 levels, solid-angle', 256, 11, 1, 64),
    own('own sizes, 11 levels, solid-angle, geometric', 256, 11, 1, 64, geometric),
    own('own sizes, 19 levels (2 per octave)', 256, 19, 2, 64),
    own('own sizes, 19 levels (2 per octave), geometric', 256, 19, 2, 64, geometric),
    // STUDIO_ENV_ACCURATE_OPTIONS before its near-mirror levers (nearMirrorCandidates).
    own('own sizes, 19 levels (2 per octave), geometric, 256 samples', 256, 19, 2, 256, geometric),
    own('own sizes, 27 levels (3 per octave), geometric', 256, 27, 3, 64, geometric),
    own('own sizes, base 512, 19 levels (2 per octave), geometric', 512, 19, 2, 64, geometric),
  ];
}

/**
 * The near-mirror levers (bench/README.md, lookup: "Near the mirror"): the mirror read from the source equirect, and
 * the level pair mixed linearly in α² (the lobe's tail), on the defaults and on the own-size schedules.
 */
function nearMirrorCandidates(): LookupCandidate[] {
  const equirect = { mirrorSource: 'equirect' } as const;
  const tail = { lodMapping: 'mirror-tail' } as const;
  const own19 = ownSizeCandidates().find((c) => c.name === 'own sizes, 19 levels (2 per octave), geometric')!.options;
  return [
    { name: 'mirror tail', options: tail },
    { name: 'equirect mirror', options: equirect },
    { name: 'equirect mirror, mirror tail', options: { ...equirect, ...tail } },
    {
      name: 'own sizes, 19 levels, geometric, equirect mirror, mirror tail',
      options: { ...own19, ...equirect, ...tail },
    },
    fromGlossy('from r = 0.125, 14 levels, geometric, equirect mirror, mirror tail', 4, 64),
    fromGlossy('from r = 0.125, 14 levels, geometric, equirect mirror, mirror tail, 256 samples', 4, 256),
    fromGlossy('from r = 0.125, 14 levels, 2 texels per α, geometric, equirect mirror, mirror tail', 2, 64),
    fromGlossy(
      'from r = 0.125, 14 levels, 2 texels per α, geometric, equirect mirror, mirror tail, 256 samples',
      2,
      256,
    ),
    // STUDIO_ENV_ACCURATE_OPTIONS: the 19 levels at 256 samples with both levers.
    { name: 'accurate, equirect mirror, mirror tail', options: STUDIO_ENV_ACCURATE_OPTIONS },
  ];
}

/**
 * Own-size levels two per doubling of α from α_1 = 2^−6 (r = 0.125) to 1 (14 levels with the mirror): below level 1
 * the mirror-tail mix from the source equirect stands in for the near-mirror levels, and its FIS levels (α < 1/16)
 * are the costly part of the schedules above. `texelsPerAlpha`: the levels' face sizes (studioEnvLobeSizes).
 */
function fromGlossy(name: string, texelsPerAlpha: number, samples: number): LookupCandidate {
  return {
    name,
    options: {
      levelCount: 14,
      spacing: 'solid-angle',
      levelsPerOctave: 2,
      levelBlend: 'geometric',
      integrateFrom: 5,
      samples,
      levelSizes: studioEnvLobeSizes(256, 14, 'solid-angle', texelsPerAlpha, 16, 2),
      mirrorSource: 'equirect',
      lodMapping: 'mirror-tail',
    },
  };
}

export interface LookupSweepOptions {
  /** Roughness values, evenly over [0, 1] (default 64). */
  readonly steps?: number;
  /** Directions per roughness (default 64). */
  readonly directions?: number;
  readonly candidates?: readonly LookupCandidate[];
  /** Face size of level 0 for every candidate that does not set its own. */
  readonly baseSize?: number;
  readonly repeats?: number;
  readonly log?: (line: string) => void;
}

export interface LookupSweepRow {
  readonly roughness: number;
  readonly reference: LookupReference['method'];
  /** Relative RMSE between the reference's N- and 4N-point estimates. */
  readonly convergence: number;
  /** Relative RMSE of each candidate's lookup (same order as `candidates`). */
  readonly relRmse: readonly number[];
}

export interface LookupCandidateResult {
  readonly name: string;
  readonly options: StudioEnvironmentOptions;
  /** Sum of the build's stage GPU times, median over the repeats (timestamp queries where the adapter has them). */
  readonly gpuMs: number;
  /** Decoded image to GPU done (sanitising, light split, uploads, every pass), median over the repeats. */
  readonly wallMs: number;
  /** Worst relative RMSE over the sweep. */
  readonly worst: number;
  readonly worstAt: number;
}

export interface LookupSweep {
  readonly directions: number;
  readonly candidates: readonly LookupCandidateResult[];
  readonly rows: readonly LookupSweepRow[];
}

/** Median wall time of whole builds (what buildStudioEnvironment does), each from the decoded image to GPU done. */
async function buildWallMs(
  device: GPUDevice,
  image: HdrImage,
  options: StudioEnvironmentOptions,
  repeats: number,
): Promise<number> {
  const times: number[] = [];
  for (let i = 0; i < repeats; i++) {
    await device.queue.onSubmittedWorkDone();
    const t0 = performance.now();
    const plan = planStudioEnvironment(device, image, options);
    const encoder = device.createCommandEncoder({ label: 'lookupSweep.build' });
    for (const s of plan.stages) s.encode(encoder);
    device.queue.submit([encoder.finish()]);
    plan.release();
    await device.queue.onSubmittedWorkDone();
    times.push(performance.now() - t0);
    plan.environment.destroy();
  }
  return [...times].sort((a, b) => a - b)[Math.floor((times.length - 1) / 2)];
}

function relRmseOf(got: Float32Array, want: readonly Vec3[]): number {
  let num = 0,
    den = 0;
  want.forEach((w, i) => {
    for (let c = 0; c < 3; c++) {
      num += (got[3 * i + c] - w[c]) ** 2;
      den += w[c] ** 2;
    }
  });
  return den > 0 ? Math.sqrt(num / den) : Math.sqrt(num);
}

/**
 * The studio lookup's error at every roughness (ibl-report, "lookup"): for each candidate schedule, the environment
 * is built on the GPU and `sample_studio_env` itself is run at `directions` sphere directions per roughness
 * (studio-lookup-probe.ts: level choice, trilinear mix, atlas filtering as the shading pass does them), scored by
 * relative RMSE against the float64 continuous-GGX reference (lookup-reference.ts) of the sanitised map.
 */
export async function lookupSweep(
  device: GPUDevice,
  image: HdrImage,
  options: LookupSweepOptions = {},
): Promise<LookupSweep> {
  const log = options.log ?? (() => {});
  const steps = options.steps ?? 64;
  const count = options.directions ?? 64;
  const candidates = options.candidates ?? LOOKUP_DEFAULT_CANDIDATES;
  const repeats = options.repeats ?? 3;
  const source = prepareStudioSource(image);
  const sanitized = { width: image.width, height: image.height, data: source.image.data.map((v) => v / source.scale) };
  const directions = sphereDirections(count);
  const roughness = Array.from({ length: steps }, (_, i) => (steps === 1 ? 0 : i / (steps - 1)));
  const queries: StudioLookupQuery[] = roughness.flatMap((r) =>
    directions.map((direction) => ({ direction, roughness: r })),
  );

  const results: LookupCandidateResult[] = [];
  const reads: Float32Array[] = [];
  for (const c of candidates) {
    log(`ibl-report: lookup sweep, building "${c.name}"`);
    const opts = { baseSize: options.baseSize, ...c.options };
    const plan = planStudioEnvironment(device, image, opts);
    try {
      const times = await timeStages(device, plan.stages, repeats);
      reads.push(await probeStudioLookup(device, plan.environment, queries));
      const gpuMs = times.ms.reduce((s, t) => s + t, 0);
      results.push({
        name: c.name,
        options: c.options,
        gpuMs,
        wallMs: await buildWallMs(device, image, opts, repeats),
        worst: 0,
        worstAt: 0,
      });
    } finally {
      plan.release();
      plan.environment.destroy();
    }
  }

  log(`ibl-report: lookup sweep, float64 reference at ${steps} roughness values × ${count} directions (N and 4N)`);
  const upsampled = upsampleEquirect2x(sanitized);
  const rows: LookupSweepRow[] = roughness.map((r, k) => {
    const ref = lookupReference(sanitized, upsampled, directions, r);
    const relRmse = reads.map((got) => relRmseOf(got.subarray(3 * count * k, 3 * count * (k + 1)), ref.radiance));
    return { roughness: r, reference: ref.method, convergence: ref.convergence, relRmse };
  });
  const scored = results.map((c, i) => {
    const worst = rows.reduce((best, row) => (row.relRmse[i] > best.relRmse[i] ? row : best), rows[0]);
    return { ...c, worst: worst.relRmse[i], worstAt: worst.roughness };
  });
  return { directions: count, candidates: scored, rows };
}

const pct = (x: number) => `${(100 * x).toFixed(x < 0.001 ? 3 : 2)} %`;

/** Markdown: the candidates' build time and worst error, then error against roughness. */
export function formatLookupSweep(s: LookupSweep): string {
  const lines = [
    `### studio lookup: what the shading pass reads (sample_studio_env on the GPU, ${s.directions} directions per roughness) against the float64 continuous-GGX reference`,
    '',
    '| schedule | build wall ms | build GPU ms | worst rel. RMSE | at roughness |',
    '|---|---:|---:|---:|---:|',
    ...s.candidates.map(
      (c) =>
        `| ${c.name} | ${c.wallMs.toFixed(1)} | ${c.gpuMs.toFixed(2)} | ${pct(c.worst)} | ${c.worstAt.toFixed(3)} |`,
    ),
    '',
    `| roughness | reference | reference N vs 4N | ${s.candidates.map((c) => c.name).join(' | ')} |`,
    `|---:|---|---:|${s.candidates.map(() => '---:').join('|')}|`,
    ...s.rows.map(
      (r) =>
        `| ${r.roughness.toFixed(3)} | ${r.reference} | ${pct(r.convergence)} | ${r.relRmse.map(pct).join(' | ')} |`,
    ),
  ];
  return lines.join('\n');
}
