// Scenes and environments of tests/render/render-stress.test.ts.
//
// Scenes that need raw file values (opacity / material logits of ±50, quaternions that are not unit length) are
// written as Ref-Gaussian PLYs with the test PLY writer and loaded through parsePly, the path a real capture takes;
// the rest are built activated with makeSurfelScene.
import { parsePly } from '../../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { REF_GAUSSIAN_PROPERTIES } from '../../../src/loader/refgaussian-properties.ts';
import type { HdrImage } from '../../../src/ibl/rgbe/rgbe-image.ts';
import { floatElement, writePly } from '../../helpers/ply-writer.ts';

type Vec3 = readonly [number, number, number];

/** One surfel as a Ref-Gaussian PLY stores it: before activation. */
export interface RawSurfel {
  readonly position: Vec3;
  /** log σ (scale_0, scale_1). */
  readonly logScale: readonly [number, number];
  /** rot_0..3 = (w, x, y, z), any length. */
  readonly rotation: readonly [number, number, number, number];
  readonly opacityLogit: number;
  /** f_dc_0..2. */
  readonly dc?: Vec3;
  readonly reflLogit?: number;
  readonly roughLogit?: number;
  /** ori_color_0..2 logits. */
  readonly albedoLogit?: Vec3;
}

/** A little-endian Ref-Gaussian PLY with all 281 properties (unused ones 0), loaded back with parsePly. */
export function loadRawSurfels(surfels: readonly RawSurfel[]): SplatCloud {
  const names = [...REF_GAUSSIAN_PROPERTIES];
  const at = new Map(names.map((n, i) => [n, i]));
  const rows = surfels.map((s) => {
    const row = new Array<number>(names.length).fill(0);
    const set = (name: string, v: number) => (row[at.get(name)!] = v);
    s.position.forEach((v, i) => set('xyz'[i], v));
    s.logScale.forEach((v, i) => set(`scale_${i}`, v));
    s.rotation.forEach((v, i) => set(`rot_${i}`, v));
    set('opacity', s.opacityLogit);
    (s.dc ?? [0, 0, 0]).forEach((v, i) => set(`f_dc_${i}`, v));
    set('refl_strength', s.reflLogit ?? 0);
    set('roughness', s.roughLogit ?? 0);
    (s.albedoLogit ?? [0, 0, 0]).forEach((v, i) => set(`ori_color_${i}`, v));
    return row;
  });
  return parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud;
}

/** `n` points spread evenly over the unit sphere (Fibonacci lattice). */
export function fibonacciSphere(n: number): [number, number, number][] {
  const golden = Math.PI * (3 - Math.sqrt(5));
  return Array.from({ length: n }, (_, i) => {
    const y = 1 - (2 * (i + 0.5)) / n;
    const r = Math.sqrt(1 - y * y);
    return [Math.cos(golden * i) * r, y, Math.sin(golden * i) * r];
  });
}

/** An equirect of `width × height` filled by `radiance(col, row)`. */
function equirect(width: number, height: number, radiance: (col: number, row: number) => Vec3): HdrImage {
  const data = new Float32Array(width * height * 3);
  for (let row = 0; row < height; row++)
    for (let col = 0; col < width; col++) data.set(radiance(col, row), (row * width + col) * 3);
  return { width, height, data };
}

/** A plain sky: bright blue-white at the zenith, darker towards the nadir, a warm band at the horizon. */
export function skyEnvironment(): HdrImage {
  return equirect(64, 32, (col, row) => {
    const v = 1 - (row + 0.5) / 32; // 1 at the top
    const band = Math.exp(-(((v - 0.5) * 12) ** 2));
    return [0.2 + 0.8 * v + 0.5 * band, 0.25 + 0.9 * v + 0.3 * band, 0.3 + 1.2 * v + 0.1 * band * (col % 2)];
  });
}

/** The sun's texel (col, row) in sunEnvironment: a little above the horizon. */
export const SUN_TEXEL = [20, 10] as const;

/** A dim sky with a single-texel sun of radiance 1e6. */
export function sunEnvironment(): HdrImage {
  return equirect(64, 32, (col, row) =>
    col === SUN_TEXEL[0] && row === SUN_TEXEL[1] ? [1e6, 1e6, 1e6] : [0.05, 0.05, 0.06],
  );
}

export function blackEnvironment(): HdrImage {
  return equirect(64, 32, () => [0, 0, 0]);
}
