/** Even surface sampling: Fibonacci spheres, and area-proportional candidates + Poisson-disk thinning for parametric parts. */
import { type Vec3, cross, length, sub } from './math.ts';
import { type Rng, shuffle } from './prng.ts';

export interface SurfacePoint {
  readonly position: Vec3;
  /** Exact outward unit normal. */
  readonly normal: Vec3;
}

const GOLDEN_ANGLE = Math.PI * (3 - Math.sqrt(5));

/**
 * `count` near-uniform points on a sphere (Fibonacci lattice, poles on ±Y), normals exact: (p − c) / r.
 * The lattice is close to hexagonal, with nearest-neighbour spacing ≈ sqrt(2·A / (√3·count)).
 */
export function fibonacciSphere(center: Vec3, radius: number, count: number): SurfacePoint[] {
  const out: SurfacePoint[] = [];
  for (let i = 0; i < count; i++) {
    const y = 1 - (2 * i + 1) / count;
    const r = Math.sqrt(Math.max(0, 1 - y * y));
    const phi = i * GOLDEN_ANGLE;
    const n: Vec3 = [r * Math.cos(phi), y, r * Math.sin(phi)];
    out.push({
      position: [center[0] + radius * n[0], center[1] + radius * n[1], center[2] + radius * n[2]],
      normal: n,
    });
  }
  return out;
}

/** Nearest-neighbour spacing of a hexagonal lattice with `count` points on area `area`. */
export function hexSpacing(area: number, count: number): number {
  return Math.sqrt((2 * area) / (Math.sqrt(3) * count));
}

/** A parametric surface over (u, v) ∈ [0,1]² with an analytic outward normal. */
export interface ParametricSurface {
  point(u: number, v: number): Vec3;
  normal(u: number, v: number): Vec3;
}

export interface Candidate extends SurfacePoint {
  /** Caller-defined tag (e.g. the part index). */
  readonly tag: number;
}

/** Tabulated area of a parametric surface on a res×res grid of (u, v) cells: cumulative table for sampling. */
export interface AreaTable {
  readonly res: number;
  readonly cumulative: Float64Array;
  readonly area: number;
}

export function areaTable(surface: ParametricSurface, res = 192): AreaTable {
  const pts: Vec3[] = [];
  for (let j = 0; j <= res; j++) for (let i = 0; i <= res; i++) pts.push(surface.point(i / res, j / res));
  const at = (i: number, j: number) => pts[j * (res + 1) + i];
  const cumulative = new Float64Array(res * res);
  let total = 0;
  for (let j = 0; j < res; j++) {
    for (let i = 0; i < res; i++) {
      // Quad area = ½ |d1 × d2| for diagonals d1, d2 (exact for planar quads, good for small curved ones).
      const d1 = sub(at(i + 1, j + 1), at(i, j));
      const d2 = sub(at(i, j + 1), at(i + 1, j));
      total += 0.5 * length(cross(d1, d2));
      cumulative[j * res + i] = total;
    }
  }
  return { res, cumulative, area: total };
}

/** `count` area-uniform random points on the surface (cell chosen by area, uniform (u,v) inside the cell). */
export function sampleSurface(
  surface: ParametricSurface,
  table: AreaTable,
  count: number,
  rng: Rng,
  tag: number,
): Candidate[] {
  const { res, cumulative, area } = table;
  const out: Candidate[] = [];
  for (let k = 0; k < count; k++) {
    const target = rng() * area;
    let lo = 0;
    let hi = cumulative.length - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (cumulative[mid] < target) lo = mid + 1;
      else hi = mid;
    }
    const i = lo % res;
    const j = Math.floor(lo / res);
    const u = (i + rng()) / res;
    const v = (j + rng()) / res;
    out.push({ position: surface.point(u, v), normal: surface.normal(u, v), tag });
  }
  return out;
}

/**
 * Poisson-disk thinning: visits candidates in a seeded random order and keeps one only if no kept point lies
 * within `radius` (3D distance). With dense candidates this approaches a maximal Poisson-disk set: every surface
 * point ends up within ≈ radius of a kept one. Returns kept candidates in their original order.
 */
export function poissonThin<T extends SurfacePoint>(candidates: readonly T[], radius: number, rng: Rng): T[] {
  const order = shuffle(
    candidates.map((_, i) => i),
    rng,
  );
  const cell = radius;
  const grid = new Map<number, number[]>();
  const key = (x: number, y: number, z: number) => ((x + 1024) * 2048 + (y + 1024)) * 2048 + (z + 1024);
  const r2 = radius * radius;
  const kept = new Uint8Array(candidates.length);
  for (const idx of order) {
    const p = candidates[idx].position;
    const cx = Math.floor(p[0] / cell);
    const cy = Math.floor(p[1] / cell);
    const cz = Math.floor(p[2] / cell);
    let ok = true;
    search: for (let dx = -1; dx <= 1; dx++) {
      for (let dy = -1; dy <= 1; dy++) {
        for (let dz = -1; dz <= 1; dz++) {
          const list = grid.get(key(cx + dx, cy + dy, cz + dz));
          if (!list) continue;
          for (const o of list) {
            const q = candidates[o].position;
            const ex = q[0] - p[0];
            const ey = q[1] - p[1];
            const ez = q[2] - p[2];
            if (ex * ex + ey * ey + ez * ez < r2) {
              ok = false;
              break search;
            }
          }
        }
      }
    }
    if (!ok) continue;
    kept[idx] = 1;
    const k = key(cx, cy, cz);
    const list = grid.get(k);
    if (list) list.push(idx);
    else grid.set(k, [idx]);
  }
  return candidates.filter((_, i) => kept[i] === 1);
}
