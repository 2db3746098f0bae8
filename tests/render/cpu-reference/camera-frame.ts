/**
 * The camera as the reference rasterizer sees it, in float64.
 *
 * Camera space conversion: src/render/camera.ts gives a gl-matrix view (camera x right, y up, looking down −Z).
 * The reference (2DGS / Ref-Gaussian CUDA) works in COLMAP camera space (x right, y down, z forward), so
 *   p_colmap = diag(1, −1, −1) · p_gl,   i.e. R_colmap = diag(1, −1, −1)·R_gl, t_colmap = diag(1, −1, −1)·t_gl.
 * "View depth" everywhere in this renderer is the COLMAP z = −z_gl (positive in front of the camera).
 *
 * Pixels: continuous image coordinates with pixel (col, row) centred at (col + ½, row + ½), row 0 at the top
 * (y down, as COLMAP), principal point (W/2, H/2), focal f = focalLengthPixels (both axes). The reference
 * instead evaluates integer pixel (x, y) with ndc2pix's principal point ((W−1)/2, (H−1)/2); the two are the same
 * map shifted by ½ (continuous = reference + ½), so every difference and every intersection is identical.
 */
import { cameraMatrices, focalLengthPixels, type PinholeCamera } from '../../../src/render/camera.ts';
import type { Vec3 } from './types.ts';

export interface ColmapCamera {
  readonly width: number;
  readonly height: number;
  /** Focal length in pixels (square pixels). */
  readonly focal: number;
  /** Principal point in continuous pixel coordinates: (W/2, H/2). */
  readonly cx: number;
  readonly cy: number;
  /** World → COLMAP camera rotation, row-major 3×3. */
  readonly rot: Float64Array;
  /** World → COLMAP camera translation. */
  readonly trans: Float64Array;
  /** Camera centre in world space, −Rᵀt (the reference's world_view_transform.inverse()[3, :3]). */
  readonly center: Vec3;
}

/** Near/far only shape the projection matrix, which this renderer does not use (it projects with `focal`). */
const UNUSED_NEAR = 0.01;
const UNUSED_FAR = 100;

export function colmapCamera(camera: PinholeCamera): ColmapCamera {
  const { view } = cameraMatrices(camera, UNUSED_NEAR, UNUSED_FAR);
  const rot = new Float64Array(9);
  const trans = new Float64Array(3);
  const flip = [1, -1, -1];
  for (let i = 0; i < 3; i++) {
    // gl-matrix is column-major: element (row i, column j) is view[4j + i].
    for (let j = 0; j < 3; j++) rot[3 * i + j] = flip[i] * view[4 * j + i];
    trans[i] = flip[i] * view[12 + i];
  }
  const center: [number, number, number] = [0, 0, 0];
  for (let j = 0; j < 3; j++) center[j] = -(rot[j] * trans[0] + rot[3 + j] * trans[1] + rot[6 + j] * trans[2]);
  return {
    width: camera.width,
    height: camera.height,
    focal: focalLengthPixels(camera),
    cx: camera.width / 2,
    cy: camera.height / 2,
    rot,
    trans,
    center,
  };
}

/** R·v (world direction → camera). */
export function rotateToCamera(cam: ColmapCamera, v: Vec3): [number, number, number] {
  const r = cam.rot;
  return [
    r[0] * v[0] + r[1] * v[1] + r[2] * v[2],
    r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
    r[6] * v[0] + r[7] * v[1] + r[8] * v[2],
  ];
}

/** R·p + t (world point → camera). */
export function worldToCamera(cam: ColmapCamera, p: Vec3): [number, number, number] {
  const v = rotateToCamera(cam, p);
  return [v[0] + cam.trans[0], v[1] + cam.trans[1], v[2] + cam.trans[2]];
}

/** Rᵀ·v (camera direction → world). */
export function rotateToWorld(cam: ColmapCamera, v: Vec3): [number, number, number] {
  const r = cam.rot;
  return [
    r[0] * v[0] + r[3] * v[1] + r[6] * v[2],
    r[1] * v[0] + r[4] * v[1] + r[7] * v[2],
    r[2] * v[0] + r[5] * v[1] + r[8] * v[2],
  ];
}

/**
 * Unit world-space direction of the ray through continuous image point (col + offset, row + offset);
 * offset ½ is the pixel centre.
 */
export function pixelRayWorld(cam: ColmapCamera, col: number, row: number, offset: number): [number, number, number] {
  const d = rotateToWorld(cam, [(col + offset - cam.cx) / cam.focal, (row + offset - cam.cy) / cam.focal, 1]);
  const inv = 1 / Math.hypot(d[0], d[1], d[2]);
  return [d[0] * inv, d[1] * inv, d[2] * inv];
}
