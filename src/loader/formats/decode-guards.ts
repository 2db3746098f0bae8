import { RelightError } from '../../errors.ts';
import { DEFAULT_MAX_SPLATS } from '../ply-parser.ts';
import type { DroppedCounts } from '../splat-cloud.ts';
import type { FormatDecodeOptions } from './splat-format.ts';

/** The one message every reader gives when a newer load cancels it, whatever it was decoding. */
export function throwIfAborted(signal: AbortSignal | undefined): void {
  if (signal?.aborted) throw new RelightError('aborted', 'load cancelled by a newer request');
}

/** The reader's splat budget: `maxSplats` (a positive integer) or DEFAULT_MAX_SPLATS; checked before any work. */
export function maxSplatsOf(options: FormatDecodeOptions): number {
  const max = options.maxSplats ?? DEFAULT_MAX_SPLATS;
  if (!(Number.isInteger(max) && max >= 1)) {
    throw new RelightError('bad-option', `maxSplats must be a positive integer, got ${max}`);
  }
  return max;
}

/** The error for a file whose every splat was dropped (non-finite values, zero quaternions). */
export function noUsableSplats(format: string, dropped: DroppedCounts): RelightError {
  return new RelightError(
    'format-malformed',
    `${format} has no usable splats (${dropped.nan} non-finite, ${dropped.zeroQuaternion} zero quaternions dropped)`,
  );
}
