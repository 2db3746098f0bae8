// @sparkjsdev/spark's CPU sort, driven through its own worker (bench/lib/spark-worker.ts): Spark renders each
// splat's sort metric on the GPU, reads it back (the float32 bits, one RGBA8 texel per splat) and posts it to its
// worker, whose `sortSplats32` RPC runs the WASM `sort32_splats` and returns the draw order. The metric here is the
// one its shader writes with `sortRadial: false` (distance along the view direction + 100), computed on the CPU
// outside the timing, as its GPU computes it outside its CPU sort.
import { startSparkWorker } from './spark-worker.ts';

export interface SparkSorter {
  readonly name: string;
  /** Writes the sort metric for a column-major view matrix (camera looking down −Z) into the readback: untimed. */
  prepare(view: Float32Array): void;
  /** The sort itself: one `sortSplats32` call on the worker. Indices in Spark's draw order. */
  sort(): Promise<Uint32Array>;
}

/** Spark's shader adds this to the distance along the view direction when `sortRadial` is off ("reduce popping"). */
const SPARK_VIEW_BIAS = 100;

/** null when the package is not installed or its module no longer has the pieces this driver reads. */
export async function sparkSorter(centers: Float32Array): Promise<SparkSorter | null> {
  const worker = await startSparkWorker();
  if (!worker) return null;
  const n = centers.length / 3;
  // Spark sizes both arrays to its splat texture rows (16384 splats a row).
  const capacity = Math.ceil(n / 16384) * 16384;
  const metric = new Float32Array(capacity);
  const readback = new Uint32Array(metric.buffer);
  let ordering: Uint32Array = new Uint32Array(capacity);
  return {
    name: `spark ${worker.version} sort worker (WASM sort32_splats)`,
    prepare: (view) => {
      // Camera position p = −Rᵀt and forward direction (−row 2 of R) from the view matrix.
      const t = [view[12], view[13], view[14]];
      const px = -(view[0] * t[0] + view[1] * t[1] + view[2] * t[2]);
      const py = -(view[4] * t[0] + view[5] * t[1] + view[6] * t[2]);
      const pz = -(view[8] * t[0] + view[9] * t[1] + view[10] * t[2]);
      const fx = -view[2],
        fy = -view[6],
        fz = -view[10];
      for (let i = 0; i < n; i++) {
        metric[i] =
          (centers[3 * i] - px) * fx +
          (centers[3 * i + 1] - py) * fy +
          (centers[3 * i + 2] - pz) * fz +
          SPARK_VIEW_BIAS;
      }
    },
    sort: async () => {
      const result = await worker.call('sortSplats32', { numSplats: n, readback, ordering });
      ordering = result.ordering as Uint32Array;
      return ordering.subarray(0, result.activeSplats as number);
    },
  };
}
