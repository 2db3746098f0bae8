// @mkkellogg/gaussian-splats-3d's CPU sort, driven in isolation: its sort worker (the `sortWorker(self)` function
// its viewer turns into a blob Worker, with the WASM counting sort `sortIndexes`, SIMD build) is taken from the
// package's shipped module text and run on a stand-in for the worker scope, configured as the viewer's defaults
// configure it: shared memory, integer-based distances (centres × 1000, rounded), 16-bit distance map, no
// GPU-precomputed distances, not dynamic. Nothing of the package is bundled into ours; it is a devDependency.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';

export interface Gs3dSorter {
  readonly name: string;
  /** Indices in the order the peer's renderer draws them, for `viewProjection` (column-major, as three.js's elements). */
  sort(viewProjection: Float32Array): Uint32Array;
}

interface WorkerScope {
  onmessage: ((e: { data: Record<string, unknown> }) => void) | null;
  postMessage(message: Record<string, unknown>): void;
}

const CONSTANTS = { BytesPerFloat: 4, BytesPerInt: 4, MemoryPageSize: 65536, MaxScenes: 32 };
const DISTANCE_MAP_PRECISION = 16;

/** null when the package is not installed or its module no longer has the pieces this driver reads. */
export async function gs3dSorter(centers: Float32Array): Promise<Gs3dSorter | null> {
  const require = createRequire(import.meta.url);
  let moduleFile: string;
  try {
    moduleFile = require.resolve('@mkkellogg/gaussian-splats-3d');
  } catch {
    return null;
  }
  const text = readFileSync(moduleFile, 'utf8');
  const wasm = /var SorterWasm = "([A-Za-z0-9+/=]+)";/.exec(text)?.[1];
  const start = text.indexOf('function sortWorker(self) {');
  const end = text.indexOf('function createSortWorker(');
  if (!wasm || start < 0 || end < start) return null;
  const pkg = JSON.parse(readFileSync(join(dirname(moduleFile), '..', 'package.json'), 'utf8')) as { version: string };

  const n = centers.length / 3;
  const scope: WorkerScope = { onmessage: null, postMessage: () => {} };
  // The worker assigns `centers` and `sceneIndexes` without declaring them (a blob worker's globals): sloppy mode.
  new Function('self', `(${text.slice(start, end).trim()})(self);`)(scope);
  let setup: Record<string, unknown> | null = null;
  let sorted: Record<string, unknown> | null = null;
  scope.postMessage = (m) => {
    if (m.sortSetupPhase1Complete) setup = m;
    if (m.sortDone) sorted = m;
  };
  const bytes = Buffer.from(wasm, 'base64');
  scope.onmessage!({
    data: {
      init: {
        sorterWasmBytes: bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength),
        splatCount: n,
        useSharedMemory: true,
        integerBasedSort: true,
        dynamicMode: false,
        distanceMapRange: 1 << DISTANCE_MAP_PRECISION,
        Constants: CONSTANTS,
      },
    },
  });
  for (let i = 0; i < 500 && !setup; i++) await new Promise((r) => setTimeout(r, 10));
  if (!setup) throw new Error('gaussian-splats-3d sort worker did not finish its set-up');
  const s = setup as {
    indexesToSortBuffer: ArrayBuffer;
    indexesToSortOffset: number;
    sortedIndexesBuffer: ArrayBuffer;
    sortedIndexesOffset: number;
  };
  // What the viewer uploads: centres ×1000 as Int32 (x, y, z, 1000), and the indices to sort (all of them).
  const intCenters = new Int32Array(4 * n);
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) intCenters[4 * i + a] = Math.round(centers[3 * i + a] * 1000);
    intCenters[4 * i + 3] = 1000;
  }
  scope.onmessage!({
    data: { centers: intCenters.buffer, sceneIndexes: new Uint32Array(n).buffer, range: { from: 0, count: n } },
  });
  const indexes = new Uint32Array(s.indexesToSortBuffer, s.indexesToSortOffset, n);
  for (let i = 0; i < n; i++) indexes[i] = i;
  const out = new Uint32Array(s.sortedIndexesBuffer, s.sortedIndexesOffset, n);
  return {
    name: `gaussian-splats-3d ${pkg.version} sort worker (WASM)`,
    sort: (viewProjection) => {
      sorted = null;
      scope.onmessage!({
        data: {
          sort: {
            modelViewProj: Array.from(viewProjection),
            cameraPosition: [0, 0, 0],
            splatRenderCount: n,
            splatSortCount: n,
            usePrecomputedDistances: false,
          },
        },
      });
      if (!sorted) throw new Error('gaussian-splats-3d sort worker did not answer');
      return out.slice();
    },
  };
}
