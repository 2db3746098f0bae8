// The peers' PLY loaders behind one interface, for the loader bench's parse table (timed in-process) and its memory
// table (bench/lib/load-memory.ts, one fresh process per load). Each ends where the peer's viewer would upload.
import {
  createChunkDataPool,
  materializeToDataTable,
  MemoryReadFileSystem,
  readFile,
} from '@playcanvas/splat-transform';
import { PlyParser } from '@mkkellogg/gaussian-splats-3d';
import { findHeaderEnd, parsePlyHeader } from '../../src/loader/ply-header.ts';
import { mapSplatFields } from '../../src/loader/splat-kind.ts';
import { startSparkWorker, type SparkWorker } from './spark-worker.ts';

export interface PeerLoad {
  /** What the load produced, kept alive until the measurement is taken. */
  readonly held: unknown;
  readonly splats: number;
}

export interface PeerLoader {
  /** Command-line name (load-memory.ts) and package name. */
  readonly id: 'splat-transform' | 'gaussian-splats-3d' | 'spark';
  readonly packageName: string;
  /** What is timed, in words, for the tables. */
  readonly what: string;
  /** Untimed, before any load (and before the memory probe's baseline): what a page does once, not per file. */
  setUp?(): Promise<void>;
  load(bytes: Uint8Array): Promise<PeerLoad>;
}

let sparkWorker: SparkWorker | null = null;

/** The SH degree of a PLY, read by our own header parser and field map: the degree the peer is asked to keep. */
function shDegreeOfHeader(bytes: Uint8Array): number {
  const header = parsePlyHeader(bytes.subarray(0, findHeaderEnd(bytes)));
  const vertex = header.elements.find((e) => e.name === 'vertex');
  if (!vertex) throw new Error('peer-loaders: the PLY has no vertex element');
  return mapSplatFields(vertex).shDegree;
}

export const PEER_LOADERS: readonly PeerLoader[] = [
  {
    id: 'splat-transform',
    packageName: '@playcanvas/splat-transform',
    what: '`readFile` + `materializeToDataTable` (decoded float columns, no activation)',
    async load(bytes) {
      const fs = new MemoryReadFileSystem();
      fs.set('scene.ply', bytes);
      const [source] = await readFile({ filename: 'scene.ply', inputFormat: 'ply', fileSystem: fs });
      const table = await materializeToDataTable(source, createChunkDataPool());
      source.close?.();
      return { held: table, splats: table.numRows };
    },
  },
  {
    id: 'gaussian-splats-3d',
    packageName: '@mkkellogg/gaussian-splats-3d',
    what: "`PlyParser.parseToUncompressedSplatBuffer` at the file's SH degree (what its `PlyLoader.loadFromFileData` runs without `optimizeSplatData`, minus a timer)",
    async load(bytes) {
      // It takes an ArrayBuffer of the file alone: the bench's files already are one (a copy only for a view into more).
      const file =
        bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength
          ? (bytes.buffer as ArrayBuffer)
          : bytes.slice().buffer;
      const buffer = PlyParser.parseToUncompressedSplatBuffer(file, shDegreeOfHeader(bytes));
      return { held: buffer, splats: buffer.getSplatCount() };
    },
  },
  {
    id: 'spark',
    packageName: '@sparkjsdev/spark',
    what: "its worker's `loadPackedSplats` RPC on the file bytes (the WASM decoder to its packed GPU records and SH arrays, what `PackedSplats` asks its worker for; the worker and its WASM module started once, untimed)",
    async setUp() {
      sparkWorker ??= await startSparkWorker();
      if (!sparkWorker)
        throw new Error('peer-loaders: @sparkjsdev/spark is not installed or its module has changed shape');
    },
    async load(bytes) {
      if (!sparkWorker) throw new Error('peer-loaders: spark loader used before setUp()');
      const result = await sparkWorker.call('loadPackedSplats', {
        fileBytes: bytes,
        fileType: 'ply',
        pathName: 'scene.ply',
      });
      return { held: result, splats: result.numSplats as number };
    },
  },
];
