// The product grid (grid.html: twelve <relight-viewer>s, three scenes, four environments, one device) under a memory
// bound (issue 18 §3), in headless Chromium on SwiftShader. Protects:
// - the twelve viewers build each environment once: the shared cache holds the four, within ENVIRONMENT_CACHE_BYTES;
// - once loaded, live GPU bytes are the twelve scenes' own buffers (SplatBuffers.*, at most 40 B a splat) plus the
//   cache's environments plus at most 4 MiB for the rest (the device's BRDF LUT, the drawn viewers' G-buffers, small
//   uniforms): no scene or environment is held twice;
// - the page's JS heap after a forced GC, with the scenes on the GPU, stays far below the scenes' bytes (the main
//   thread keeps no copy of a scene's records).
// The figures (with the peak seen at any animation frame while loading) are printed for docs/RELIABILITY.md.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession, type BrowserSession } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { ENVIRONMENT_CACHE_BYTES } from '../../src/viewer/shared-gpu.ts';
import type { GpuMemorySnapshot } from '../support/gpu-memory-tracker.ts';

const SCENES = ['product', 'spheres', 'chrome-sphere'];
const COUNT = 12;

let session: BrowserSession;

beforeAll(async () => {
  if (!SCENES.every((s) => existsSync(join(REPO_ROOT, `public/scenes/${s}.ply`))))
    await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 180_000);
afterAll(async () => {
  await session?.close();
});

interface Grid {
  tracker: {
    snapshot(): GpuMemorySnapshot;
    byLabel(): { label: string; kind: string; count: number; bytes: number }[];
  };
  peak: { bytes: number; buffers: number; textures: number };
  environmentCache(): Promise<{ keys: string[]; bytes: number }>;
  loaded: number[];
  errors: unknown[];
  count: number;
  allReady: Promise<void>;
}

const MiB = (bytes: number) => (bytes / 1048576).toFixed(1);

describe('the twelve-viewer grid', () => {
  it('loads twelve scenes with each environment built once, GPU and JS memory within the stated bound', async () => {
    // A phone-sized viewport, as the grid test in element.test.ts: off-screen viewers stop drawing; the lazy ones
    // load as they are scrolled to.
    const { page } = await session.open('/tests/browser/pages/grid-memory.html?mode=reference', {
      viewport: { width: 480, height: 300 },
    });
    const cdp = await page.context().newCDPSession(page);
    let heapPeak = 0;
    const heapWatch = setInterval(() => {
      cdp
        .send('Runtime.getHeapUsage')
        .then((h) => {
          heapPeak = Math.max(heapPeak, (h as { usedSize: number }).usedSize);
        })
        .catch(() => undefined);
    }, 250);
    await page.waitForFunction(() => 'allReady' in ((window as unknown as { __grid?: object }).__grid ?? {}));
    const { loads, errors, count } = await page.evaluate(async () => {
      const g = (window as unknown as { __grid: Grid }).__grid;
      for (const v of document.querySelectorAll('relight-viewer')) {
        v.scrollIntoView();
        await new Promise((r) => setTimeout(r, 50));
      }
      await g.allReady;
      return { loads: g.loaded, errors: g.errors, count: g.count };
    });
    expect(count).toBe(COUNT);
    expect(errors).toEqual([]);
    clearInterval(heapWatch);
    await cdp.send('HeapProfiler.collectGarbage');
    const heap = ((await cdp.send('Runtime.getHeapUsage')) as { usedSize: number }).usedSize;
    const grid = await page.evaluate(async () => {
      const g = (window as unknown as { __grid: Grid }).__grid;
      return {
        now: g.tracker.snapshot(),
        peak: g.peak,
        byLabel: g.tracker.byLabel(),
        cache: await g.environmentCache(),
      };
    });
    const fileBytes = SCENES.map((s) => statSync(join(REPO_ROOT, `public/scenes/${s}.ply`)).size);
    const sceneFiles = Array.from({ length: COUNT }, (_, i) => fileBytes[i % SCENES.length]).reduce((a, b) => a + b);
    console.log(
      [
        `${COUNT} viewers, ${loads.reduce((a, b) => a + b)} splats from ${MiB(sceneFiles)} MiB of PLY.`,
        `GPU now ${MiB(grid.now.bytes)} MiB (${grid.now.buffers} buffers, ${grid.now.textures} textures), peak ${MiB(grid.peak.bytes)} MiB.`,
        `Environment cache: ${grid.cache.keys.length} entries, ${MiB(grid.cache.bytes)} MiB.`,
        `JS heap after GC ${MiB(heap)} MiB, peak seen ${MiB(heapPeak)} MiB.`,
        ...grid.byLabel.slice(0, 16).map((g) => `  ${g.kind} ${g.label}: ${g.count} × = ${MiB(g.bytes)} MiB`),
      ].join('\n'),
    );
    // One build per environment: four bundled HDRIs over twelve viewers.
    expect(grid.cache.keys.length).toBe(4);
    expect(grid.cache.bytes).toBeLessThanOrEqual(ENVIRONMENT_CACHE_BYTES);
    const splats = loads.reduce((a, b) => a + b);
    const sceneBytes = grid.byLabel.filter((g) => g.label.startsWith('SplatBuffers.')).reduce((a, g) => a + g.bytes, 0);
    expect(sceneBytes / splats).toBeLessThanOrEqual(40);
    expect(grid.now.bytes - sceneBytes - grid.cache.bytes).toBeGreaterThan(0);
    expect(grid.now.bytes - sceneBytes - grid.cache.bytes).toBeLessThanOrEqual(4 * 1048576);
    expect(heap).toBeLessThan(sceneFiles / 4);
    await page.close();
  }, 900_000);
});
