// Ours and the peers' readers of every splat format the repo reads, behind one interface, for the formats bench's
// timing table (in-process) and its memory table (bench/lib/format-load-memory.ts, one fresh process per load).
// Each ends where its viewer would upload: ours at the worker's packed, Morton-ordered scene, splat-transform at a
// materialised DataTable, Spark at the packed records and SH arrays its worker returns.
import {
  createChunkDataPool,
  materializeToDataTable,
  MemoryReadFileSystem,
  readFile,
} from '@playcanvas/splat-transform';
import { parseSource, runLoadPipeline, type PipelineResult } from '../../src/loader/load-pipeline.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import type { PeerLoad } from './peer-loaders.ts';
import { startSparkWorker, type SparkWorker } from './spark-worker.ts';

export type BenchFormat = 'ply' | 'compressed-ply' | 'spz' | 'spz-v3' | 'splat' | 'sog' | 'glb';

export interface BenchFormatInfo {
  readonly id: BenchFormat;
  readonly label: string;
  /** splat-transform's `readFile` inputFormat, and the file name it is given (its readers go by the name too). */
  readonly splatTransform: { readonly inputFormat: 'ply' | 'spz' | 'splat' | 'sog'; readonly filename: string } | null;
  /** Spark's `SplatFileType` for its worker's decoder. */
  readonly spark: 'ply' | 'spz' | 'splat' | 'pcsogszip' | null;
}

/**
 * Every format, with what each peer reads it as. splat-transform 3.10 reads PLY (plain and compressed, one reader),
 * SPZ, .splat and SOG, not glTF; Spark 2.4's WASM decoder takes `ply` (plain and compressed), `spz`, `splat`,
 * `ksplat`, `pcsogszip` (a zipped SOG) and `rad`, not glTF ("Invalid file type: glb").
 */
export const BENCH_FORMATS: readonly BenchFormatInfo[] = [
  { id: 'ply', label: 'PLY', splatTransform: { inputFormat: 'ply', filename: 'scene.ply' }, spark: 'ply' },
  {
    id: 'compressed-ply',
    label: 'compressed PLY',
    splatTransform: { inputFormat: 'ply', filename: 'scene.compressed.ply' },
    spark: 'ply',
  },
  { id: 'spz', label: 'SPZ v4', splatTransform: { inputFormat: 'spz', filename: 'scene.spz' }, spark: 'spz' },
  { id: 'spz-v3', label: 'SPZ v3', splatTransform: { inputFormat: 'spz', filename: 'scene.spz' }, spark: 'spz' },
  { id: 'splat', label: '.splat', splatTransform: { inputFormat: 'splat', filename: 'scene.splat' }, spark: 'splat' },
  { id: 'sog', label: 'SOG', splatTransform: { inputFormat: 'sog', filename: 'scene.sog' }, spark: 'pcsogszip' },
  { id: 'glb', label: 'glTF (.glb)', splatTransform: null, spark: null },
];

export const formatInfo = (id: BenchFormat): BenchFormatInfo => {
  const info = BENCH_FORMATS.find((f) => f.id === id);
  if (!info) throw new Error(`format-peers: unknown format ${id}`);
  return info;
};

/** The loader worker's whole path on a file in memory: 1 MiB chunks, detect, decode and pack, up axis, Morton order. */
export async function loadOurs(bytes: Uint8Array): Promise<PeerLoad & { readonly held: PipelineResult }> {
  const result = await runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, {});
  return { held: result, splats: result.packed.count };
}

/** Ours to activated float arrays (`readSplatSource` into SplatCloudBuilder), the form splat-transform stops at. */
export async function decodeOursToFloats(bytes: Uint8Array): Promise<PeerLoad> {
  const result = await parseSource({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, {});
  return { held: result.cloud, splats: result.cloud.count };
}

export interface FormatPeer {
  readonly id: 'splat-transform' | 'spark';
  readonly packageName: string;
  /** What is timed, in words, for the tables. */
  readonly what: string;
  reads(format: BenchFormat): boolean;
  /** Untimed, before any load (and before the memory probe's baseline): what a page does once, not per file. */
  setUp?(): Promise<void>;
  load(bytes: Uint8Array, format: BenchFormat): Promise<PeerLoad>;
}

let sparkWorker: SparkWorker | null = null;

export const FORMAT_PEERS: readonly FormatPeer[] = [
  {
    id: 'splat-transform',
    packageName: '@playcanvas/splat-transform',
    what:
      '`readFile({ filename, inputFormat, fileSystem })` on an in-memory file system + `materializeToDataTable` ' +
      '(every column decoded to floats, nothing activated)',
    reads: (format) => formatInfo(format).splatTransform !== null,
    async load(bytes, format) {
      const st = formatInfo(format).splatTransform;
      if (!st) throw new Error(`format-peers: splat-transform does not read ${format}`);
      const fs = new MemoryReadFileSystem();
      fs.set(st.filename, bytes);
      const [source] = await readFile({ filename: st.filename, inputFormat: st.inputFormat, fileSystem: fs });
      const table = await materializeToDataTable(source, createChunkDataPool());
      source.close?.();
      return { held: table, splats: table.numRows };
    },
  },
  {
    id: 'spark',
    packageName: '@sparkjsdev/spark',
    what:
      "its worker's `loadPackedSplats` RPC with the format's `fileType` (the WASM decoder to its packed records " +
      'and SH arrays; worker and module started once, untimed)',
    reads: (format) => formatInfo(format).spark !== null,
    async setUp() {
      sparkWorker ??= await startSparkWorker();
      if (!sparkWorker) {
        throw new Error('format-peers: @sparkjsdev/spark is not installed or its module has changed shape');
      }
    },
    async load(bytes, format) {
      const { spark: fileType, splatTransform } = formatInfo(format);
      if (!fileType) throw new Error(`format-peers: Spark does not read ${format}`);
      if (!sparkWorker) throw new Error('format-peers: spark loader used before setUp()');
      const pathName = splatTransform?.filename ?? 'scene';
      const result = await sparkWorker.call('loadPackedSplats', { fileBytes: bytes, fileType, pathName });
      return { held: result, splats: result.numSplats as number };
    },
  },
];
