import { mat4, vec3 } from 'gl-matrix';
import { RelightError } from '../errors.ts';

/**
 * The pinhole camera of `relight render` and of every render test: looking from `eye` to `target`, `up` roughly
 * up, vertical field of view `fovyDeg`, principal point at the image centre, square pixels, world units as in the
 * scene file. This module is the one place that turns that into matrices and pixel rays (the GPU passes and the CPU
 * reference renderer both take them from here; the shading and rasterisation formulas they each derive alone).
 *
 * Conventions: camera space is gl-matrix's (x right, y up, looking down −Z); column-major matrices; WebGPU clip
 * depth in [0, 1] (perspectiveZO). Pixel (col, row) has row 0 at the top, and its centre is at continuous image
 * coordinates (col + ½, row + ½); the focal length in pixels is f = (height/2) / tan(fovy/2).
 */
export interface PinholeCamera {
  readonly eye: readonly [number, number, number];
  readonly target: readonly [number, number, number];
  readonly up: readonly [number, number, number];
  readonly fovyDeg: number;
  readonly width: number;
  readonly height: number;
}

export interface CameraMatrices {
  /** World → camera (gl-matrix lookAt). */
  readonly view: Float32Array;
  /** Camera → clip, WebGPU depth range, near/far as given. */
  readonly projection: Float32Array;
  /** projection · view. */
  readonly viewProjection: Float32Array;
  /** Focal length in pixels (both axes). */
  readonly focal: number;
}

/** Checks a camera for the things that would make its matrices NaN; a clear error instead. */
export function validateCamera(c: PinholeCamera): void {
  const finite = [...c.eye, ...c.target, ...c.up, c.fovyDeg].every(Number.isFinite);
  if (!finite) throw new RelightError('bad-camera', 'camera values must be finite numbers');
  if (!(c.fovyDeg > 0 && c.fovyDeg < 180))
    throw new RelightError('bad-camera', `fovy must be in (0, 180) degrees, got ${c.fovyDeg}`);
  if (!(Number.isInteger(c.width) && Number.isInteger(c.height) && c.width >= 1 && c.height >= 1)) {
    throw new RelightError('bad-camera', `image size must be positive integers, got ${c.width}×${c.height}`);
  }
  const forward = vec3.sub(vec3.create(), c.target as vec3, c.eye as vec3);
  if (vec3.length(forward) === 0) throw new RelightError('bad-camera', 'eye and target are the same point');
  const side = vec3.cross(vec3.create(), forward, c.up as vec3);
  if (vec3.length(side) <= 1e-12 * vec3.length(forward) * vec3.length(c.up as vec3)) {
    throw new RelightError('bad-camera', 'up is parallel to the viewing direction (or zero)');
  }
}

export function focalLengthPixels(c: Pick<PinholeCamera, 'fovyDeg' | 'height'>): number {
  return c.height / 2 / Math.tan((c.fovyDeg * Math.PI) / 360);
}

export function cameraMatrices(c: PinholeCamera, near: number, far: number): CameraMatrices {
  validateCamera(c);
  const view = mat4.lookAt(new Float32Array(16), c.eye as vec3, c.target as vec3, c.up as vec3) as Float32Array;
  const projection = mat4.perspectiveZO(
    new Float32Array(16),
    (c.fovyDeg * Math.PI) / 180,
    c.width / c.height,
    near,
    far,
  ) as Float32Array;
  const viewProjection = mat4.multiply(new Float32Array(16), projection, view) as Float32Array;
  return { view, projection, viewProjection, focal: focalLengthPixels(c) };
}

/**
 * Parses the CLI's camera string "eye=x,y,z;target=x,y,z;up=x,y,z;fovy=deg" (every key once, any order).
 * `size` comes separately (`--size WxH`).
 */
export function parseCamera(text: string, width: number, height: number): PinholeCamera {
  const fields = new Map<string, string>();
  for (const part of text
    .split(';')
    .map((p) => p.trim())
    .filter(Boolean)) {
    const eq = part.indexOf('=');
    const key = eq > 0 ? part.slice(0, eq).trim() : '';
    if (!['eye', 'target', 'up', 'fovy'].includes(key) || fields.has(key)) {
      throw new RelightError('bad-camera', `camera: expected eye=…;target=…;up=…;fovy=…, got "${part}"`);
    }
    fields.set(key, part.slice(eq + 1).trim());
  }
  const vec = (key: string): [number, number, number] => {
    const v = fields.get(key);
    const xs = v === undefined ? [] : v.split(',').map((s) => Number(s.trim()));
    if (xs.length !== 3 || xs.some((x) => !Number.isFinite(x)))
      throw new RelightError('bad-camera', `camera: ${key} needs three numbers x,y,z`);
    return xs as [number, number, number];
  };
  const fovy = Number(fields.get('fovy'));
  const camera: PinholeCamera = { eye: vec('eye'), target: vec('target'), up: vec('up'), fovyDeg: fovy, width, height };
  validateCamera(camera);
  return camera;
}
