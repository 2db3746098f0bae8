import { RelightError } from '../errors.ts';

/** Where the bytes come from: chunks as they arrive, and the total size when known. */
export interface ByteSource {
  /** Total size when known (Content-Length, file size). */
  readonly totalBytes: number | null;
  readonly chunks: AsyncIterable<Uint8Array>;
}

/** Splits an in-memory file into chunks, so tests and the worker's `bytes` source share the streaming path. */
export async function* chunksOf(bytes: Uint8Array, chunkSize = 1 << 20): AsyncIterable<Uint8Array> {
  for (let i = 0; i < bytes.length; i += chunkSize) yield bytes.subarray(i, Math.min(bytes.length, i + chunkSize));
}

/**
 * A reader that stops with at most this many bytes of the body left reads them to the end instead of cancelling: a cancelled body is logged as a failed request (`net::ERR_ABORTED`) by browsers' network
 * panels and by shops' monitoring, though the load succeeded. Parsers stop as soon as they have what they need,
 * usually with nothing or a short tail left; a long tail (data after a PLY's vertices) is still cancelled.
 */
export const DRAIN_LIMIT_BYTES = 1 << 20;

/** Streams a fetch response body; Content-Length counts only when the body is not content-encoded. */
export async function fetchSource(url: string, init: RequestInit): Promise<ByteSource> {
  let response: Response;
  try {
    response = await fetch(url, init);
  } catch (e) {
    if (init.signal?.aborted) throw new RelightError('aborted', 'load cancelled by a newer request');
    throw new RelightError('fetch-failed', `cannot fetch ${url}: ${e instanceof Error ? e.message : String(e)}`);
  }
  if (!response.ok || !response.body) {
    throw new RelightError('fetch-failed', `cannot fetch ${url}: HTTP ${response.status}`);
  }
  const length = Number(response.headers.get('content-length'));
  const encoded = (response.headers.get('content-encoding') ?? 'identity') !== 'identity';
  const totalBytes = Number.isFinite(length) && length > 0 && !encoded ? length : null;
  const body = response.body;
  return {
    totalBytes,
    chunks: (async function* () {
      const reader = body.getReader();
      let finished = false,
        loaded = 0;
      try {
        for (;;) {
          const { done, value } = await reader.read();
          if (done) {
            finished = true;
            return;
          }
          loaded += value.length;
          yield value;
        }
      } finally {
        // The consumer stopped early (it has what it needs, or it failed or was cancelled).
        if (!finished) {
          const tail = totalBytes === null ? null : totalBytes - loaded;
          if (init.signal?.aborted || (tail !== null && tail > DRAIN_LIMIT_BYTES))
            await reader.cancel().catch(() => undefined);
          else await drain(reader, DRAIN_LIMIT_BYTES);
        }
      }
    })(),
  };
}

/** Reads a body to its end without keeping it, cancelling once more than `limit` bytes came (an unknown length). */
async function drain(reader: ReadableStreamDefaultReader<Uint8Array>, limit: number): Promise<void> {
  let read = 0;
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) return;
      read += value.length;
      if (read > limit) {
        await reader.cancel();
        return;
      }
    }
  } catch {
    // The request was aborted or the connection dropped after the consumer had its bytes: nothing to report.
  }
}
