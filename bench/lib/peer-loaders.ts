// The peers' PLY loaders behind one interface, for the loader bench's parse table (timed in-process) and its memory
// table (bench/lib/load-memory.ts, one fresh process per load). Each ends where the peer's viewer would upload.
import { createChunkDataPool, materializeToDataTable, MemoryReadFileSystem, readFile } from '@playcanvas/splat-transform';
import { PlyParser } from '@mkkellogg/gaussian-splats-3d';

export interface PeerLoad {
  /** What the load produced, kept alive until the measurement is taken. */
  readonly held: unknown;
  readonly splats: number;
}

export interface PeerLoader {
  /** Command-line name (load-memory.ts) and package name. */
  readonly id: 'splat-transform' | 'gaussian-splats-3d';
  readonly packageName: string;
  /** What is timed, in words, for the tables. */
  readonly what: string;
  load(bytes: Uint8Array): Promise<PeerLoad>;
}

/** SH degree of a 3DGS PLY from its header's f_rest count (45 → 3, 24 → 2, 9 → 1): the degree the peer is asked to keep. */
function shDegreeOfHeader(bytes: Uint8Array): number {
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, Math.min(bytes.length, 1 << 16)));
  const end = head.indexOf('end_header');
  const rest = (end < 0 ? head : head.slice(0, end)).match(/property \w+ f_rest_\d+/g)?.length ?? 0;
  return rest >= 45 ? 3 : rest >= 24 ? 2 : rest >= 9 ? 1 : 0;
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
    what: '`PlyParser.parseToUncompressedSplatBuffer` at the file\'s SH degree (what its `PlyLoader.loadFromFileData` runs without `optimizeSplatData`, minus a timer)',
    async load(bytes) {
      // It takes an ArrayBuffer of the file alone: the bench's files already are one (a copy only for a view into more).
      const file = bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength ? (bytes.buffer as ArrayBuffer) : bytes.slice().buffer;
      const buffer = PlyParser.parseToUncompressedSplatBuffer(file, shDegreeOfHeader(bytes));
      return { held: buffer, splats: buffer.getSplatCount() };
    },
  },
];
