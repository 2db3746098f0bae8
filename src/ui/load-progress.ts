/**
 * model-viewer's `totalProgress` for one load: 0 at its start, never falling, 1 when it ends (loaded or failed).
 * Bytes read carry it to DOWNLOAD_SHARE; the decode, upload and first sort after the last byte are the rest, done
 * at `load`. Without a Content-Length the download part approaches DOWNLOAD_SHARE as the bytes grow.
 */
export const DOWNLOAD_SHARE = 0.9;
/** Bytes at which a download of unknown size counts as half done. */
export const UNKNOWN_SIZE_HALF_BYTES = 4 * 1024 * 1024;

export class LoadProgress {
  private value = 0;

  /** A new load starts at 0. */
  reset(): void {
    this.value = 0;
  }

  /** The progress after `loadedBytes` of `totalBytes` (null: unknown) have arrived. */
  bytes(loadedBytes: number, totalBytes: number | null): number {
    const fraction =
      totalBytes && totalBytes > 0
        ? Math.min(1, loadedBytes / totalBytes)
        : loadedBytes / (loadedBytes + UNKNOWN_SIZE_HALF_BYTES);
    this.value = Math.max(this.value, DOWNLOAD_SHARE * fraction);
    return this.value;
  }

  /** The load ended (the scene is on the GPU, or it failed). */
  done(): number {
    this.value = 1;
    return this.value;
  }

  get current(): number {
    return this.value;
  }
}
