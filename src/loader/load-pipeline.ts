import type { SplatSinkFactory } from './ply-parser.ts';
import { SplatCloudBuilder } from './splat-cloud.ts';
import type { ByteSource } from '../util/byte-source.ts';
import {
  readSplatSource,
  yieldToTasks,
  type ReadSourceOptions,
  type SourceDecodeResult,
  type SourceProgress,
} from './formats/read-source.ts';
import { FORMAT_NAMES_UP_AXIS, type ResourceResolver, type SplatFormat } from './formats/splat-format.ts';
import { streamingPackSink, type StreamingPackSink, type StreamPacked } from './streaming-pack.ts';
import { PreviewSchedule } from './preview-schedule.ts';
import { throwIfAborted } from './formats/decode-guards.ts';
import { mortonReorderInPlace } from './morton-reorder.ts';
import type { SplatCloud } from './splat-cloud.ts';
import { guessUpAxis, type UpAxisInput } from './up-axis.ts';
import { RelightError } from '../errors.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { PackedSplats } from './packed-splats.ts';
import type { LoadOptions, LoadTimings } from './messages.ts';

export type PipelineProgress = SourceProgress;

export interface PipelineResult {
  readonly packed: PackedSplats;
  readonly format: SplatFormat;
  readonly upAxis: UpAxis;
  /** Whether the format defines the up axis (glTF, SPZ) or the loader guessed it. */
  readonly upAxisSource: 'format' | 'guess';
  readonly sourceBytes: number;
  readonly timings: LoadTimings;
}

/** The splats read so far, as a scene of their own (a streaming PLY), sent while the rest arrives. */
export interface PipelinePreview {
  readonly packed: PackedSplats;
  readonly upAxis: UpAxis;
  readonly upAxisSource: 'format' | 'guess';
  readonly loadedBytes: number;
}

export interface SourceOptions {
  /** Sibling files of a multi-file asset (an unzipped SOG's images, a .gltf's buffers). */
  readonly resolve?: ResourceResolver;
}

/** A byte source parsed into float arrays (the CLI's inspection; the worker packs as it parses instead). */
export function parseSource(
  source: ByteSource,
  options: LoadOptions & SourceOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): Promise<SourceDecodeResult<SplatCloud>> {
  const cloudSink: SplatSinkFactory<SplatCloud> = (map, capacity) => new SplatCloudBuilder(map, capacity);
  return readSplatSource(source, cloudSink, readOptions(options, onProgress, signal));
}

function readOptions(
  options: LoadOptions & SourceOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
): ReadSourceOptions {
  return {
    ...(options.maxSplats !== undefined ? { maxSplats: options.maxSplats } : {}),
    ...(options.resolve ? { resolve: options.resolve } : {}),
    ...(onProgress ? { onProgress } : {}),
    ...(signal ? { signal } : {}),
  };
}

/**
 * File (any supported format) → parse and pack (one pass, StreamingPackSink) → up axis (the format's, else the
 * guess) → Morton reorder, independent of where the bytes come from (fetch in the worker, a buffer in tests and
 * benchmarks). The scene's float arrays never exist whole, and the reorder permutes the wide streams where they lie,
 * so the peak is the packed scene plus the guess's input and scratch (about 30 B/splat), plus, for the whole-file
 * formats, the file's own bytes and what its decoder holds (bench/README.md, loader-memory).
 */
export async function runLoadPipeline(
  source: ByteSource,
  options: LoadOptions & SourceOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
  onPreview?: (preview: PipelinePreview) => void,
): Promise<PipelineResult> {
  const t0 = performance.now();
  const { scene, format, upAxis, upAxisSource, sourceBytes, t1 } = await parsePackAndGuess(
    source,
    options,
    onProgress,
    signal,
    onPreview,
  );
  await yieldToTasks();
  throwIfAborted(signal);
  const t2 = performance.now();
  const packed = mortonReorderInPlace(scene);
  const t3 = performance.now();
  return {
    packed,
    format,
    upAxis,
    upAxisSource,
    sourceBytes,
    timings: { fetchParseAndPackMs: t1 - t0, upAxisMs: t2 - t1, reorderMs: t3 - t2 },
  };
}

/** The guessed up axis; a format listed as naming its axis that did not name it is the loader's own fault. */
function guessAxis(input: UpAxisInput | null, format: SplatFormat, lean: 'y' | '-y' | null): UpAxis {
  if (!input)
    throw new RelightError('internal', `the ${format} reader named no up axis, and none was kept to guess it`);
  return guessUpAxis(input, { lean }).axis;
}

/** In its own scope, so that the guess's opacities and luminances (12 B/splat) can be collected during the reorder. */
async function parsePackAndGuess(
  source: ByteSource,
  options: LoadOptions & SourceOptions,
  onProgress?: (p: PipelineProgress) => void,
  signal?: AbortSignal,
  onPreview?: (preview: PipelinePreview) => void,
) {
  const pack = {
    ...(options.maxShDegree !== undefined ? { maxShDegree: options.maxShDegree } : {}),
    ...(options.maxStreamBytes !== undefined ? { maxStreamBytes: options.maxStreamBytes } : {}),
  };
  // Cleared for a format that names its up axis, before its reader makes the sink.
  let upAxisInput = true;
  let sink: StreamingPackSink | null = null;
  const capture: SplatSinkFactory<StreamPacked> = (map, capacity) =>
    (sink = streamingPackSink({ ...pack, upAxisInput })(map, capacity));
  const schedule = new PreviewSchedule(performance.now());
  // Between two chunks the sink holds whole rows only, so a snapshot never sees a half-written record.
  const onRowsChunk = !onPreview
    ? undefined
    : (p: PipelineProgress) => {
        if (sink && schedule.take(performance.now(), sink.size, p.loadedBytes, p.totalBytes)) {
          const packed = sink.snapshot();
          // Rows stream in only from the formats whose axis is guessed, so their sink keeps the guess's input.
          const input = sink.upAxisInputSoFar();
          if (packed && input)
            onPreview({
              packed,
              upAxis: guessUpAxis(input).axis,
              upAxisSource: 'guess',
              loadedBytes: p.loadedBytes,
            });
        }
      };
  const read = await readSplatSource(source, capture, {
    ...readOptions(options, onProgress, signal),
    ...(onRowsChunk ? { onRowsChunk } : {}),
    onFormat: (format) => {
      upAxisInput = !FORMAT_NAMES_UP_AXIS[format];
    },
  });
  const t1 = performance.now();
  const streamed = read.cloud;
  const upAxis = read.upAxis ?? guessAxis(streamed.upAxisInput, read.format, read.upAxisLean);
  return {
    scene: streamed.packed,
    format: read.format,
    upAxis,
    upAxisSource: read.upAxis ? ('format' as const) : ('guess' as const),
    sourceBytes: read.sourceBytes,
    t1,
  };
}
