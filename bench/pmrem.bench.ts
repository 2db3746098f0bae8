// IBL against a peer: three.js's PMREMGenerator (WebGPU renderer) and our studio profile prefilter the same
// sanitised HDR map in one headless Chromium (bench/pages/pmrem.ts); build time of each, and the error of each
// level against the float64 prefiltered radiance (src/ibl/verification/prefilter-reference.ts) at 64 probe texels per level,
// by the IBL report's relative RMSE. Both filter GGX with α = roughness² and V = N.
//
// three's cube is registered to our axes once: level 0 of a PMREM is the source itself, so of the 48 signed axis
// permutations the one whose level 0 best matches the source is the convention change (three's equirect mapping
// and texture rows differ from Ref-Gaussian's); every level is then scored in it. The chosen map is reported.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { startBrowserSession } from '../tests/browser/harness.ts';
import { decodeRgbe } from '../src/ibl/rgbe/rgbe-decoder.ts';
import { prepareStudioSource } from '../src/ibl/studio-env-source.ts';
import { prefilteredRadiance } from '../src/ibl/verification/prefilter-reference.ts';
import { cubeProbes, type CubeProbe } from '../src/ibl/verification/cube-probes.ts';
import { relRmse } from '../src/ibl/verification/ibl-report.ts';
import { STUDIO_ENV_FAST_OPTIONS } from '../src/ibl/studio-env.ts';
import type { Vec3 } from '../src/ibl/cube-faces.ts';
import type { OurVariant, PmremBenchApi, PmremBuild, PmremLevel } from './pages/pmrem.ts';
import { fmt, spread, summarize, table } from './lib/stats.ts';

export interface PmremBenchOptions {
  readonly root: string;
  readonly map: string;
  readonly builds: number;
  readonly probes: number;
}

type AxisMap = { perm: [number, number, number]; sign: [number, number, number] };
const PERMS: [number, number, number][] = [
  [0, 1, 2],
  [0, 2, 1],
  [1, 0, 2],
  [1, 2, 0],
  [2, 0, 1],
  [2, 1, 0],
];
const AXIS_MAPS: AxisMap[] = PERMS.flatMap((perm) =>
  [-1, 1].flatMap((a) =>
    [-1, 1].flatMap((b) => [-1, 1].map((c) => ({ perm, sign: [a, b, c] as [number, number, number] }))),
  ),
);
const apply = (m: AxisMap, d: Vec3): Vec3 => [
  m.sign[0] * d[m.perm[0]],
  m.sign[1] * d[m.perm[1]],
  m.sign[2] * d[m.perm[2]],
];
const describe = (m: AxisMap): string =>
  `(${m.perm.map((p, i) => `${m.sign[i] < 0 ? '−' : ''}${'xyz'[p]}`).join(', ')})`;

/** Our defaults, and the fast preset (STUDIO_ENV_FAST_OPTIONS: 16 GGX samples on level 1, levels 2–4 summed over the 16² mip, 64 lights). */
const OUR_VARIANTS: readonly OurVariant[] = [
  { name: 'ours (studio defaults)', options: {} },
  { name: 'ours (fast preset)', options: STUDIO_ENV_FAST_OPTIONS },
];

interface LevelRow {
  peer: string;
  level: number;
  size: number;
  roughness: number;
  relRmse: number;
}

export async function runPmremBench(
  o: PmremBenchOptions,
): Promise<{ markdown: string; json: Record<string, unknown> }> {
  const image = decodeRgbe(new Uint8Array(readFileSync(join(o.root, 'public/hdri', `${o.map}.hdr`))));
  const source = prepareStudioSource(image);
  const sanitized = { width: image.width, height: image.height, data: source.image.data.map((v) => v / source.scale) };
  const session = await startBrowserSession();
  try {
    const { page } = await session.open('/bench/pages/pmrem.html');
    const build: PmremBuild = await page.evaluate(
      ({ url, builds, variants }) =>
        (window as unknown as { pmremBench: PmremBenchApi }).pmremBench.build(url, builds, variants),
      { url: `/hdri/${o.map}.hdr`, builds: o.builds, variants: OUR_VARIANTS },
    );
    const texels = async (which: string, level: number, probes: CubeProbe[]) => {
      const flat: number[] = await page.evaluate(
        ({ which, list }) => (window as unknown as { pmremBench: PmremBenchApi }).pmremBench.texels(which, list),
        { which, list: probes.map((p) => ({ level, face: p.face, x: p.x, y: p.y })) },
      );
      return probes.map((_, i) => flat.slice(3 * i, 3 * i + 3));
    };
    // Registration on three's level 0 (the mirror).
    const probes0 = cubeProbes(build.levels[0].size, o.probes);
    const three0 = await texels('three', 0, probes0);
    const scored = AXIS_MAPS.map((m) => ({
      m,
      err: relRmse(
        probes0.map((p, i) => [three0[i], prefilteredRadiance(sanitized, apply(m, p.direction), 0)] as const),
      ),
    }));
    scored.sort((a, b) => a.err - b.err);
    const axis = scored[0].m;
    const rows: LevelRow[] = [];
    const score = async (peer: string, levels: readonly PmremLevel[], map: (d: Vec3) => Vec3) => {
      for (let level = 0; level < levels.length; level++) {
        const { size, roughness } = levels[level];
        const probes = cubeProbes(size, o.probes);
        const got = await texels(peer, level, probes);
        const want = probes.map((p) => prefilteredRadiance(sanitized, map(p.direction), roughness));
        rows.push({ peer, level, size, roughness, relRmse: relRmse(got.map((g, i) => [g, want[i]] as const)) });
      }
    };
    await score('three', build.levels, (d) => apply(axis, d));
    for (const v of build.ours) await score(v.name, v.levels, (d) => d);
    await page.close();
    const warm = (ms: number[]) => summarize(ms.length > 1 ? ms.slice(1) : ms);
    const threeWarm = warm(build.threeMs),
      oursWarm = warm(build.ours[0].ms);
    const pct = (x: number) => `${fmt(100 * x, 2)} %`;
    const markdown =
      `${o.map}.hdr (${image.width}×${image.height}) in headless Chromium (adapter: ${build.adapter}); three.js r${build.version} PMREMGenerator.fromEquirectangular against our ` +
      `studio build (buildEnvironmentMaps 'studio': the prefiltered cube levels; the BRDF LUT is the device's, built once with its first build), with its defaults and its fast preset (STUDIO_ENV_FAST_OPTIONS). Wall ms to onSubmittedWorkDone; cold = the first build (pipelines created), ` +
      `warm = median (min–max) of the other ${o.builds - 1}. three's axes registered as ${describe(axis)} (level-0 error ${pct(scored[0].err)}; the next best map ${pct(scored[1].err)}).\n\n` +
      table(
        ['builder', 'cold ms', 'warm ms', 'warm ÷ our defaults'],
        [
          [
            'three.js PMREMGenerator',
            fmt(build.threeMs[0], 0),
            spread(threeWarm, 0),
            fmt(threeWarm.median / oursWarm.median, 3),
          ],
          ...build.ours.map((v) => [
            v.name,
            fmt(v.ms[0], 0),
            spread(warm(v.ms), 0),
            fmt(warm(v.ms).median / oursWarm.median, 3),
          ]),
        ],
      ) +
      `\n\nError per level against the float64 prefiltered radiance (${o.probes} probe texels per level, relative RMSE):\n\n` +
      table(
        ['builder', 'level', 'face size', 'roughness', 'rel. RMSE'],
        rows.map((r) => [
          r.peer === 'three' ? 'three.js PMREMGenerator' : r.peer,
          r.level,
          r.size,
          fmt(r.roughness, 3),
          pct(r.relRmse),
        ]),
      );
    return {
      markdown,
      json: {
        map: o.map,
        width: image.width,
        height: image.height,
        ...build,
        axisMap: describe(axis),
        registrationError: scored[0].err,
        nextBest: scored[1].err,
        rows,
      },
    };
  } finally {
    await session.close();
  }
}
