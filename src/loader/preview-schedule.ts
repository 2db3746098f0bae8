/** First preview no sooner than this after the load starts; later ones at least PREVIEW_MIN_INTERVAL_MS apart and PREVIEW_GROWTH× the splats. */
export const PREVIEW_FIRST_MS = 100;
export const PREVIEW_MIN_INTERVAL_MS = 300;
export const PREVIEW_GROWTH = 2;
/** Fraction of a known-size file past which no preview is sent. */
export const PREVIEW_LAST_FRACTION = 0.9;

/**
 * When the worker sends a preview of the splats read so far (a PLY streaming in): soon after the first rows, then
 * each time the count has at least doubled and some time has passed, and not once the end is near, when the final
 * scene is about to replace it. Each preview costs a copy, an upload and a sort of what has arrived; doubling keeps
 * their total under twice the final scene's.
 */
export class PreviewSchedule {
  private readonly start: number;
  private lastTime = -Infinity;
  private lastRows = 0;

  constructor(now: number) {
    this.start = now;
  }

  /** True when a preview of `rows` splats should be sent now; records it as sent. */
  take(now: number, rows: number, loadedBytes: number, totalBytes: number | null): boolean {
    if (rows === 0 || now - this.start < PREVIEW_FIRST_MS) return false;
    if (totalBytes !== null && loadedBytes >= PREVIEW_LAST_FRACTION * totalBytes) return false;
    if (this.lastRows > 0 && (rows < PREVIEW_GROWTH * this.lastRows || now - this.lastTime < PREVIEW_MIN_INTERVAL_MS))
      return false;
    this.lastRows = rows;
    this.lastTime = now;
    return true;
  }
}
