// The dynamic render scale's controller (src/viewer/render-scale.ts), driven by synthetic frame times: it steps down
// under slow frames and up under fast ones, keeps to its floor and ceiling, and settles instead of oscillating on
// noisy signals near either threshold, including frame costs that do not follow the pixel count.
import { describe, expect, it } from 'vitest';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import {
  DEFAULT_MINIMUM_SCALE,
  FAST_FACTOR,
  FAST_FRAMES,
  RenderScaleController,
  SETTLE_FRAMES,
  SLOW_FACTOR,
  SLOW_FRAMES,
  TARGET_FRAME_MS,
  clampMinimumScale,
  stepDown,
  stepUp,
  type RenderScaleChange,
} from '../../src/viewer/render-scale.ts';

/** Feeds `frames` samples from `frameMs(scale, i)`; returns the changes in order. */
function run(
  c: RenderScaleController,
  frames: number,
  frameMs: (scale: number, i: number) => number,
): RenderScaleChange[] {
  const changes: RenderScaleChange[] = [];
  for (let i = 0; i < frames; i++) {
    const change = c.sample(frameMs(c.scale, i));
    if (change) changes.push(change);
  }
  return changes;
}

/** How often the direction of the changes flips (down then up, or up then down). */
function reversals(changes: RenderScaleChange[]): number {
  let n = 0;
  for (let i = 1; i < changes.length; i++) {
    if (Math.sign(changes[i].scale - changes[i].previous) !== Math.sign(changes[i - 1].scale - changes[i - 1].previous))
      n++;
  }
  return n;
}

const T = TARGET_FRAME_MS;

describe('the steps and the floor', () => {
  it('steps by 0.8 down to the floor and by 1/0.8 up to 1, snapping onto either instead of leaving a sliver', () => {
    expect(stepDown(1, 0.5)).toBe(0.8);
    expect(stepDown(0.8, 0.5)).toBeCloseTo(0.64, 12);
    expect(stepDown(0.64, 0.5)).toBe(0.5); // 0.512 would be 2 % above the floor
    expect(stepDown(0.5, 0.5)).toBe(0.5);
    expect(stepDown(0.3, 0.25)).toBe(0.25);
    expect(stepUp(0.5)).toBeCloseTo(0.625, 12);
    expect(stepUp(0.625)).toBeCloseTo(0.78125, 12);
    expect(stepUp(0.78125)).toBe(1); // 0.977 would be 2 % below 1
    expect(stepUp(1)).toBe(1);
  });

  it('clamps the floor to [0.25, 1]; a non-number gives the default 0.5', () => {
    expect(clampMinimumScale(0.1)).toBe(0.25);
    expect(clampMinimumScale(3)).toBe(1);
    expect(clampMinimumScale(Number.NaN)).toBe(DEFAULT_MINIMUM_SCALE);
    expect(clampMinimumScale(0.7)).toBe(0.7);
  });
});

describe('RenderScaleController', () => {
  it('steps down after SLOW_FRAMES slow frames, one rung at a time, and stops at the floor', () => {
    const c = new RenderScaleController();
    // 100 ms whatever the scale: the smoothed time stays above 1.25 × target.
    const changes = run(c, 200, () => 100);
    expect(changes.map((x) => x.scale)).toEqual([0.8, 0.8 * 0.8, 0.5]);
    expect(changes.every((x) => x.reason === 'slow-frames')).toBe(true);
    expect(c.scale).toBe(0.5);
    // The first change comes after exactly SLOW_FRAMES samples; later ones also wait out SETTLE_FRAMES.
    const d = new RenderScaleController();
    for (let i = 0; i < SLOW_FRAMES - 1; i++) expect(d.sample(100)).toBeNull();
    expect(d.sample(100)?.scale).toBe(0.8);
    for (let i = 0; i < SETTLE_FRAMES + SLOW_FRAMES - 1; i++) expect(d.sample(100)).toBeNull();
    expect(d.sample(100)?.scale).toBeCloseTo(0.64, 12);
  });

  it('keeps a higher floor (minimumScale 0.7) and none at 1', () => {
    const c = new RenderScaleController({ minimumScale: 0.7 });
    run(c, 300, () => 200);
    expect(c.scale).toBe(0.7);
    const off = new RenderScaleController({ minimumScale: 1 });
    expect(run(off, 300, () => 200)).toEqual([]);
    expect(off.scale).toBe(1);
  });

  it('steps back up to 1 (never above) once frames are fast for FAST_FRAMES frames', () => {
    const c = new RenderScaleController();
    run(c, 200, () => 100);
    expect(c.scale).toBe(0.5);
    const up = run(c, 1000, () => 10);
    expect(up.map((x) => x.scale)).toEqual([0.5 / 0.8, 0.5 / 0.8 / 0.8, 1]);
    expect(up.every((x) => x.reason === 'headroom')).toBe(true);
    expect(c.scale).toBe(1);
    // A fast run shorter than FAST_FRAMES changes nothing.
    const d = new RenderScaleController();
    run(d, 50, () => 100);
    const before = d.scale;
    expect(run(d, FAST_FRAMES - 1, () => 5)).toEqual([]);
    expect(d.scale).toBe(before);
  });

  it('holds between the thresholds', () => {
    const c = new RenderScaleController();
    expect(run(c, 2000, () => T)).toEqual([]);
    expect(run(c, 2000, () => 0.95 * SLOW_FACTOR * T)).toEqual([]);
    expect(run(c, 2000, () => 1.05 * FAST_FACTOR * T)).toEqual([]);
  });

  it('does not oscillate on noisy frame times around the slow threshold (cost ∝ pixels)', () => {
    const rng = mulberry32(9);
    // At scale 1 the frame costs right at the slow threshold, ±30 % noise; the cost follows scale².
    const c = new RenderScaleController();
    const changes = run(c, 20_000, (s) => SLOW_FACTOR * T * s * s * (0.7 + 0.6 * rng()));
    expect(changes.length).toBeGreaterThan(0); // the noise's slow half does push it down …
    expect(reversals(changes)).toBe(0); // … and it never comes back up to be pushed down again
  });

  it('does not oscillate on noisy frame times around the fast threshold', () => {
    const rng = mulberry32(10);
    const c = new RenderScaleController();
    run(c, 200, () => 100); // at the floor
    // At the floor the frame costs right at the fast threshold, ±30 %; one step up costs 1/0.8² more.
    const base = (FAST_FACTOR * T) / (0.5 * 0.5);
    const changes = run(c, 20_000, (s) => base * s * s * (0.7 + 0.6 * rng()));
    expect(reversals(changes)).toBe(0);
  });

  it('backs off when a step up does not hold (a cost that ignores the pixel count)', () => {
    // Fast at the floor, slow at any higher scale (a sort, say, that runs only above a resolution): each step up is
    // undone at once; the wait before the next one doubles, so the flips thin out instead of repeating every second.
    const c = new RenderScaleController({ minimumScale: 0.8 });
    const changes = run(c, 10_000, (s) => (s < 0.9 ? 5 : 100));
    const ups = changes.filter((x) => x.reason === 'headroom').length;
    // Without the back-off: one up per FAST_FRAMES + SLOW_FRAMES + settling ≈ 40 frames, ~250 in 10 000 frames.
    expect(ups).toBeLessThan(10_000 / (FAST_FRAMES * 8) + 3);
    expect(c.scale === 0.8 || c.scale === 1).toBe(true);
  });

  it('raising the floor above the current scale moves it up at once (minimum-changed); lowering keeps it', () => {
    const c = new RenderScaleController();
    run(c, 200, () => 100);
    expect(c.scale).toBe(0.5);
    expect(c.setMinimumScale(0.75)).toEqual({ reason: 'minimum-changed', scale: 0.75, previous: 0.5 });
    expect(c.minimumScale).toBe(0.75);
    expect(c.setMinimumScale(0.75)).toBeNull();
    expect(c.setMinimumScale(0.25)).toBeNull();
    expect(c.scale).toBe(0.75);
    expect(c.minimumScale).toBe(0.25);
    // And the lower floor is reachable from there.
    run(c, 500, () => 500);
    expect(c.scale).toBe(0.25);
  });

  it('ignores non-finite and negative samples, and rejects a bad target', () => {
    const c = new RenderScaleController();
    for (let i = 0; i < 100; i++) expect(c.sample(i % 2 ? Number.NaN : -5)).toBeNull();
    expect(c.sample(Number.POSITIVE_INFINITY)).toBeNull();
    expect(c.smoothedFrameMs).toBeNull();
    expect(() => new RenderScaleController({ targetFrameMs: 0 })).toThrow(RangeError);
  });
});

describe('the target frame time', () => {
  it('scales both thresholds: 100 ms frames are slow for a 33 ms target, fast for a 200 ms one', () => {
    const c = new RenderScaleController({ targetFrameMs: 200, minimumScale: 0.5 });
    expect(run(c, 500, () => 300).at(-1)?.scale).toBe(0.5); // 300 > 1.25 × 200
    c.setTargetFrameMs(1000);
    expect(c.targetFrameMs).toBe(1000);
    expect(run(c, 500, () => 300).map((x) => x.reason)).toEqual(['headroom', 'headroom', 'headroom']); // 300 < 600
    expect(c.scale).toBe(1);
    expect(() => c.setTargetFrameMs(Number.NaN)).toThrow(RangeError);
    expect(() => c.setTargetFrameMs(-1)).toThrow(RangeError);
    expect(c.targetFrameMs).toBe(1000);
  });
});
