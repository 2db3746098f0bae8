import { RelightError, isRelightError } from '../errors.ts';
import { DepthSorter, type SortImplementation } from './depth-sort.ts';
import { baseColorBound } from './base-color-bound.ts';
import { runLoadPipeline } from './load-pipeline.ts';
import { chunksOf, fetchSource, type ByteSource } from '../util/byte-source.ts';
import type { FromWorker, LoadedScene, ToWorker } from './messages.ts';
import type { ResourceResolver, SplatFormat } from './formats/splat-format.ts';
import { concatChunks } from '../util/bytes.ts';
import type { PackedSplats } from './packed-splats.ts';
import type { UpAxis } from '../format/up-axis.ts';
import { robustBounds } from './robust-bounds.ts';

/**
 * Files a multi-file asset names (an unzipped SOG's images, a .gltf's buffers), fetched relative to the asset's URL
 * with its credentials, and cancelled with its load. Only what the asset names is fetched.
 */
function siblingResolver(
  base: string,
  credentials: RequestCredentials | undefined,
  signal: AbortSignal,
): ResourceResolver {
  return async (uri) => {
    let url: URL;
    const baseUrl = new URL(base, globalThis.location?.href);
    try {
      url = new URL(uri, baseUrl);
    } catch {
      throw new RelightError('format-missing-resource', `the asset names "${uri}", which is not a URL`);
    }
    // Only files beside the asset, on its origin: a file cannot make the viewer fetch elsewhere with its credentials.
    if (url.origin !== baseUrl.origin && url.protocol !== 'data:') {
      throw new RelightError(
        'format-missing-resource',
        `the asset names "${uri}" on another origin; only its own origin is read`,
      );
    }
    const sibling = await fetchSource(url.href, { signal, credentials: credentials ?? 'same-origin' });
    const parts: Uint8Array[] = [];
    let size = 0;
    for await (const chunk of sibling.chunks) {
      size += chunk.length;
      if (size > MAX_SIBLING_BYTES) {
        throw new RelightError(
          'format-malformed',
          `the asset names "${uri}", which is over ${MAX_SIBLING_BYTES} bytes`,
        );
      }
      parts.push(chunk);
    }
    return concatChunks(parts);
  };
}

/** No image or buffer an asset names may be larger (the readers check each against what they expect, after). */
const MAX_SIBLING_BYTES = 1 << 30;

export type Post = (message: FromWorker, transfer: Transferable[]) => void;

/** Minimum time between progress messages, so a fast local load does not flood the main thread. */
const PROGRESS_INTERVAL_MS = 32;

/**
 * Everything the loader worker does, without touching `self`: the worker entry wires it to postMessage,
 * tests drive it directly. Holds at most one scene: the latest load request wins.
 */
export class LoaderWorkerCore {
  private readonly post: Post;
  private active: { requestId: number; abort: AbortController } | null = null;
  private scene: { requestId: number; sceneId: number; sorter: DepthSorter } | null = null;
  private lastSceneId = 0;

  constructor(post: Post) {
    this.post = post;
  }

  handle(message: ToWorker): Promise<void> | void {
    switch (message.command) {
      case 'load':
        return this.load(message);
      case 'cancel':
        if (this.active?.requestId === message.requestId) this.active.abort.abort();
        return;
      case 'sort':
        return this.sort(message);
    }
  }

  private async load(message: Extract<ToWorker, { command: 'load' }>): Promise<void> {
    this.active?.abort.abort();
    const abort = new AbortController();
    const { requestId } = message;
    this.active = { requestId, abort };
    let lastProgress = -Infinity;
    const lastSent = { loadedBytes: -1, splats: -1 };
    try {
      const source: ByteSource =
        'url' in message.source
          ? await fetchSource(message.source.url, {
              signal: abort.signal,
              credentials: message.source.credentials ?? 'same-origin',
            })
          : { totalBytes: message.source.bytes.byteLength, chunks: chunksOf(new Uint8Array(message.source.bytes)) };
      const resolve =
        'url' in message.source
          ? siblingResolver(message.source.url, message.source.credentials, abort.signal)
          : undefined;
      const result = await runLoadPipeline(
        source,
        { ...message.options, ...(resolve ? { resolve } : {}) },
        (p) => {
          const now = performance.now();
          if (now - lastProgress < PROGRESS_INTERVAL_MS && p.loadedBytes !== p.totalBytes) return;
          lastProgress = now;
          lastSent.loadedBytes = p.loadedBytes;
          lastSent.splats = p.splats;
          this.post({ type: 'progress', requestId, ...p }, []);
        },
        abort.signal,
        message.options.preview
          ? (preview) => {
              if (abort.signal.aborted) return;
              const kept = this.keepForSorting(
                requestId,
                preview.packed,
                { ...preview, format: 'ply' },
                preview.loadedBytes,
              );
              this.post({ type: 'partial', requestId, sceneId: kept.sceneId, scene: kept.scene }, kept.transfer);
            }
          : undefined,
      );
      if (abort.signal.aborted) throw new RelightError('aborted', 'load cancelled by a newer request');
      const { packed } = result;
      // A final progress message, also when the size was unknown or data after the vertices was skipped.
      if (lastSent.loadedBytes !== result.sourceBytes || lastSent.splats !== packed.count) {
        this.post(
          {
            type: 'progress',
            requestId,
            loadedBytes: result.sourceBytes,
            totalBytes: result.sourceBytes,
            splats: packed.count,
          },
          [],
        );
      }
      const { sceneId, scene, transfer } = this.keepForSorting(requestId, packed, result, result.sourceBytes);
      this.post({ type: 'loaded', requestId, sceneId, scene, timings: result.timings }, transfer);
    } catch (e) {
      // A failed or superseded load keeps no preview's sorter (its centres and WebAssembly memory).
      if (this.scene?.requestId === requestId) this.scene = null;
      const error = isRelightError(e)
        ? e
        : abort.signal.aborted
          ? new RelightError('aborted', 'load cancelled by a newer request')
          : new RelightError('internal', `unexpected loader failure: ${e instanceof Error ? e.message : String(e)}`);
      this.post({ type: 'error', requestId, code: error.code, message: error.message }, []);
    } finally {
      if (this.active?.requestId === requestId) this.active = null;
    }
  }

  /**
   * Makes `packed` the scene that sorts answer for (the worker keeps its float centres) and returns what crosses to
   * the main thread: the GPU streams only.
   */
  private keepForSorting(
    requestId: number,
    packed: PackedSplats,
    facts: { format: SplatFormat; upAxis: UpAxis; upAxisSource: 'format' | 'guess' },
    sourceBytes: number,
  ): { sceneId: number; scene: LoadedScene; transfer: Transferable[] } {
    const sceneId = ++this.lastSceneId;
    this.scene = { requestId, sceneId, sorter: new DepthSorter(packed.streams.centers.data) };
    const records = wholeBuffer(packed.streams.records.data);
    const shRest = packed.streams.shRest ? wholeBuffer(packed.streams.shRest.data) : null;
    const scene: LoadedScene = {
      kind: packed.kind,
      format: facts.format,
      count: packed.count,
      shDegree: packed.shDegree,
      upAxis: facts.upAxis,
      upAxisSource: facts.upAxisSource,
      quantization: packed.quantization,
      bounds: robustBounds(packed.streams.centers.data, packed.count),
      dropped: packed.dropped,
      saturatedLogits: packed.saturatedLogits,
      baseBound: packed.kind === 'ref-gaussian' ? baseColorBound(packed) : null,
      records,
      shRest,
      sourceBytes,
      ...(packed.fileShDegree !== undefined ? { fileShDegree: packed.fileShDegree } : {}),
    };
    return { sceneId, scene, transfer: shRest ? [records, shRest] : [records] };
  }

  private sort(message: Extract<ToWorker, { command: 'sort' }>): void {
    const { requestId, version, indices } = message;
    const scene = this.scene;
    const t0 = performance.now();
    let visible = 0;
    let implementation: SortImplementation = 'js';
    // A sort for a scene that has since been replaced still returns its buffer, so none is lost.
    if (scene && scene.sceneId === requestId && indices.byteLength >= scene.sorter.splatCount * 4) {
      visible = scene.sorter.sort(message.view, message.precision, new Uint32Array(indices), message.near).visible;
      implementation = scene.sorter.implementation(message.precision);
    }
    this.post(
      { type: 'sorted', requestId, version, indices, visible, milliseconds: performance.now() - t0, implementation },
      [indices],
    );
  }
}

/**
 * The buffer a stream's words fill exactly, to transfer: the stream itself where it spans its whole buffer, else a
 * copy. A file of unknown length (no Content-Length: a compressed or chunked response) packs into buffers grown by
 * blocks, which the in-place reorder keeps, so the stream is then a view of a larger buffer.
 */
function wholeBuffer(words: Uint32Array): ArrayBuffer {
  const buffer = words.buffer as ArrayBuffer;
  return words.byteOffset === 0 && words.byteLength === buffer.byteLength
    ? buffer
    : (words.slice().buffer as ArrayBuffer);
}
