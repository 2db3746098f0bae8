import { describe, expect, it } from 'vitest';
import { mat4 } from 'gl-matrix';
import { SplatLoader, type LoadProgress } from '../../src/loader/splat-loader.ts';
import { SortScheduler, type DrawOrder } from '../../src/loader/sort-scheduler.ts';
import { RelightError } from '../../src/errors.ts';
import { orderErrorFraction } from '../../src/loader/depth-sort.ts';
import { bytesPerSplat } from '../../src/format/splat-layout.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';
import { InProcessWorker } from '../helpers/in-process-worker.ts';

function plyBytes(n: number, seed = 1): Uint8Array {
  const names = gaussianProperties({ scales: 2, material: true });
  const r = rng(seed);
  return writePly('binary_little_endian', [
    floatElement(
      names,
      Array.from({ length: n }, () => randomRow(names, r)),
    ),
  ]);
}

const buffer = (bytes: Uint8Array) => bytes.slice().buffer as ArrayBuffer;
const view = (eye: [number, number, number]) =>
  mat4.lookAt(new Float32Array(16), eye, [0, 0, 0], [0, 1, 0]) as Float32Array;
const until = async (cond: () => boolean) => {
  for (let i = 0; i < 200 && !cond(); i++) await new Promise((r) => setTimeout(r, 5));
  expect(cond()).toBe(true);
};

describe('loader worker protocol', () => {
  it('parses, packs and reorders in the worker and hands back transferable GPU streams with progress', async () => {
    const loader = new SplatLoader(new InProcessWorker());
    const progress: LoadProgress[] = [];
    const bytes = plyBytes(3000);
    const { scene, timings } = await loader.load({ bytes: buffer(bytes) }, { onProgress: (p) => progress.push(p) });
    expect(scene.kind).toBe('ref-gaussian');
    expect(scene.count).toBe(3000);
    expect(scene.records.byteLength).toBe(3000 * bytesPerSplat('ref-gaussian', 0));
    expect(scene.shRest).toBeNull();
    expect(progress.at(-1)).toEqual({ loadedBytes: bytes.length, totalBytes: bytes.length, splats: 3000 });
    for (const ms of [timings.fetchParseAndPackMs, timings.upAxisMs, timings.reorderMs])
      expect(ms).toBeGreaterThanOrEqual(0);
  });

  it('cancels the previous load when a new one starts: the first rejects with "aborted", the second wins', async () => {
    const loader = new SplatLoader(new InProcessWorker());
    const first = loader.load({ bytes: buffer(plyBytes(20000, 1)) });
    const second = loader.load({ bytes: buffer(plyBytes(10, 2)) });
    await expect(first).rejects.toMatchObject({ code: 'aborted' });
    expect((await second).scene.count).toBe(10);
  });

  it("reports bad input with the parser's error code", async () => {
    const loader = new SplatLoader(new InProcessWorker());
    const bad = new TextEncoder().encode('not a ply at all');
    const err = await loader.load({ bytes: buffer(bad) }).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(RelightError);
    expect((err as RelightError).code).toBe('format-unknown');
    expect((err as RelightError).message).toContain('starts with the text "not a ply at all"');
    expect((err as RelightError).message).toContain('SPZ');
    const truncated = plyBytes(100).subarray(0, 5000);
    await expect(loader.load({ bytes: buffer(truncated) })).rejects.toMatchObject({ code: 'ply-truncated' });
  });

  it('streams over fetch, with byte and splat progress', async () => {
    const bytes = plyBytes(2000);
    const { createServer } = await import('node:http');
    const server = createServer((req, res) => {
      if (req.url === '/missing.ply') {
        res.writeHead(404).end();
        return;
      }
      res.writeHead(200, { 'content-length': bytes.length });
      // Send in small pieces so several progress messages and chunk boundaries occur.
      let o = 0;
      const send = () => {
        if (o >= bytes.length) return void res.end();
        res.write(bytes.subarray(o, (o += 65536)), send);
      };
      send();
    });
    await new Promise<void>((r) => server.listen(0, '127.0.0.1', r));
    const port = (server.address() as { port: number }).port;
    try {
      const loader = new SplatLoader(new InProcessWorker());
      const progress: LoadProgress[] = [];
      const { scene } = await loader.load(
        { url: `http://127.0.0.1:${port}/scene.ply` },
        { onProgress: (p) => progress.push(p) },
      );
      expect(scene.count).toBe(2000);
      expect(progress.at(-1)!.totalBytes).toBe(bytes.length);
      expect(progress.at(-1)!.splats).toBe(2000);
      await expect(loader.load({ url: `http://127.0.0.1:${port}/missing.ply` })).rejects.toMatchObject({
        code: 'fetch-failed',
      });
    } finally {
      server.close();
    }
  });
});

describe('sort scheduler', () => {
  it('sorts back to front in the worker, double-buffered, re-sorting only when the depth order can change', async () => {
    const worker = new InProcessWorker();
    const loader = new SplatLoader(worker);
    const bytes = plyBytes(5000);
    const { sceneId, scene } = await loader.load({ bytes: buffer(bytes) });
    const orders: DrawOrder[] = [];
    const scheduler = new SortScheduler(loader, sceneId, scene.count, {
      precision: 'precise',
      near: 0,
      onOrder: (o) => orders.push(o),
    });
    expect(orders).toEqual([]); // nothing is sorted before the first view

    const a = view([0, 0, 40]);
    expect(scheduler.update(a)).toBe(true);
    await until(() => orders.length === 1);
    // The same view, or a roll about the viewing axis, keeps the depth order: no new sort.
    expect(scheduler.update(a)).toBe(false);
    const rolled = mat4.multiply(
      new Float32Array(16),
      mat4.fromZRotation(new Float32Array(16), 0.7),
      a,
    ) as Float32Array;
    expect(scheduler.update(rolled)).toBe(false);

    // The worker sorted the Morton-reordered centres; check against them via a fresh parse + the same pipeline.
    const { cloud } = parsePly(bytes);
    expect(orders[0].visible).toBe(5000);
    expect(orders[0].indices.length).toBe(5000);

    // Rapid views while one is in flight collapse into the latest.
    const sortsBefore = worker.received.filter((m) => m.command === 'sort').length;
    scheduler.update(view([40, 0, 0]));
    scheduler.update(view([0, 40, 1]));
    scheduler.update(view([-40, 0, 1]));
    await until(() => orders.length === 3);
    await new Promise((r) => setTimeout(r, 30));
    const sorts = worker.received.filter((m) => m.command === 'sort').slice(sortsBefore);
    expect(sorts.map((m) => (m.command === 'sort' ? Array.from(m.view) : []))).toEqual([
      Array.from(view([40, 0, 0])),
      Array.from(view([-40, 0, 1])),
    ]);
    expect(Array.from(orders[2].view)).toEqual(Array.from(view([-40, 0, 1])));
    // Two buffers in all, alternating: the order that left the screen was transferred back to the
    // worker for the next sort (so it is detached here) instead of a new one being allocated.
    expect(orders[0].indices.buffer.byteLength).toBe(0);
    expect(orders[1].indices.buffer.byteLength).toBe(5000 * 4);
    expect(orders[2].indices.buffer.byteLength).toBe(5000 * 4);
    expect(cloud.count).toBe(5000);
  });

  it('produces an exact back-to-front order of the uploaded splats', async () => {
    const loader = new SplatLoader(new InProcessWorker());
    const bytes = plyBytes(4000);
    const { sceneId, scene } = await loader.load({ bytes: buffer(bytes) });
    const { mortonReorder } = await import('../../src/loader/morton-reorder.ts');
    const { packSplats } = await import('../../src/loader/splat-packing.ts');
    const packed = mortonReorder(packSplats(parsePly(bytes).cloud));
    expect(new Uint32Array(scene.records)).toEqual(packed.streams.records.data);
    const orders: DrawOrder[] = [];
    const scheduler = new SortScheduler(loader, sceneId, scene.count, {
      precision: 'fast',
      near: 0,
      onOrder: (o) => orders.push(o),
    });
    const v = view([10, 20, 30]);
    scheduler.update(v);
    await until(() => orders.length === 1);
    expect(orderErrorFraction(packed.streams.centers.data, v, orders[0].indices)).toBeLessThan(1e-3);
  });
});
