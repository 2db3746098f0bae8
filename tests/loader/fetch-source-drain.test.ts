// fetchSource when its reader stops early (issue 17, defect 4): a body whose rest is short is read to its end, so
// the request completes (a cancelled one is `net::ERR_ABORTED` in the browser's log); a long rest, or a load that
// was cancelled, still stops the download.
import { afterEach, describe, expect, it, vi } from 'vitest';
import { DRAIN_LIMIT_BYTES, fetchSource } from '../../src/util/byte-source.ts';

interface Served {
  /** Bytes the body handed out. */
  pulled: number;
  cancelled: boolean;
  closed: boolean;
}

/** Stubs fetch with a body of `size` bytes in `chunk`-byte pieces, with or without a Content-Length. */
function serve(size: number, chunk: number, withLength = true): Served {
  const served: Served = { pulled: 0, cancelled: false, closed: false };
  const body = new ReadableStream<Uint8Array>(
    {
      pull(controller) {
        if (served.pulled >= size) {
          served.closed = true;
          controller.close();
          return;
        }
        const n = Math.min(chunk, size - served.pulled);
        served.pulled += n;
        controller.enqueue(new Uint8Array(n));
      },
      cancel() {
        served.cancelled = true;
      },
    },
    { highWaterMark: 0 },
  );
  const headers = withLength ? { 'content-length': String(size) } : undefined;
  vi.stubGlobal('fetch', async () => new Response(body, { status: 200, headers }));
  return served;
}

/** Reads the source until `want` bytes are in, then stops, as a parser that has what it needs does. */
async function readUntil(url: string, want: number, signal?: AbortSignal): Promise<number> {
  const source = await fetchSource(url, signal ? { signal } : {});
  let got = 0;
  for await (const c of source.chunks) {
    got += c.length;
    if (got >= want) break;
  }
  return got;
}

afterEach(() => {
  vi.unstubAllGlobals();
});

describe('fetchSource stopping early', () => {
  it('reads the body to its end when the reader stopped on its last bytes: the request completes', async () => {
    const served = serve(64 * 1024, 16 * 1024);
    expect(await readUntil('https://x.test/a.hdr', 64 * 1024)).toBe(64 * 1024);
    expect(served.closed).toBe(true);
    expect(served.cancelled).toBe(false);
  });

  it('reads a short tail (under DRAIN_LIMIT_BYTES) to the end rather than cancel it', async () => {
    const served = serve(100_000, 10_000);
    await readUntil('https://x.test/a.ply', 50_000);
    expect(served.pulled).toBe(100_000);
    expect(served.closed).toBe(true);
    expect(served.cancelled).toBe(false);
  });

  it('cancels a tail longer than DRAIN_LIMIT_BYTES when the length is known, without downloading it', async () => {
    const size = 4 * DRAIN_LIMIT_BYTES;
    const served = serve(size, 64 * 1024);
    await readUntil('https://x.test/a.ply', 64 * 1024);
    expect(served.cancelled).toBe(true);
    expect(served.pulled).toBeLessThan(2 * 64 * 1024 + 1);
  });

  it('with no Content-Length, reads at most DRAIN_LIMIT_BYTES more, then cancels', async () => {
    const chunk = 64 * 1024;
    const served = serve(4 * DRAIN_LIMIT_BYTES, chunk, false);
    await readUntil('https://x.test/a.ply', chunk);
    expect(served.cancelled).toBe(true);
    expect(served.pulled).toBeGreaterThan(DRAIN_LIMIT_BYTES);
    expect(served.pulled).toBeLessThanOrEqual(chunk + DRAIN_LIMIT_BYTES + 2 * chunk);
  });

  it('a cancelled load stops the download at once, even with a short tail', async () => {
    const served = serve(100_000, 10_000);
    const abort = new AbortController();
    const source = await fetchSource('https://x.test/a.ply', { signal: abort.signal });
    for await (const _ of source.chunks) {
      abort.abort();
      break;
    }
    expect(served.cancelled).toBe(true);
    expect(served.pulled).toBeLessThan(100_000);
  });
});
