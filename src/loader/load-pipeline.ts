import { RelightError } from '../errors.ts';
import { PlyStreamParser, type PlyParseResult } from './ply-parser.ts';
import { packSplats } from './splat-packing.ts';
import { mortonReorder } from './morton-reorder.ts';
import { guessUpAxis, type UpAxis } from './up-axis.ts';
import type { PackedSplats } from './packed-splats.ts';
import type { LoadOptions, LoadTimings } from './messages.ts';

export interface ByteSource {
  /** Total size when known (Content-Length, file size). */
  readonly totalBytes: number | null;
  readonly chunks: AsyncIterable<Uint8Array>;
}

export interface PipelineProgress {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  readonly splats: number;
}

export interface PipelineResult {
  readonly packed: PackedSplats;
  readonly upAxis: UpAxis;
  readonly sourceBytes: number;
  readonly timings: LoadTimings;
}

/**
 * File → parse → pack → Morton reorder, independent of where the bytes come from (fetch in the worker,
 * a file stream in the CLI, a buffer in tests).
 */
/** Feeds a byte source through the incremental PLY parser, stopping once the vertex data is complete. */
export async function parseSource(
  source: ByteSource,
  options: LoadOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): Promise<PlyParseResult & { sourceBytes: number }> {
  const parser = new PlyStreamParser({
    ...(source.totalBytes !== null ? { totalBytes: source.totalBytes } : {}),
    ...(options.maxSplats !== undefined ? { maxSplats: options.maxSplats } : {}),
  });
  let loaded = 0;
  for await (const chunk of source.chunks) {
    if (signal?.aborted) throw new RelightError('aborted', 'load cancelled by a newer request');
    loaded += chunk.length;
    parser.push(chunk);
    onProgress?.({ loadedBytes: loaded, totalBytes: source.totalBytes, splats: parser.splatCount });
    if (parser.done) break;
  }
  if (signal?.aborted) throw new RelightError('aborted', 'load cancelled by a newer request');
  return { ...parser.finish(), sourceBytes: loaded };
}

/**
 * File → parse → pack → Morton reorder, independent of where the bytes come from (fetch in the worker,
 * a buffer in tests and benchmarks).
 */
export async function runLoadPipeline(
  source: ByteSource,
  options: LoadOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): Promise<PipelineResult> {
  const t0 = performance.now();
  const { packed, upAxis, sourceBytes, tParsed, t1, t2 } = await parseAndPack(source, options, onProgress, signal);
  const reordered = mortonReorder(packed);
  const t3 = performance.now();
  return {
    packed: reordered,
    upAxis,
    sourceBytes,
    timings: { fetchAndParseMs: tParsed - t0, upAxisMs: t1 - tParsed, packMs: t2 - t1, reorderMs: t3 - t2 },
  };
}

/**
 * Parse and pack in their own scope: once it returns nothing refers to the parsed float arrays (236 B/splat with
 * SH3), so the collector can free them while mortonReorder allocates its copy. On the 1M-splat SH3 3DGS file the
 * load's peak memory is 404 MB (`npm run bench -- loader`'s memory table) against 553–564 MB for the same probe on
 * the pipeline before this scope (460 MB before the up-axis guess sorted without an index array). Packing straight
 * into Morton order instead measured 30 MB less but gathers the float arrays at random: pack + order 1.23 s against
 * 0.93 s for pack + reorder.
 */
async function parseAndPack(source: ByteSource, options: LoadOptions, onProgress?: (p: PipelineProgress) => void, signal?: AbortSignal) {
  const { cloud, sourceBytes } = await parseSource(source, options, onProgress, signal);
  const tParsed = performance.now();
  const upAxis = guessUpAxis(cloud).axis;
  const t1 = performance.now();
  const packed = packSplats(cloud, options.maxShDegree !== undefined ? { maxShDegree: options.maxShDegree } : {});
  return { packed, upAxis, sourceBytes, tParsed, t1, t2: performance.now() };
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
