/**
 * Dynamic render scale: the share of the device pixel ratio a view renders at, stepped down on slow frames and back
 * up when there is headroom, from a stream of frame times. No DOM: the element feeds it the interval between
 * consecutive animation frames while the view animates, and applies its scale to the canvas's backing size. (The
 * element's device is Safari-like, with no optional features, so it has no GPU timestamp queries to read; a host
 * whose device has them may feed GPU frame times to `sample` instead.)
 *
 * Hysteresis, so that it settles instead of oscillating: it steps down when the smoothed frame time stays above
 * SLOW_FACTOR × target for SLOW_FRAMES frames, and up only when it stays below FAST_FACTOR × target for FAST_FRAMES
 * frames. The pixel count goes with scale², so one step up multiplies a frame's pixel work by 1/STEP²; with
 * FAST_FACTOR / STEP² (0.6 / 0.64 ≈ 0.94) below SLOW_FACTOR (1.25), a step up can never by itself land above the
 * slow threshold. Where it does anyway (work that does not follow the pixel count), the next step up waits twice as
 * long, up to MAX_BACKOFF times. After every change the first SETTLE_FRAMES samples are dropped (the resize frame
 * and the one after it pay for new targets) and the average starts again.
 */

/** The frame time aimed at, ms: 30 frames a second (a measured rAF interval cannot show headroom below vsync). */
export const TARGET_FRAME_MS = 1000 / 30;
/** Step down when the smoothed frame time exceeds this × target (below 24 fps) … */
export const SLOW_FACTOR = 1.25;
/** … for this many frames in a row. */
export const SLOW_FRAMES = 6;
/** Step up when the smoothed frame time stays below this × target (50 fps: the display's vsync at 60 Hz) … */
export const FAST_FACTOR = 0.6;
/** … for this many frames in a row (half a second at 60 fps). */
export const FAST_FRAMES = 30;
/** One step multiplies the scale by this (0.64 × the pixels), or divides it when going up. */
export const STEP = 0.8;
/** Weight of a new sample in the exponential average. */
export const SMOOTHING = 0.25;
/** Samples ignored after a change. */
export const SETTLE_FRAMES = 2;
/** A step up undone by a step down doubles the wait for the next one, up to this many times FAST_FRAMES. */
export const MAX_BACKOFF = 8;
/** The lowest scale by default: half the device pixel ratio (model-viewer's default floor too). */
export const DEFAULT_MINIMUM_SCALE = 0.5;
/** The lowest scale one may ask for: a quarter of the device pixel ratio (model-viewer's lowest step). */
export const LOWEST_MINIMUM_SCALE = 0.25;

export type RenderScaleReason = 'slow-frames' | 'headroom' | 'minimum-changed';

export interface RenderScaleChange {
  readonly reason: RenderScaleReason;
  /** The new scale, a share of the device pixel ratio in [minimum, 1]. */
  readonly scale: number;
  /** The one before. */
  readonly previous: number;
}

export interface RenderScaleSettings {
  readonly targetFrameMs: number;
  readonly minimumScale: number;
}

/** A minimum scale in [LOWEST_MINIMUM_SCALE, 1] (NaN and other non-numbers give the default). */
export function clampMinimumScale(value: number): number {
  if (!Number.isFinite(value)) return DEFAULT_MINIMUM_SCALE;
  return Math.min(1, Math.max(LOWEST_MINIMUM_SCALE, value));
}

/** Steps closer than this share of a step to the floor or to 1 snap onto it, so that no step is a sliver. */
const SNAP = (1 - STEP) / 2;

/** One step down from `scale`: × STEP, never below `minimum` (snapping onto it when within a sliver). */
export function stepDown(scale: number, minimum: number): number {
  const next = scale * STEP;
  return next < minimum * (1 + SNAP) ? minimum : next;
}

/** One step up from `scale`: ÷ STEP, never above 1 (snapping onto it when within a sliver). */
export function stepUp(scale: number): number {
  const next = scale / STEP;
  return next > 1 - SNAP ? 1 : next;
}

function isValidTarget(ms: number): boolean {
  return typeof ms === 'number' && Number.isFinite(ms) && ms > 0;
}

export class RenderScaleController {
  private target: number;
  private minimum: number;
  private current = 1;
  private smoothed: number | null = null;
  private slowRun = 0;
  private fastRun = 0;
  private settle = 0;
  private backoff = 1;
  private lastChange: RenderScaleReason | null = null;

  constructor(settings: Partial<RenderScaleSettings> = {}) {
    const target = settings.targetFrameMs ?? TARGET_FRAME_MS;
    if (!isValidTarget(target)) throw new RangeError(`targetFrameMs must be a finite number > 0, got ${target}`);
    this.target = target;
    this.minimum = clampMinimumScale(settings.minimumScale ?? DEFAULT_MINIMUM_SCALE);
  }

  /** The current scale: a share of the device pixel ratio, in [minimumScale, 1]. */
  get scale(): number {
    return this.current;
  }

  get minimumScale(): number {
    return this.minimum;
  }

  get targetFrameMs(): number {
    return this.target;
  }

  /** Changes the frame time aimed at (a non-finite or non-positive value is refused); starts the average again. */
  setTargetFrameMs(targetFrameMs: number): void {
    if (!isValidTarget(targetFrameMs))
      throw new RangeError(`targetFrameMs must be a finite number > 0, got ${targetFrameMs}`);
    if (targetFrameMs === this.target) return;
    this.target = targetFrameMs;
    this.restart();
  }

  /** The smoothed frame time, ms (null until a sample since the last change). */
  get smoothedFrameMs(): number | null {
    return this.smoothed;
  }

  /** Changes the floor (clamped to [0.25, 1]); returns a change when the current scale was below the new floor. */
  setMinimumScale(minimumScale: number): RenderScaleChange | null {
    this.minimum = clampMinimumScale(minimumScale);
    if (this.current >= this.minimum) return null;
    const previous = this.current;
    this.current = this.minimum;
    this.restart();
    return { reason: 'minimum-changed', scale: this.current, previous };
  }

  /**
   * One frame's duration in ms (the interval between two consecutive animation frames, or a GPU time); returns the
   * change it caused, if any. Non-finite or negative samples are ignored.
   */
  sample(frameMs: number): RenderScaleChange | null {
    if (!Number.isFinite(frameMs) || frameMs < 0) return null;
    if (this.settle > 0) {
      this.settle--;
      return null;
    }
    this.smoothed = this.smoothed === null ? frameMs : this.smoothed + SMOOTHING * (frameMs - this.smoothed);
    if (this.smoothed > SLOW_FACTOR * this.target) {
      this.slowRun++;
      this.fastRun = 0;
    } else if (this.smoothed < FAST_FACTOR * this.target) {
      this.fastRun++;
      this.slowRun = 0;
    } else {
      this.slowRun = 0;
      this.fastRun = 0;
    }
    if (this.slowRun >= SLOW_FRAMES && this.current > this.minimum) {
      // A step up that only led back here: wait longer before the next one.
      if (this.lastChange === 'headroom') this.backoff = Math.min(MAX_BACKOFF, this.backoff * 2);
      return this.change(stepDown(this.current, this.minimum), 'slow-frames');
    }
    if (this.fastRun >= FAST_FRAMES * this.backoff && this.current < 1)
      return this.change(stepUp(this.current), 'headroom');
    return null;
  }

  /** Forgets the average (after a pause in the animation: the next interval is no frame time). */
  restart(): void {
    this.smoothed = null;
    this.slowRun = 0;
    this.fastRun = 0;
    this.settle = 0;
  }

  private change(scale: number, reason: RenderScaleReason): RenderScaleChange {
    const previous = this.current;
    this.current = scale;
    this.restart();
    this.settle = SETTLE_FRAMES;
    this.lastChange = reason;
    return { reason, scale, previous };
  }
}
