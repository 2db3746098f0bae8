// Small scenes and environments for the soak test (tests/browser/element-soak.test.ts): relit spheres of a few
// hundred kilobytes and 64 × 32 HDRs, each with its own splat count or sky colour, so that the run's last state can
// be told apart from every other one by numbers. Written with the repo's own writers (scripts/scenes, the test RGBE
// writer) into test-results/soak/, which the test server serves from the repo root.
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { SceneBuilder, encodePly, type SceneMaterial } from '../../scripts/generate-scenes.ts';
import { fibonacciSphere, hexSpacing } from '../../scripts/scenes/sampling.ts';
import { toRgbe, writeRgbe, type Quad } from '../helpers/rgbe-writer.ts';

export interface SoakScene {
  /** Path on the test server. */
  readonly path: string;
  /** Splats it loads with, where the soak checks it (the relit spheres); null for the colour fixtures. */
  readonly splats: number | null;
  readonly relit: boolean;
}

export interface SoakEnvironment {
  readonly path: string;
  /** Linear RGB of the sky's upper half (the lower half is a tenth of it). */
  readonly sky: readonly [number, number, number];
}

const OUT = 'test-results/soak';

/** Relit spheres: splat counts that no other scene of the set has. */
const RELIT_COUNTS = [700, 1100, 1500] as const;

/** Sky colours far apart in every channel pair, so a screenshot's corners name the environment. */
const SKIES: readonly (readonly [number, number, number])[] = [
  [1.6, 0.15, 0.15],
  [0.15, 1.6, 0.15],
  [0.15, 0.15, 1.6],
  [1.6, 1.6, 0.15],
  [0.15, 1.6, 1.6],
  [1.6, 0.15, 1.6],
];

const MATERIAL: SceneMaterial = {
  name: 'satin',
  baseColor: [0.4, 0.4, 0.4],
  albedo: [0.9, 0.9, 0.9],
  roughness: 0.35,
  reflectance: 0.6,
};

function sphereScene(count: number): Uint8Array {
  const builder = new SceneBuilder([MATERIAL], 0.95);
  builder.beginPart('sphere');
  const sigma = 0.75 * hexSpacing(4 * Math.PI, count);
  let twist = 0;
  for (const s of fibonacciSphere([0, 0, 0], 1, count)) {
    twist += 2.399963;
    builder.add({ position: s.position, normal: s.normal, sigma, twist, material: 0 });
  }
  return encodePly(
    builder.build({
      name: `soak-sphere-${count}`,
      title: `Soak sphere, ${count} surfels`,
      upAxis: 'y',
      comments: [`one satin sphere of radius 1, ${count} surfels`],
      notes: [],
    }),
  );
}

function skyHdr(sky: readonly [number, number, number]): Uint8Array {
  const width = 64;
  const height = 32;
  const top = toRgbe(sky[0], sky[1], sky[2]);
  const bottom = toRgbe(sky[0] / 10, sky[1] / 10, sky[2] / 10);
  const scanlines: Quad[][] = [];
  for (let y = 0; y < height; y++) scanlines.push(new Array<Quad>(width).fill(y < height / 2 ? top : bottom));
  return writeRgbe({ resolution: `-Y ${height} +X ${width}`, scanlines });
}

/**
 * Writes the soak's relit scenes and HDRs under `repoRoot`/test-results/soak and returns them with the colour
 * fixtures of tests/fixtures/formats (one per container), all as server paths.
 */
export function writeSoakFixtures(repoRoot: string): { scenes: SoakScene[]; environments: SoakEnvironment[] } {
  const dir = join(repoRoot, OUT);
  mkdirSync(dir, { recursive: true });
  const scenes: SoakScene[] = RELIT_COUNTS.map((count) => {
    const file = `sphere-${count}.ply`;
    writeFileSync(join(dir, file), sphereScene(count));
    return { path: `/${OUT}/${file}`, splats: count, relit: true };
  });
  // Colour captures in four containers (3DGS, no environment maps: they need the sky only).
  for (const file of ['guitar-3k.ply', 'guitar-3k.splat', 'sh3-2k.ply', 'sh3-2k.spz'])
    scenes.push({ path: `/tests/fixtures/formats/${file}`, splats: null, relit: false });
  const environments = SKIES.map((sky, i) => {
    const file = `sky-${i}.hdr`;
    writeFileSync(join(dir, file), skyHdr(sky));
    return { path: `/${OUT}/${file}`, sky };
  });
  return { scenes, environments };
}
