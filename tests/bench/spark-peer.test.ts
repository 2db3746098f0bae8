// The Spark peer drivers (bench/lib/spark-worker.ts, spark-sorter.ts) run Spark's own worker script and WASM module
// from the installed package: they must keep finding them, sort back to front, and load a PLY to the right count,
// or the bench's Spark rows would silently vanish or compare against a broken peer.
import { describe, expect, it } from 'vitest';
import { mat4 } from 'gl-matrix';
import { sparkSorter } from '../../bench/lib/spark-sorter.ts';
import { PEER_LOADERS } from '../../bench/lib/peer-loaders.ts';
import { syntheticPly } from '../../bench/lib/synthetic-ply.ts';
import { orderErrorFraction } from '../../src/loader/depth-sort.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

describe('Spark peer (its worker script and WASM module, in-process)', () => {
  it('sorts 5000 centres back to front along the view direction, every splat once, near float32 precision', async () => {
    const random = mulberry32(5);
    const n = 5000;
    const centers = Float32Array.from({ length: 3 * n }, () => random() * 2 - 1);
    const sorter = await sparkSorter(centers);
    expect(sorter).not.toBeNull();
    const view = mat4.lookAt(new Float32Array(16), [3, 1, 2], [0, 0, 0], [0, 1, 0]) as Float32Array;
    sorter!.prepare(view);
    const order = await sorter!.sort();
    expect(order.length).toBe(n);
    expect(new Set(order).size).toBe(n);
    expect(orderErrorFraction(centers, view, order)).toBeLessThan(1e-4);
    // Reversed it is nearly all wrong: the driver reports Spark's own draw order, far to near.
    expect(orderErrorFraction(centers, view, order.slice().reverse())).toBeGreaterThan(0.99);
  }, 60_000);

  it("loads a generated 3DGS PLY through its loadPackedSplats RPC to the file's splat count", async () => {
    const spark = PEER_LOADERS.find((p) => p.id === 'spark')!;
    await spark.setUp!();
    const loaded = await spark.load(syntheticPly('3dgs', 3000, 2));
    expect(loaded.splats).toBe(3000);
  }, 60_000);
});
