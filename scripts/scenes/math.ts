/** Small vector / quaternion helpers for the scene generator (float64 throughout; values are rounded to float32 only when written). */

export type Vec3 = readonly [number, number, number];
/** Quaternion (w, x, y, z), w = real part, the Ref-Gaussian `rot_0..3` order. */
export type Quat = readonly [number, number, number, number];

/** Material values are clamped into [UNIT_EPS, 1 − UNIT_EPS] before the logit so stored values stay finite. */
export const UNIT_EPS = 1e-4;

export function clampUnit(v: number): number {
  return Math.min(1 - UNIT_EPS, Math.max(UNIT_EPS, v));
}

/** logit of `p` after clamping into [1e-4, 1 − 1e-4]: the pre-activation value for a sigmoid-activated property. */
export function logit(p: number): number {
  const c = clampUnit(p);
  return Math.log(c / (1 - c));
}

export function sigmoid(x: number): number {
  return 1 / (1 + Math.exp(-x));
}

export function add(a: Vec3, b: Vec3): Vec3 {
  return [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
}

export function sub(a: Vec3, b: Vec3): Vec3 {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}

export function scale(a: Vec3, s: number): Vec3 {
  return [a[0] * s, a[1] * s, a[2] * s];
}

export function dot(a: Vec3, b: Vec3): number {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

export function cross(a: Vec3, b: Vec3): Vec3 {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}

export function length(a: Vec3): number {
  return Math.hypot(a[0], a[1], a[2]);
}

export function normalize(a: Vec3): Vec3 {
  const l = length(a);
  if (!(l > 0) || !Number.isFinite(l)) throw new Error(`cannot normalise vector (${a.join(', ')})`);
  return [a[0] / l, a[1] / l, a[2] / l];
}

/** Hamilton product a ⊗ b (apply b first, then a). */
export function quatMul(a: Quat, b: Quat): Quat {
  const [aw, ax, ay, az] = a;
  const [bw, bx, by, bz] = b;
  return [
    aw * bw - ax * bx - ay * by - az * bz,
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
  ];
}

export function quatNormalize(q: Quat): Quat {
  const l = Math.hypot(q[0], q[1], q[2], q[3]);
  if (!(l > 0)) throw new Error('zero-length quaternion');
  return [q[0] / l, q[1] / l, q[2] / l, q[3] / l];
}

/**
 * A unit quaternion whose local +Z axis is the unit vector `normal`, twisted by `twist` radians about that axis.
 * Deterministic and well conditioned for every direction: for n·z ≥ 0 it is the shortest arc +Z → n;
 * otherwise a 180° turn about X (+Z → −Z) followed by the shortest arc −Z → n. The result has w ≥ 0.
 */
export function quatFromNormal(normal: Vec3, twist = 0): Quat {
  const [nx, ny, nz] = normalize(normal);
  let base: Quat;
  if (nz >= 0) {
    // shortest arc from a = +Z: (1 + a·n, a × n), a × n = (−ny, nx, 0)
    base = quatNormalize([1 + nz, -ny, nx, 0]);
  } else {
    // shortest arc from a = −Z: (1 + a·n, a × n), a × n = (ny, −nx, 0); then compose with R_x(π) = (0, 1, 0, 0)
    base = quatMul(quatNormalize([1 - nz, ny, -nx, 0]), [0, 1, 0, 0]);
  }
  const h = twist / 2;
  let q = quatNormalize(quatMul(base, [Math.cos(h), 0, 0, Math.sin(h)]));
  if (q[0] < 0) q = [-q[0], -q[1], -q[2], -q[3]];
  return q;
}

/** The surfel normal = R(q)·ẑ for the (normalised) quaternion q = (w, x, y, z): refgaussian.md §1.3. */
export function normalFromQuat(q: Quat): Vec3 {
  const [w, x, y, z] = quatNormalize(q);
  return [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
}
