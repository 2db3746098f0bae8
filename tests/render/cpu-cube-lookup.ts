// Float64 twin of the runtime environment lookup (shaders/common/cube-load.wgsl + reference-env.wgsl), for the
// render tests: the CPU reference renderer gets its light(R, roughness) from the SAME environment texels the GPU
// read (the environment is an input of the renderer, not what the comparison checks), through this lookup.
import { cubeFaceCoordinates, cubeFaceDirection, type CubeFace, type Vec3 } from '../../src/ibl/cube-faces.ts';
import { referenceEnvMip } from '../../src/ibl/reference-env-levels.ts';
import { sigmoid } from '../../src/ibl/verification/cpu-reference.ts';

/** One mip level: rgba per texel, index ((face·n + y)·n + x)·4. */
export interface CubeLevel {
  readonly size: number;
  readonly data: Float32Array;
}

function texel(level: CubeLevel, face: CubeFace, x: number, y: number): [number, number, number] {
  const n = level.size;
  if (x < 0 || y < 0 || x >= n || y >= n) {
    // Off the face: re-project the texel centre's direction onto the face it enters.
    const d = cubeFaceDirection(face, (2 * (x + 0.5)) / n - 1, (2 * (y + 0.5)) / n - 1);
    const c = cubeFaceCoordinates(d);
    const cx = Math.min(n - 1, Math.max(0, Math.floor((c.fx * 0.5 + 0.5) * n)));
    const cy = Math.min(n - 1, Math.max(0, Math.floor((c.fy * 0.5 + 0.5) * n)));
    return texel(level, c.face, cx, cy);
  }
  const o = ((face * n + y) * n + x) * 4;
  return [level.data[o], level.data[o + 1], level.data[o + 2]];
}

function bilinear(level: CubeLevel, d: Vec3): [number, number, number] {
  const { face, fx, fy } = cubeFaceCoordinates(d);
  const n = level.size;
  const px = (fx * 0.5 + 0.5) * n - 0.5,
    py = (fy * 0.5 + 0.5) * n - 0.5;
  const x0 = Math.floor(px),
    y0 = Math.floor(py);
  const tx = px - x0,
    ty = py - y0;
  const t00 = texel(level, face, x0, y0),
    t10 = texel(level, face, x0 + 1, y0);
  const t01 = texel(level, face, x0, y0 + 1),
    t11 = texel(level, face, x0 + 1, y0 + 1);
  return [0, 1, 2].map(
    (c) => (t00[c] * (1 - tx) + t10[c] * tx) * (1 - ty) + (t01[c] * (1 - tx) + t11[c] * tx) * ty,
  ) as [number, number, number];
}

export function trilinear(levels: readonly CubeLevel[], d: Vec3, lod: number): [number, number, number] {
  const l = Math.min(levels.length - 1, Math.max(0, lod));
  const l0 = Math.floor(l),
    t = l - l0;
  const lo = bilinear(levels[l0], d);
  if (t <= 0) return lo;
  const hi = bilinear(levels[l0 + 1], d);
  return [0, 1, 2].map((c) => lo[c] * (1 - t) + hi[c] * t) as [number, number, number];
}

/** sigmoid(trilinear logits at get_mip(roughness)): Ref-Gaussian's light(R, roughness). */
export function referenceLight(levels: readonly CubeLevel[], d: Vec3, roughness: number): [number, number, number] {
  return trilinear(levels, d, referenceEnvMip(roughness)).map(sigmoid) as [number, number, number];
}
