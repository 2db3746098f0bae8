import { RelightError } from '../errors.ts';

/**
 * How long after a recovery from a lost GPU device another loss still counts as "in a row", ms. iOS drops a tab's
 * device under memory pressure; once it came back and stayed for this long, a later loss is a new incident and is
 * recovered from again. One sooner (or during the recovery itself) means the device cannot hold the scene: the view
 * stops with a fatal 'device-lost' rather than reloading in a loop.
 */
export const DEVICE_LOSS_WINDOW_MS = 30_000;

/** Whether a device loss is recovered from or ends the view, by when the last one was and how it ended. */
export class DeviceLossStreak {
  /** A recovery is under way (lost, not yet back on a new device). */
  private recovering = false;
  /** When the last recovery came back (performance.now()), or -Infinity. */
  private recoveredAt = Number.NEGATIVE_INFINITY;

  constructor(readonly windowMs: number = DEVICE_LOSS_WINDOW_MS) {
    if (!(windowMs >= 0)) throw new RangeError(`DeviceLossStreak: windowMs must be ≥ 0, got ${windowMs}`);
  }

  /** A loss at `now`: 'recover' (a recovery starts) or 'fatal' (the second in a row). */
  lost(now: number): 'recover' | 'fatal' {
    if (this.recovering || now - this.recoveredAt < this.windowMs) {
      this.recovering = false;
      return 'fatal';
    }
    this.recovering = true;
    return 'recover';
  }

  /** The recovery came back at `now`: the window starts. */
  recovered(now: number): void {
    if (!this.recovering) return;
    this.recovering = false;
    this.recoveredAt = now;
  }

  /** The page started over (a new load after a failure, say): the next loss is a first one again. */
  reset(): void {
    this.recovering = false;
    this.recoveredAt = Number.NEGATIVE_INFINITY;
  }
}

/** How long a failed read waits for the device's `lost` promise before it is taken for a failure of its own, ms. */
const LOST_SETTLE_MS = 2_000;

/**
 * Whether a GPU read that failed with `error` (a mapAsync that rejected) failed because `device` was lost: WebGPU
 * rejects a pending map with an AbortError when its device goes, and resolves `device.lost` around the same time.
 */
export async function lostDuring(device: GPUDevice, error: unknown): Promise<boolean> {
  if ((error as { name?: unknown } | null)?.name !== 'AbortError') return false;
  let timer: ReturnType<typeof setTimeout> | undefined;
  const settle = new Promise<false>((resolve) => (timer = setTimeout(() => resolve(false), LOST_SETTLE_MS)));
  try {
    return await Promise.race([device.lost.then(() => true as const), settle]);
  } finally {
    clearTimeout(timer);
  }
}

/** The typed error for a read back from a frame that the loss of its device cut off. */
export function readCutOff(what: string): RelightError {
  return new RelightError('device-lost', `${what}: the GPU device was lost during the read`);
}
