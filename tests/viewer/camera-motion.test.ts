// The camera's approach to its goal (interpolation-decay): a critically damped spring, stepped exactly, so it
// converges without overshoot and lands in the same place whatever the frame rate.
import { describe, expect, it } from 'vitest';
import { CameraMotion, Damper, type CameraPose } from '../../src/viewer/camera-motion.ts';

const start: CameraPose = { theta: 0, phi: 1.2, radius: 4, target: [0, 0, 0], fovDeg: 30 };
const goal: CameraPose = { theta: 1, phi: 0.8, radius: 2, target: [0.5, -0.25, 1], fovDeg: 40 };

/** Steps a motion at `hz` for `ms`, recording θ at every step. */
function run(motion: CameraMotion, hz: number, ms: number, decay = 50): number[] {
  const dt = 1000 / hz;
  const thetas: number[] = [];
  for (let t = 0; t < ms - 1e-9; t += dt) {
    motion.step(dt, decay);
    thetas.push(motion.current.theta);
  }
  return thetas;
}

describe('camera motion (interpolation-decay)', () => {
  it('follows the closed form of a critically damped spring from rest', () => {
    // Re-derived here: from rest at e0, e(t) = e0 (1 + ωt) e^{-ωt}, ω = 1 / decay.
    const d = new Damper(1);
    const decay = 50;
    for (const t of [10, 40, 100]) {
      const fresh = new Damper(1);
      fresh.step(0, t, decay, 1);
      const w = 1 / decay;
      expect(fresh.value).toBeCloseTo((1 + w * t) * Math.exp(-w * t), 12);
    }
    d.step(0, 0, decay, 1);
    expect(d.value).toBe(1);
  });

  it('converges to the goal, monotonically (no overshoot) in every term', () => {
    const motion = new CameraMotion(start);
    motion.setGoal(goal);
    expect(motion.moving).toBe(true);
    const before = motion.current;
    let last = motion.current;
    for (let i = 0; i < 200 && motion.moving; i++) {
      motion.step(1000 / 60, 50);
      const now = motion.current;
      // Each term moves towards its goal and never past it.
      const pairs: [number, number, number, number][] = [
        [last.theta, now.theta, goal.theta, before.theta],
        [last.phi, now.phi, goal.phi, before.phi],
        [last.radius, now.radius, goal.radius, before.radius],
        [last.fovDeg, now.fovDeg, goal.fovDeg, before.fovDeg],
        [last.target[0], now.target[0], goal.target[0], before.target[0]],
      ];
      for (const [a, b, g, s] of pairs) {
        const dir = Math.sign(g - s);
        expect((b - a) * dir).toBeGreaterThanOrEqual(0);
        expect((g - b) * dir).toBeGreaterThanOrEqual(0);
      }
      last = now;
    }
    expect(motion.moving).toBe(false);
    expect(motion.current).toEqual(goal);
  });

  it('takes several frames at the default 50 ms, halfway after about 84 ms', () => {
    const motion = new CameraMotion(start);
    motion.setGoal(goal);
    const thetas = run(motion, 60, 1000);
    // (1 + x) e^{-x} = 0.5 at x ≈ 1.678: 84 ms at ω = 1/50 ms.
    const half = thetas.findIndex((t) => t >= 0.5);
    expect(half).toBeGreaterThanOrEqual(4);
    expect(half).toBeLessThanOrEqual(5);
    expect(thetas[0]).toBeLessThan(0.1);
    expect(thetas.at(-1)).toBe(1);
  });

  it('is frame-rate independent: 60 Hz and 20 Hz ticks agree at common times', () => {
    const fast = new CameraMotion(start),
      slow = new CameraMotion(start);
    fast.setGoal(goal);
    slow.setGoal(goal);
    const at60 = run(fast, 60, 300);
    const at20 = run(slow, 20, 300);
    // Every third 60 Hz step is a 20 Hz step's time.
    for (let i = 0; i < at20.length; i++) expect(at60[3 * i + 2]).toBeCloseTo(at20[i], 10);
  });

  it('keeps its velocity when the goal moves mid-way, and stays smooth', () => {
    const motion = new CameraMotion(start);
    motion.setGoal(goal);
    run(motion, 60, 50);
    const mid = motion.current.theta;
    motion.setGoal({ ...goal, theta: 2 });
    motion.step(1000 / 60, 50);
    // Still moving the same way, by less than the whole remaining distance.
    expect(motion.current.theta).toBeGreaterThan(mid);
    expect(motion.current.theta).toBeLessThan(2);
  });

  it('jump() takes the goal at once; shiftTo() moves goal and camera together', () => {
    const motion = new CameraMotion(start);
    motion.setGoal(goal);
    motion.step(16, 50);
    motion.jump();
    expect(motion.current).toEqual(goal);
    expect(motion.moving).toBe(false);
    motion.setGoal({ ...goal, theta: 2 });
    motion.step(16, 50);
    const lag = 2 - motion.current.theta;
    motion.shiftTo({ ...motion.goal, theta: 2.5 });
    expect(motion.goal.theta).toBe(2.5);
    expect(2.5 - motion.current.theta).toBeCloseTo(lag, 12);
  });

  it('an interpolation-decay of 0 jumps', () => {
    const motion = new CameraMotion(start);
    motion.setGoal(goal);
    motion.step(16, 0);
    expect(motion.current).toEqual(goal);
  });
});
