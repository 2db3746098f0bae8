import type { UpAxis } from '../format/up-axis.ts';
import type { Vec3 } from './cube-faces.ts';

/** 3×3 matrix, column-major (gl-matrix order): element (row r, column c) is m[c * 3 + r]. */
export type Mat3 = readonly [number, number, number, number, number, number, number, number, number];

export interface EnvironmentOrientation {
  /**
   * The scene's up axis. 'y' is the reference convention (Ref-Gaussian's EnvLight looks the map up with the world
   * direction as it is, the HDR's top row at world +Y): the rotation is the identity at yaw 0. 'z' stands the map
   * upright in a Z-up (Blender) scene: world +Z reads the HDR's top row, like the Metal viewer's `zUpToYUp`. '-y'
   * turns it upside down for y-down (COLMAP) captures: world −Y reads the top row.
   */
  readonly up: UpAxis;
  /**
   * Turn of the environment about the up axis, radians, right-handed (counter-clockwise seen from above): what
   * was seen in world direction w at yaw 0 is seen in direction R_up(yaw)·w.
   */
  readonly yaw: number;
}

/**
 * The world → environment-map rotation M of `orientation`: a pass looks the environment up along M·d, for
 * reflection rays and sky rays alike. M = U · R_up(−yaw), U = identity (Y-up), (x, y, z) → (x, z, −y) (Z-up) or
 * (x, y, z) → (x, −y, −z) (−Y up: a half turn about X).
 */
export function environmentRotation(orientation: EnvironmentOrientation): Mat3 {
  const c = Math.cos(orientation.yaw),
    s = Math.sin(orientation.yaw);
  if (orientation.up === 'y') {
    // R_y(−yaw): x' = c·x − s·z, z' = s·x + c·z.
    return [c, 0, s, 0, 1, 0, -s, 0, c];
  }
  if (orientation.up === '-y') {
    // R_−y(−yaw) = R_y(yaw): x' = c·x + s·z, z' = −s·x + c·z; then U: (x', y, z') → (x', −y, −z').
    return [c, 0, s, 0, -1, 0, s, 0, -c];
  }
  // R_z(−yaw): x' = c·x + s·y, y' = −s·x + c·y; then U: (x', y', z) → (x', z, −y').
  // Columns are the images of the unit axes: e_x → (c, 0, s), e_y → (s, 0, −c), e_z → (0, 1, 0).
  return [c, 0, s, s, 0, -c, 0, 1, 0];
}

export function rotateDirection(m: Mat3, d: Vec3): Vec3 {
  return [
    m[0] * d[0] + m[3] * d[1] + m[6] * d[2],
    m[1] * d[0] + m[4] * d[1] + m[7] * d[2],
    m[2] * d[0] + m[5] * d[1] + m[8] * d[2],
  ];
}

/** The matrix as a WGSL `mat3x3<f32>` in a uniform or storage buffer: 3 columns, each padded to 16 bytes. */
export function mat3ToWgsl(m: Mat3): Float32Array {
  return Float32Array.of(m[0], m[1], m[2], 0, m[3], m[4], m[5], 0, m[6], m[7], m[8], 0);
}
