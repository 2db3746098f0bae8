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
  const body = response.body;
  return {
    totalBytes: Number.isFinite(length) && length > 0 && !encoded ? length : null,
    chunks: (async function* () {
      const reader = body.getReader();
      let finished = false;
      try {
        for (;;) {
          const { done, value } = await reader.read();
          if (done) {
            finished = true;
            return;
          }
          yield value;
        }
      } finally {
        // The parser may stop early (data after the vertex element): stop the download too.
        if (!finished) await reader.cancel().catch(() => undefined);
      }
    })(),
  };
}
