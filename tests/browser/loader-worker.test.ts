// The loader's data path in a real browser: Chromium runs the loader as a real module worker
// (startLoaderWorker + SplatLoader), sorts through SortScheduler, uploads to SplatBuffers and draws the
// point preview; the page is tests/browser/pages/loader-worker.ts. Also covers cancellation, error codes,
// a worker started from another origin (the library on a CDN: blob bootstrap + CORS) and loading without
// SharedArrayBuffer / cross-origin isolation.
//
// One dev server, one browser, two pages (the second on another origin), one scene (product.ply, ~22 MB,
// loaded four times in all), so the file stays at a few seconds on a 2-core machine.

import { existsSync, readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  decodePng,
  openPage,
  pixelAt,
  REPO_ROOT,
  startBrowserSession,
  type BrowserSession,
  type OpenedPage,
} from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type {} from './pages/loader-worker.ts'; // window.loaderWorkerTest typing

const PAGE = '/tests/browser/pages/loader-worker.html';
const SCENE = '/scenes/product.ply';
const SCENE_FILE = join(REPO_ROOT, 'public', 'scenes', 'product.ply');

describe('loader worker in Chromium', () => {
  let session: BrowserSession;
  let opened: OpenedPage;
  let expectedCount = 0;
  let fileBytes = 0;

  beforeAll(async () => {
    if (!existsSync(SCENE_FILE)) await generateScenes();
    fileBytes = statSync(SCENE_FILE).size;
    expectedCount = parsePly(readFileSync(SCENE_FILE)).cloud.count;
    session = await startBrowserSession();
    opened = await session.open(PAGE, { viewport: { width: 256, height: 256 } });
    await opened.page.waitForFunction(() => window.loaderWorkerTest !== undefined, undefined, { timeout: 30_000 });
  });

  afterAll(async () => {
    await session?.close();
  });

  it('loads product.ply in the module worker, with progress, into a transferable LoadedScene', async () => {
    const r = await opened.page.evaluate((url) => window.loaderWorkerTest!.load(url), SCENE);
    console.log(
      `[loader] ${r.count} splats in ${r.ms.toFixed(0)} ms (fetch, parse and pack ${r.timings.fetchParseAndPackMs.toFixed(0)}, up axis ${r.timings.upAxisMs.toFixed(0)}, reorder ${r.timings.reorderMs.toFixed(0)}), ${r.progress.length} progress events`,
    );
    expect(r.kind).toBe('ref-gaussian');
    expect(r.count).toBe(expectedCount);
    expect(r.recordsByteLength).toBe(r.count * 32);
    expect(r.recordsIsArrayBuffer).toBe(true);
    expect(r.shDegree).toBe(0); // the file declares degree 3, but its higher bands are all zero
    expect(r.shRestByteLength).toBeNull();
    expect(r.upAxis).toBe('z');
    expect(r.sourceBytes).toBe(fileBytes);

    expect(r.progress.length).toBeGreaterThan(0);
    for (let i = 1; i < r.progress.length; i++) {
      expect(r.progress[i]!.loadedBytes).toBeGreaterThan(r.progress[i - 1]!.loadedBytes);
      expect(r.progress[i]!.splats).toBeGreaterThanOrEqual(r.progress[i - 1]!.splats);
    }
    const last = r.progress[r.progress.length - 1]!;
    expect(last.totalBytes).toBe(fileBytes);
    expect(last.loadedBytes).toBe(fileBytes);
    expect(last.splats).toBe(expectedCount);
    expect(r.progress.every((p) => p.totalBytes === fileBytes && p.loadedBytes <= fileBytes)).toBe(true);
    expect(opened.errors).toEqual([]);
  });

  it('sorts back to front through SortScheduler and uploads the order to the GPU', async () => {
    const r = await opened.page.evaluate(() => window.loaderWorkerTest!.sortAndUpload('precise'));
    console.log(
      `[loader] precise sort of ${r.count} splats: ${r.sortMs.toFixed(1)} ms round trip, depth ${r.firstDepth.toFixed(3)} → ${r.lastDepth.toFixed(3)}, ${r.rawIncreases} quantisation-level ties`,
    );
    expect(r.visible).toBe(expectedCount); // the camera is outside the car: everything is in front of it
    expect(r.isPermutation).toBe(true);
    expect(r.inversions).toBe(0);
    expect(r.firstDepth).toBeGreaterThan(r.lastDepth);
    expect(r.gpuOrderMatches).toBe(true);
    expect(r.gpuErrors).toEqual([]);

    expect(r.implementation).toBe('js');
    // fast and balanced run in WebAssembly SIMD inside the browser's worker (the page's CSP allows it).
    for (const precision of ['fast', 'balanced'] as const) {
      const other = await opened.page.evaluate((p) => window.loaderWorkerTest!.sortAndUpload(p), precision);
      expect(other.implementation, precision).toBe('wasm');
      expect(other.visible, precision).toBe(expectedCount);
      expect(other.isPermutation, precision).toBe(true);
      expect(other.inversions, precision).toBe(0);
      expect(other.gpuOrderMatches, precision).toBe(true);
    }
    expect(opened.errors).toEqual([]);
  });

  it('draws the point preview of the sorted scene', async () => {
    // Re-upload the precise order (the balanced one is on the GPU now).
    await opened.page.evaluate(() => window.loaderWorkerTest!.sortAndUpload('precise'));
    const r = await opened.page.evaluate(() => window.loaderWorkerTest!.renderPreview());
    expect(r.visible).toBe(expectedCount);
    expect(r.gpuErrors).toEqual([]);
    const img = decodePng(await opened.page.locator('#preview').screenshot({ type: 'png' }));
    expect([img.width, img.height]).toEqual([256, 256]);

    // PointPreviewPass's default clear colour, (0.09, 0.095, 0.105) in 8 bits.
    const background = [23, 24, 27];
    const isBackground = (p: number[]) => p.slice(0, 3).every((v, i) => Math.abs(v - background[i]!) <= 3);
    for (const [x, y] of [
      [2, 2],
      [253, 2],
      [2, 253],
      [253, 253],
    ] as const) {
      expect(isBackground(pixelAt(img, x, y)), `corner (${x}, ${y}) = ${pixelAt(img, x, y)}`).toBe(true);
    }
    let object = 0;
    let red = 0;
    let minX = 256,
      maxX = -1,
      minY = 256,
      maxY = -1;
    for (let y = 0; y < img.height; y++) {
      for (let x = 0; x < img.width; x++) {
        const p = pixelAt(img, x, y);
        if (isBackground(p)) continue;
        object++;
        if (p[0] > 90 && p[0] > 2 * p[1] && p[0] > 2 * p[2]) red++; // the coupe's paint
        minX = Math.min(minX, x);
        maxX = Math.max(maxX, x);
        minY = Math.min(minY, y);
        maxY = Math.max(maxY, y);
      }
    }
    console.log(`[preview] ${object} object pixels (${red} red), bbox x ${minX}–${maxX}, y ${minY}–${maxY}`);
    // The car fills a good part of the frame, centred, and its body is red.
    expect(object).toBeGreaterThan(0.15 * 256 * 256);
    expect(red).toBeGreaterThan(0.3 * object);
    expect(isBackground(pixelAt(img, 128, 128))).toBe(false);
    expect(maxX - minX).toBeGreaterThan(128);
    expect((minX + maxX) / 2).toBeGreaterThan(64);
    expect((minX + maxX) / 2).toBeLessThan(192);
    expect(opened.errors).toEqual([]);
  });

  it('rejects a load with code "aborted" when a newer one starts before it finishes', async () => {
    const r = await opened.page.evaluate((url) => window.loaderWorkerTest!.abortRace(url), SCENE);
    expect(r.first).toMatchObject({ isRelightError: true, code: 'aborted' });
    expect(r.second).toEqual({ count: expectedCount });
    expect(opened.errors).toEqual([]);
  });

  it('reports a bad URL as fetch-failed and a file of no supported format as format-unknown, without a page error', async () => {
    const missing = await opened.page.evaluate(() =>
      window.loaderWorkerTest!.loadError({ url: '/scenes/no-such-scene.ply' }),
    );
    expect(missing).toMatchObject({ isRelightError: true, name: 'RelightError', code: 'fetch-failed' });
    expect(missing!.message).toContain('404');
    const html = await opened.page.evaluate((url) => window.loaderWorkerTest!.loadError({ url }), PAGE);
    expect(html).toMatchObject({ isRelightError: true, code: 'format-unknown' });
    const text = await opened.page.evaluate(() => window.loaderWorkerTest!.loadError({ text: 'hello, not a ply\n' }));
    expect(text).toMatchObject({ isRelightError: true, code: 'format-unknown' });
    expect(opened.logs.filter((l) => l.startsWith('pageerror'))).toEqual([]);
    // The only console error allowed is Chromium's own note about the 404.
    expect(opened.errors.filter((e) => !/404/.test(e))).toEqual([]);
  });

  it('starts the worker from another origin (library on a CDN) through a blob bootstrap', async () => {
    // The "CDN" is the dev server reached as 127.0.0.1, the "shop page" the same server as localhost:
    // different origins. Vite's dev server answers localhost / 127.0.0.1 origins with CORS headers by
    // default (server.cors), which the cross-origin module import in the worker needs.
    const port = new URL(session.server.origin).port;
    const pageOrigin = `http://localhost:${port}`;
    const workerUrl = `${session.server.origin}/src/loader/loader-worker.ts`;
    const head = await fetch(workerUrl, { headers: { Origin: pageOrigin } });
    expect(head.status).toBe(200);
    expect(head.headers.get('access-control-allow-origin')).toBe(pageOrigin);

    const shop = await openPage(session.browser, `${pageOrigin}${PAGE}`, { viewport: { width: 64, height: 64 } });
    try {
      await shop.page.waitForFunction(() => window.loaderWorkerTest !== undefined, undefined, { timeout: 30_000 });
      const r = await shop.page.evaluate(({ w, s }) => window.loaderWorkerTest!.workerUrlLoad(w, s), {
        w: workerUrl,
        s: SCENE,
      });
      expect(r).toEqual({ count: expectedCount, blobBootstrap: true, workerOrigin: session.server.origin });
      const iso = await shop.page.evaluate(() => window.loaderWorkerTest!.isolation());
      expect(iso.origin).toBe(pageOrigin);
      expect(shop.errors).toEqual([]);
    } finally {
      await shop.page.close();
    }
  });

  it('needs neither SharedArrayBuffer nor cross-origin isolation', async () => {
    const iso = await opened.page.evaluate(() => window.loaderWorkerTest!.isolation());
    expect(iso.crossOriginIsolated).toBe(false);
    // Chromium only defines SharedArrayBuffer in cross-origin isolated pages; every load above ran without it.
    expect(iso.sharedArrayBufferDefined).toBe(false);
    const r = await opened.page.evaluate((url) => window.loaderWorkerTest!.load(url), SCENE);
    expect(r.count).toBe(expectedCount);
    expect(r.recordsIsArrayBuffer).toBe(true);
  });
});
