import { cubeTexelDirection, type CubeFace, type Vec3 } from '../cube-faces.ts';

/** A texel of an N×N cube level, with the direction through its centre. */
export interface CubeProbe {
  readonly face: CubeFace;
  readonly x: number;
  readonly y: number;
  readonly direction: Vec3;
}

/**
 * `count` texel centres of an N×N cube spread over all faces, deterministic: the 8 cube corners' texels and the
 * 6 face centres first (where lobes cross faces and where texels are largest), then the R2 low-discrepancy sequence
 * (Roberts 2018) within faces taken in turn. No texel twice while count ≤ 6N².
 */
export function cubeProbes(size: number, count: number): CubeProbe[] {
  const e = size - 1,
    h = size >> 1;
  const seeds: [CubeFace, number, number][] = [
    [0, 0, 0],
    [0, e, e],
    [1, 0, e],
    [1, e, 0],
    [2, 0, 0],
    [2, e, e],
    [3, 0, e],
    [3, e, 0],
    [0, h, h],
    [1, h, h],
    [2, h, h],
    [3, h, h],
    [4, h, h],
    [5, h, h],
  ];
  const seen = new Set<number>();
  const out: CubeProbe[] = [];
  const add = (face: CubeFace, x: number, y: number) => {
    const key = (face * size + y) * size + x;
    if (out.length >= count || seen.has(key)) return;
    seen.add(key);
    out.push({ face, x, y, direction: cubeTexelDirection(face, x, y, size) });
  };
  for (const [f, x, y] of seeds) add(f, x, y);
  const g = 1.32471795724474602596; // plastic number: R2 steps 1/g, 1/g²
  for (let i = 0; out.length < Math.min(count, 6 * size * size) && i < 100 * count + 6 * size * size; i++) {
    const u = (0.5 + i / g) % 1,
      v = (0.5 + i / (g * g)) % 1;
    add((i % 6) as CubeFace, Math.min(e, Math.floor(u * size)), Math.min(e, Math.floor(v * size)));
  }
  return out;
}
