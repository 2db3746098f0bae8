/**
 * Cube-map face convention of Ref-Gaussian / nvdiffrec (`cube_to_dir` in light_utils.py and cubemap.cu,
 * refgaussian.md §3), which is also WebGPU's: layer s of a cube texture is face s, texel row 0 is t = 0.
 *
 * Faces are +X, −X, +Y, −Y, +Z, −Z. Texel (x = column, y = row) of an N×N face has face coordinates
 * fx = 2(x + .5)/N − 1, fy = 2(y + .5)/N − 1, and the unnormalised direction m + fx·a + fy·b, with the
 * orthonormal (a, b, m) of `CUBE_FACE_BASES` (e.g. +X: (1, −fy, −fx)).
 */
export type Vec3 = readonly [number, number, number];

export type CubeFace = 0 | 1 | 2 | 3 | 4 | 5;

export interface CubeFaceBasis {
  /** Direction of increasing fx (columns). */
  readonly a: Vec3;
  /** Direction of increasing fy (rows). */
  readonly b: Vec3;
  /** The face's major axis. */
  readonly m: Vec3;
}

/** Same table as `cube_face_basis` in shaders/common/cube.wgsl. */
export const CUBE_FACE_BASES: readonly CubeFaceBasis[] = [
  { a: [0, 0, -1], b: [0, -1, 0], m: [1, 0, 0] }, // +X: (1, −fy, −fx)
  { a: [0, 0, 1], b: [0, -1, 0], m: [-1, 0, 0] }, // −X: (−1, −fy, fx)
  { a: [1, 0, 0], b: [0, 0, 1], m: [0, 1, 0] }, // +Y: (fx, 1, fy)
  { a: [1, 0, 0], b: [0, 0, -1], m: [0, -1, 0] }, // −Y: (fx, −1, −fy)
  { a: [1, 0, 0], b: [0, -1, 0], m: [0, 0, 1] }, // +Z: (fx, −fy, 1)
  { a: [-1, 0, 0], b: [0, -1, 0], m: [0, 0, -1] }, // −Z: (−fx, −fy, −1)
];

function dot(u: Vec3, v: Vec3): number {
  return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

export function normalize(v: Vec3): Vec3 {
  const l = Math.hypot(v[0], v[1], v[2]);
  return [v[0] / l, v[1] / l, v[2] / l];
}

/** Unnormalised direction m + fx·a + fy·b of face coordinates (fx, fy) ∈ [−1, 1]². */
export function cubeFaceDirection(face: CubeFace, fx: number, fy: number): Vec3 {
  const { a, b, m } = CUBE_FACE_BASES[face];
  return [m[0] + fx * a[0] + fy * b[0], m[1] + fx * a[1] + fy * b[1], m[2] + fx * a[2] + fy * b[2]];
}

/** Face coordinate of the centre of texel `i` of an N-texel face side: 2(i + .5)/N − 1. */
export function cubeTexelCoordinate(i: number, size: number): number {
  return (2 * (i + 0.5)) / size - 1;
}

/** Unit direction through the centre of texel (x, y) of `face` on an N×N cube. */
export function cubeTexelDirection(face: CubeFace, x: number, y: number, size: number): Vec3 {
  return normalize(cubeFaceDirection(face, cubeTexelCoordinate(x, size), cubeTexelCoordinate(y, size)));
}

export interface CubeFaceCoordinates {
  readonly face: CubeFace;
  readonly fx: number;
  readonly fy: number;
}

/** Inverse of `cubeFaceDirection`: the face whose major axis dominates d (ties: lower face index), and (fx, fy). */
export function cubeFaceCoordinates(d: Vec3): CubeFaceCoordinates {
  const ax = Math.abs(d[0]),
    ay = Math.abs(d[1]),
    az = Math.abs(d[2]);
  const face: CubeFace =
    ax >= ay && ax >= az ? (d[0] >= 0 ? 0 : 1) : ay >= az ? (d[1] >= 0 ? 2 : 3) : d[2] >= 0 ? 4 : 5;
  const { a, b, m } = CUBE_FACE_BASES[face];
  const major = dot(d, m);
  return { face, fx: dot(d, a) / major, fy: dot(d, b) / major };
}

/**
 * nvdiffrec's `pixel_area` (cubemap.cu), the texel weight of Ref-Gaussian's GGX filter: the product of the
 * texel's angular extents along x and y, with H = N/2 and x' = |x − H|, dx = atan((x'+1)/H) − atan(x'/H).
 * It is not the exact solid angle, and for x < H it uses the extent of the texel one step further out
 * (x' = H − x instead of H − x − 1). Ported as it is, because the reference filter's weights are these.
 */
export function nvdiffrecTexelArea(x: number, y: number, size: number): number {
  if (size <= 1) return 1;
  const h = Math.floor(size / 2);
  const xd = Math.abs(x - h),
    yd = Math.abs(y - h);
  const dx = Math.atan((xd + 1) / h) - Math.atan(xd / h);
  const dy = Math.atan((yd + 1) / h) - Math.atan(yd / h);
  return dx * dy;
}
