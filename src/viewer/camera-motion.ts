import type { Vec3 } from './camera-orbit.ts';

/**
 * The camera's smooth approach to its goal, in the manner of model-viewer's `interpolation-decay`: each term follows a
 * critically damped spring, x'' + 2ωx' + ω²x = 0 about the goal with ω = 1 / decay. The step is the ODE's exact
 * solution, so one 50 ms step lands where three 16.7 ms steps do (frame-rate independent), and from rest the approach
 * never overshoots. A term within `SETTLE` of its goal (relative to its scale), and slow, snaps onto it.
 */
export interface CameraPose {
  readonly theta: number;
  readonly phi: number;
  readonly radius: number;
  readonly target: Vec3;
  readonly fovDeg: number;
}

/** Relative distance (and distance per decay time) below which a term is at its goal. */
const SETTLE = 1e-4;

/** One damped term: its value and velocity (per ms). */
export class Damper {
  value: number;
  velocity = 0;

  constructor(value: number) {
    this.value = value;
  }

  /** Advances `dtMs` towards `goal` with decay time `decayMs`; `scale` sets the settling tolerance. Returns the value. */
  step(goal: number, dtMs: number, decayMs: number, scale: number): number {
    if (decayMs <= 0 || !Number.isFinite(this.value)) return this.jump(goal);
    if (dtMs <= 0) return this.value;
    const w = 1 / decayMs;
    const e0 = this.value - goal;
    // e(t) = (e0 + (v0 + ω e0) t) e^{-ωt};  v(t) = (v0 − ω (v0 + ω e0) t) e^{-ωt}
    const b = this.velocity + w * e0;
    const decay = Math.exp(-w * dtMs);
    const e = (e0 + b * dtMs) * decay;
    const v = (this.velocity - w * b * dtMs) * decay;
    const tolerance = SETTLE * Math.max(scale, 1e-9);
    if (Math.abs(e) < tolerance && Math.abs(v) * decayMs < tolerance) return this.jump(goal);
    this.value = goal + e;
    this.velocity = v;
    return this.value;
  }

  jump(goal: number): number {
    this.value = goal;
    this.velocity = 0;
    return goal;
  }
}

/** The pose's terms in a fixed order, and the tolerance scale of each (angles in radians, lengths by the radius). */
const TERMS = 7;

function toArray(p: CameraPose): number[] {
  return [p.theta, p.phi, p.radius, p.target[0], p.target[1], p.target[2], p.fovDeg];
}

function fromArray(a: readonly number[]): CameraPose {
  return { theta: a[0], phi: a[1], radius: a[2], target: [a[3], a[4], a[5]], fovDeg: a[6] };
}

/** The camera on its way to a goal pose. */
export class CameraMotion {
  private readonly dampers: Damper[];
  private goalTerms: number[];

  constructor(pose: CameraPose) {
    this.goalTerms = toArray(pose);
    this.dampers = this.goalTerms.map((v) => new Damper(v));
  }

  get current(): CameraPose {
    return fromArray(this.dampers.map((d) => d.value));
  }

  get goal(): CameraPose {
    return fromArray(this.goalTerms);
  }

  /** Whether the current pose is still on its way. */
  get moving(): boolean {
    return this.dampers.some((d, i) => d.value !== this.goalTerms[i] || d.velocity !== 0);
  }

  setGoal(goal: CameraPose): void {
    this.goalTerms = toArray(goal);
  }

  /** Moves goal and current pose together (a drag that follows the finger). */
  setDirect(pose: CameraPose): void {
    this.goalTerms = toArray(pose);
    this.jump();
  }

  /** Moves the goal to `goal` and the current pose by the same change (a drag that follows the finger mid-approach). */
  shiftTo(goal: CameraPose): void {
    const next = toArray(goal);
    this.dampers.forEach((d, i) => {
      d.value += next[i] - this.goalTerms[i];
    });
    this.goalTerms = next;
  }

  /** The current pose takes the goal at once. */
  jump(): void {
    this.dampers.forEach((d, i) => d.jump(this.goalTerms[i]));
  }

  /** Advances the approach by `dtMs`; returns whether the pose changed. */
  step(dtMs: number, decayMs: number): boolean {
    if (!this.moving || (dtMs <= 0 && decayMs > 0)) return false;
    const lengthScale = Math.max(1e-6, Math.abs(this.goalTerms[2]));
    const scales = [1, 1, lengthScale, lengthScale, lengthScale, lengthScale, 1];
    for (let i = 0; i < TERMS; i++) this.dampers[i].step(this.goalTerms[i], dtMs, decayMs, scales[i]);
    return true;
  }
}
