import { RelightError, isRelightError } from '../errors.ts';
import { cameraMatrices, focalLengthPixels, type PinholeCamera } from '../render/camera.ts';
import type { GBufferPixel } from '../render/gbuffer-probe.ts';
import { parseTarget, type Vec3 } from './camera-orbit.ts';

/**
 * The DOM-free geometry of hotspots and picking: a scene point projected into a frame, whether it faces the
 * camera, whether the rendered splats hide it (from the G-buffer's depth and coverage at its pixel), and the
 * surface point under a pixel. Pixels are the frame's continuous image coordinates (src/render/camera.ts: x right,
 * y down, pixel (c, r)'s centre at (c + ½, r + ½)).
 *
 * Which depth: the G-buffer holds Σw·d (w = α·T, d the view depth of each splat's hit) and α = Σw, so Σw·d / α is
 * the expected depth of what covers the pixel. It is what the frame stores (the precise layout's surface target),
 * needs no extra pass, and on an opaque surface it lies within a splat's thickness of the front; a median depth
 * (2DGS's) would need a target of its own.
 */

/** model-viewer's defaults for a hotspot without data-position / data-normal. */
export const DEFAULT_HOTSPOT_POSITION: Vec3 = [0, 0, 0];
export const DEFAULT_HOTSPOT_NORMAL: Vec3 = [0, 1, 0];

/**
 * A pixel counts as covered by the object from this accumulated α on: below it the background shows through more
 * than the splats do (picking there finds nothing, and nothing there can hide a hotspot).
 */
export const MIN_COVERAGE = 0.5;

/**
 * How far behind the expected depth a point must lie to be hidden, as a fraction of the scene's bounding-sphere
 * radius: a point on the surface itself sits within a splat's thickness of it, one on the far side a diameter away.
 */
export const OCCLUSION_TOLERANCE = 0.05;

/** Parses a hotspot's "x y z" (m, cm or mm, as camera-target); throws 'bad-attribute' naming `attribute`. */
export function parseHotspotVector(text: string, attribute: string): Vec3 {
  let v: Vec3 | 'auto' | null = null;
  try {
    v = parseTarget(text);
  } catch (e) {
    if (!isRelightError(e)) throw e;
  }
  if (v === null || v === 'auto') {
    throw new RelightError('bad-attribute', `${attribute}="${text}": expected "x y z" in m, cm or mm`);
  }
  return v;
}

/** Where a scene point lands in a frame: image coordinates, its view depth, and whether it is in front of the eye. */
export interface ProjectedPoint {
  readonly x: number;
  readonly y: number;
  /** Distance in front of the camera along its axis (world units); ≤ 0 behind the eye. */
  readonly depth: number;
  readonly inFront: boolean;
}

export function projectPoint(camera: PinholeCamera, point: Vec3): ProjectedPoint {
  const v = cameraMatrices(camera, 0.01, 1e4).view;
  const [x, y, z] = point;
  const cx = v[0] * x + v[4] * y + v[8] * z + v[12];
  const cy = v[1] * x + v[5] * y + v[9] * z + v[13];
  const depth = -(v[2] * x + v[6] * y + v[10] * z + v[14]);
  const f = focalLengthPixels(camera);
  const inFront = depth > 0;
  const d = inFront ? depth : Number.EPSILON;
  return { x: camera.width / 2 + (f * cx) / d, y: camera.height / 2 - (f * cy) / d, depth, inFront };
}

/** Whether a hotspot's front (its normal) faces the eye: normal · (eye − point) ≥ 0. */
export function facesCamera(camera: PinholeCamera, point: Vec3, normal: Vec3): boolean {
  let dot = 0;
  for (let k = 0; k < 3; k++) dot += normal[k] * (camera.eye[k] - point[k]);
  return dot >= 0;
}

/** The expected view depth of what covers a pixel (Σw·d / α), or null where too little covers it or no depth is kept. */
export function expectedDepth(pixel: GBufferPixel): number | null {
  if (pixel.depthSum === null || !(pixel.alpha >= MIN_COVERAGE)) return null;
  return pixel.depthSum / pixel.alpha;
}

/**
 * Whether the rendered splats hide a point of view depth `depth` at `pixel`: covered, and the covering surface lies
 * more than `tolerance` (world units) in front of it. Null where the G-buffer keeps no depth (the compact layout).
 */
export function occludedAt(pixel: GBufferPixel, depth: number, tolerance: number): boolean | null {
  if (pixel.depthSum === null) return null;
  const front = expectedDepth(pixel);
  return front !== null && depth > front + tolerance;
}

/** A hotspot's visibility in a frame: on screen in front of the eye, facing it, and (where known) not hidden. */
export function hotspotVisible(facing: boolean, projected: ProjectedPoint, occluded: boolean | null): boolean {
  return projected.inFront && facing && occluded !== true;
}

/** The scene point at view depth `depth` on the ray through image point (x, y). */
export function unprojectPoint(camera: PinholeCamera, x: number, y: number, depth: number): Vec3 {
  const v = cameraMatrices(camera, 0.01, 1e4).view;
  const f = focalLengthPixels(camera);
  const cx = ((x - camera.width / 2) / f) * depth,
    cy = (-(y - camera.height / 2) / f) * depth;
  // The view matrix is a rotation and a translation: its rows are the camera's right, up and back axes.
  return [0, 1, 2].map(
    (k) => camera.eye[k] + cx * v[4 * k] + cy * v[4 * k + 1] - depth * v[4 * k + 2],
  ) as unknown as Vec3;
}

/** The surface under image point (x, y): the ray's point at the expected depth, and the blended normal; null where uncovered. */
export function surfaceAt(
  camera: PinholeCamera,
  x: number,
  y: number,
  pixel: GBufferPixel,
): { position: Vec3; normal: Vec3 } | null {
  const depth = expectedDepth(pixel);
  if (depth === null) return null;
  const n = pixel.normalSum;
  const length = Math.hypot(n[0], n[1], n[2]);
  const normal: Vec3 = length > 0 ? [n[0] / length, n[1] / length, n[2] / length] : [0, 0, 0];
  return { position: unprojectPoint(camera, x, y, depth), normal };
}
