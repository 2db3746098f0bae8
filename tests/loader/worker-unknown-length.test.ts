// A file served without Content-Length (a compressed or chunked response: what most CDNs send) packs into buffers
// grown block by block; the worker must still hand the main thread streams of exactly the scene's size, or the GPU
// upload refuses them (SplatBuffers checks the byte count). Found by the CDN test, whose server sends no length.
import { afterEach, describe, expect, it } from 'vitest';
import { LoaderWorkerCore } from '../../src/loader/loader-worker-core.ts';
import type { FromWorker } from '../../src/loader/messages.ts';
import { RECORD_WORDS, shWords } from '../../src/format/splat-layout.ts';
import { floatElement, gaussianProperties, randomRow, writePly } from '../helpers/ply-writer.ts';

const realFetch = globalThis.fetch;
afterEach(() => {
  globalThis.fetch = realFetch;
});

/** Serves `bytes` in 4 KiB chunks with no Content-Length header. */
function serveWithoutLength(bytes: Uint8Array): void {
  globalThis.fetch = (async () =>
    new Response(
      new ReadableStream<Uint8Array>({
        start(controller) {
          for (let i = 0; i < bytes.length; i += 4096) controller.enqueue(bytes.slice(i, i + 4096));
          controller.close();
        },
      }),
    )) as typeof fetch;
}

async function loadThroughWorker(shRest: number, count: number): Promise<Extract<FromWorker, { type: 'loaded' }>> {
  let seed = 7;
  const random = () => (seed = (seed * 16807) % 2147483647) / 2147483647;
  const names = gaussianProperties({ shRest });
  const rows = Array.from({ length: count }, () => randomRow(names, random));
  serveWithoutLength(writePly('binary_little_endian', [floatElement(names, rows)]));
  const messages: FromWorker[] = [];
  const core = new LoaderWorkerCore((message) => messages.push(message));
  await core.handle({ command: 'load', requestId: 1, source: { url: 'http://127.0.0.1/scene.ply' }, options: {} });
  const loaded = messages.find((m) => m.type === 'loaded');
  if (!loaded || loaded.type !== 'loaded') throw new Error(`no scene: ${JSON.stringify(messages.at(-1))}`);
  return loaded;
}

describe('the loader worker, a file of unknown length', () => {
  it('transfers records of exactly count × stride words (more rows than one pack block)', async () => {
    const { scene } = await loadThroughWorker(0, 5000);
    expect(scene.count).toBe(5000);
    expect(scene.records.byteLength).toBe(5000 * RECORD_WORDS[scene.kind] * 4);
  });

  it('and SH words of exactly count × the degree’s words', async () => {
    const { scene } = await loadThroughWorker(45, 3000);
    expect(scene.shDegree).toBe(3);
    expect(scene.shRest?.byteLength).toBe(3000 * shWords(3) * 4);
  });
});
