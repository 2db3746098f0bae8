import { RelightError } from '../viewer/index.ts';

/**
 * model-viewer's keyframe paths (its `Path`), the form `interact()`'s fingers and the interaction prompt's wiggle are
 * written in: a value that starts at `initialValue` and moves to each keyframe's `value` in turn, each move taking
 * `frames` of the whole path's length (frames only weigh the moves against each other) and eased by `ease`
 * (ease-in-out quadratic unless given).
 */
export interface PathKeyframe {
  readonly frames: number;
  readonly value: number;
  /** Maps the move's progress in [0, 1] to its share of the change; easeInOutQuad unless given. */
  readonly ease?: (t: number) => number;
}

export interface Path {
  readonly initialValue: number;
  readonly keyframes: readonly PathKeyframe[];
}

/** Quadratic ease in and out: slow at both ends of a move, model-viewer's default. */
export function easeInOutQuad(t: number): number {
  return t < 0.5 ? 2 * t * t : -1 + (4 - 2 * t) * t;
}

/** Throws 'bad-option' naming `name` unless `path` is a Path of finite values and frames ≥ 0. */
export function checkPath(path: unknown, name: string): asserts path is Path {
  const p = path as Path | null;
  const finite = (v: unknown) => typeof v === 'number' && Number.isFinite(v);
  const ok =
    typeof p === 'object' &&
    p !== null &&
    finite(p.initialValue) &&
    Array.isArray(p.keyframes) &&
    p.keyframes.every(
      (k) =>
        typeof k === 'object' &&
        k !== null &&
        finite(k.value) &&
        finite(k.frames) &&
        k.frames >= 0 &&
        (k.ease === undefined || typeof k.ease === 'function'),
    );
  if (!ok)
    throw new RelightError(
      'bad-option',
      `${name}: expected { initialValue: number, keyframes: [{ frames: number ≥ 0, value: number, ease? }] }`,
    );
}

/** The path's value at `t` in [0, 1] of its length (clamped). */
export function pathAt(path: Path, t: number): number {
  const total = path.keyframes.reduce((sum, k) => sum + k.frames, 0);
  const time = Math.min(1, Math.max(0, t)) * total;
  let from = path.initialValue;
  let start = 0;
  for (const k of path.keyframes) {
    const end = start + k.frames;
    if (k.frames > 0 && time <= end)
      return from + (k.value - from) * (k.ease ?? easeInOutQuad)((time - start) / k.frames);
    from = k.value;
    start = end;
  }
  return from;
}
