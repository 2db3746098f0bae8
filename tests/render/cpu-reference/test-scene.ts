/**
 * Builds small hand-made surfel scenes (SplatCloud, already activated) for the CPU reference tests and for
 * GPU-vs-CPU comparisons. Values are stored as float32 exactly like the loader stores them; read them back from
 * the returned cloud when an expected value must be exact.
 */
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import type { Rgb, Vec3 } from './types.ts';

export type Quat = readonly [number, number, number, number];

export interface TestSurfel {
  readonly position: Vec3;
  /** σ along local x and y. */
  readonly scale: readonly [number, number];
  /** (w, x, y, z); default: `normal` if given, else identity (normal +Z). */
  readonly rotation?: Quat;
  /** Surfel normal (local +Z), turned into the shortest-arc rotation from +Z. */
  readonly normal?: Vec3;
  readonly opacity: number;
  /** Degree-0 colour, 0.5 + C0·f_dc. */
  readonly color: Rgb;
  /** Higher SH, coefficient-major RGB triplets (3·((deg+1)² − 1) values). */
  readonly shRest?: readonly number[];
  readonly reflectance?: number;
  readonly roughness?: number;
  readonly albedo?: Rgb;
}

export interface TestSceneOptions {
  /** 'ref-gaussian' (default when any surfel has a material value) or '2dgs'. */
  readonly kind?: '2dgs' | 'ref-gaussian';
  readonly shDegree?: number;
}

/** Shortest-arc rotation taking +Z to the unit vector n (w, x, y, z). */
export function quatFromNormal(n: Vec3): Quat {
  const len = Math.hypot(n[0], n[1], n[2]);
  const [x, y, z] = [n[0] / len, n[1] / len, n[2] / len];
  if (z < -1 + 1e-12) return [0, 1, 0, 0];
  const l = Math.sqrt(2 * (1 + z));
  return [(1 + z) / l, -y / l, x / l, 0];
}

export function makeSurfelScene(surfels: readonly TestSurfel[], options: TestSceneOptions = {}): SplatCloud {
  const n = surfels.length;
  const hasMaterial = options.kind ? options.kind === 'ref-gaussian' : surfels.some((s) => s.reflectance !== undefined);
  const shDegree = options.shDegree ?? 0;
  const restN = 3 * ((shDegree + 1) ** 2 - 1);
  const positions = new Float32Array(3 * n);
  const scales = new Float32Array(2 * n);
  const rotations = new Float32Array(4 * n);
  const opacities = new Float32Array(n);
  const colors = new Float32Array(3 * n);
  const shRest = restN > 0 ? new Float32Array(restN * n) : null;
  const reflectance = new Float32Array(n);
  const roughness = new Float32Array(n);
  const albedo = new Float32Array(3 * n);
  surfels.forEach((s, i) => {
    positions.set(s.position, 3 * i);
    scales.set(s.scale, 2 * i);
    const q = s.rotation ?? (s.normal ? quatFromNormal(s.normal) : [1, 0, 0, 0]);
    const ql = Math.hypot(q[0], q[1], q[2], q[3]);
    rotations.set(
      q.map((v) => v / ql),
      4 * i,
    );
    opacities[i] = s.opacity;
    colors.set(s.color, 3 * i);
    if (shRest && s.shRest) {
      if (s.shRest.length !== restN) throw new Error(`surfel ${i}: shRest needs ${restN} values`);
      shRest.set(s.shRest, restN * i);
    }
    reflectance[i] = s.reflectance ?? 0;
    roughness[i] = s.roughness ?? 0;
    albedo.set(s.albedo ?? [0, 0, 0], 3 * i);
  });
  return {
    kind: hasMaterial ? 'ref-gaussian' : '2dgs',
    count: n,
    shDegree,
    positions,
    scaleComponents: 2,
    scales,
    rotations,
    opacities,
    colors,
    shRest,
    material: hasMaterial ? { reflectance, roughness, albedo } : null,
    dropped: { nan: 0, zeroQuaternion: 0 },
    saturatedLogits: 0,
  };
}
