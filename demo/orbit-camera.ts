// Orbit camera for the demo: yaw/pitch/distance around a target, in a frame whose "up" is a chosen world
// axis (the loader's up-axis guess). Produces gl-matrix column-major matrices; the projection uses
// WebGPU's [0, 1] depth range (perspectiveZO).
import { mat4, vec3 } from 'gl-matrix';

/** World up of the camera frame: the axis and its sign. */
export type UpDirection = '+y' | '-y' | '+z' | '-z';

/** Right-handed basis (a × b = up) for each up direction; yaw turns from a towards b. */
const BASES: Record<UpDirection, { a: vec3; b: vec3; up: vec3 }> = {
  '+z': { a: [1, 0, 0], b: [0, 1, 0], up: [0, 0, 1] },
  '+y': { a: [0, 0, 1], b: [1, 0, 0], up: [0, 1, 0] },
  '-y': { a: [1, 0, 0], b: [0, 0, 1], up: [0, -1, 0] },
  '-z': { a: [0, 1, 0], b: [1, 0, 0], up: [0, 0, -1] },
};


const MAX_PITCH = (89 * Math.PI) / 180;

export class OrbitCamera {
  up: UpDirection = '+z';
  target: vec3 = vec3.fromValues(0, 0, 0);
  /** Scene radius: scales zoom limits and clip planes. */
  radius = 1;
  distance = 3;
  yaw = (-50 * Math.PI) / 180;
  pitch = (20 * Math.PI) / 180;
  /** Vertical field of view in radians. */
  fovY = (40 * Math.PI) / 180;
  aspect = 1;

  readonly view = mat4.create() as Float32Array;
  readonly projection = mat4.create() as Float32Array;
  readonly viewProjection = mat4.create() as Float32Array;
  private readonly eye = vec3.create();

  /** Frames a bounding box: target at its centre, distance so the bounding sphere fits the view. */
  frame(min: ArrayLike<number>, max: ArrayLike<number>, up: UpDirection): void {
    this.up = up;
    vec3.set(this.target, (min[0]! + max[0]!) / 2, (min[1]! + max[1]!) / 2, (min[2]! + max[2]!) / 2);
    this.radius = Math.max(1e-6, Math.hypot(max[0]! - min[0]!, max[1]! - min[1]!, max[2]! - min[2]!) / 2);
    this.distance = this.radius / Math.tan(this.fovY / 2);
    this.yaw = (-50 * Math.PI) / 180;
    this.pitch = (20 * Math.PI) / 180;
  }

  /** Near plane; also the depth below which the sorter drops splats. */
  get near(): number {
    return 0.01 * this.radius;
  }

  orbit(dYaw: number, dPitch: number): void {
    this.yaw += dYaw;
    this.pitch = Math.max(-MAX_PITCH, Math.min(MAX_PITCH, this.pitch + dPitch));
  }

  zoom(factor: number): void {
    this.distance = Math.max(0.05 * this.radius, Math.min(50 * this.radius, this.distance * factor));
  }

  /** Recomputes view, projection and their product from the current parameters. */
  update(): void {
    const { a, b, up } = BASES[this.up];
    const cp = Math.cos(this.pitch);
    const e = this.eye;
    for (let i = 0; i < 3; i++) {
      e[i] = this.target[i]! + this.distance * (cp * Math.cos(this.yaw) * a[i]! + cp * Math.sin(this.yaw) * b[i]! + Math.sin(this.pitch) * up[i]!);
    }
    mat4.lookAt(this.view, e, this.target, up);
    mat4.perspectiveZO(this.projection, this.fovY, this.aspect, this.near, this.distance + 4 * this.radius);
    mat4.multiply(this.viewProjection, this.projection, this.view);
  }
}
