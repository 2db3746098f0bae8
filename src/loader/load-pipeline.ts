import { RelightError } from '../errors.ts';
import { PlyStreamParser, type PlyParseResult, type SplatSinkFactory } from './ply-parser.ts';
import { streamingPackSink } from './streaming-pack.ts';
import { mortonReorderInPlace } from './morton-reorder.ts';
import type { SplatCloud } from './splat-cloud.ts';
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

/** Feeds a byte source through an incremental PLY parser, stopping once the vertex data is complete. */
async function feedParser<R>(
  source: ByteSource,
  options: LoadOptions,
  makeSink: SplatSinkFactory<R> | undefined,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): Promise<PlyParseResult<R> & { sourceBytes: number }> {
  const parser = new PlyStreamParser<R>({
    ...(source.totalBytes !== null ? { totalBytes: source.totalBytes } : {}),
    ...(options.maxSplats !== undefined ? { maxSplats: options.maxSplats } : {}),
  }, makeSink);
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

/** A byte source parsed into float arrays (the CLI's inspection; the worker packs as it parses instead). */
export function parseSource(
  source: ByteSource,
  options: LoadOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): Promise<PlyParseResult & { sourceBytes: number }> {
  return feedParser<SplatCloud>(source, options, undefined, onProgress, signal);
}

/**
 * File → parse and pack (one pass, StreamingPackSink) → up-axis guess → Morton reorder, independent of where the
 * bytes come from (fetch in the worker, a buffer in tests and benchmarks). The scene's float arrays never exist
 * whole, and the reorder replaces one stream at a time, so the peak is the packed scene plus its largest stream.
 */
export async function runLoadPipeline(
  source: ByteSource,
  options: LoadOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): Promise<PipelineResult> {
  const t0 = performance.now();
  const { scene, upAxis, sourceBytes, t1 } = await parsePackAndGuess(source, options, onProgress, signal);
  const t2 = performance.now();
  const packed = mortonReorderInPlace(scene);
  const t3 = performance.now();
  return {
    packed,
    upAxis,
    sourceBytes,
    timings: { fetchParseAndPackMs: t1 - t0, upAxisMs: t2 - t1, reorderMs: t3 - t2 },
  };
}

/** In its own scope, so that the guess's float opacities and colours (16 B/splat) can be collected during the reorder. */
async function parsePackAndGuess(source: ByteSource, options: LoadOptions, onProgress?: (p: PipelineProgress) => void, signal?: AbortSignal) {
  const pack = options.maxShDegree !== undefined ? { maxShDegree: options.maxShDegree } : {};
  const { cloud: streamed, sourceBytes } = await feedParser(source, options, streamingPackSink(pack), onProgress, signal);
  const t1 = performance.now();
  return { scene: streamed.packed, upAxis: guessUpAxis(streamed.upAxisInput).axis, sourceBytes, t1 };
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
