// Frame time of the same capture drawn by us and by PlayCanvas's WebGPU gsplat renderer in one headless Chromium
// (bench/pages/draw.ts): guitar.ply at one size and view, our colour path, our relit path (studio and reference
// shading, precise and compact G-buffer layouts, the capture's splats as surfels) and PlayCanvas's default (unified)
// gsplat renderer, alternating frame by frame. Sorting is outside the timed frames for every renderer (ours sorted
// once; PlayCanvas's worker finished).
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { startBrowserSession } from '../tests/browser/harness.ts';
import type { DrawBenchApi, DrawRenderer, DrawSetup, DrawSetupResult } from './pages/draw.ts';
import { fmt, spread, summarize, table, type Sample } from './lib/stats.ts';

export interface DrawBenchOptions {
  readonly root: string;
  readonly width: number;
  readonly height: number;
  readonly frames: number;
  /** Where to write one screenshot per renderer family (for a look that both drew the same thing), or null. */
  readonly screenshotDir: string | null;
}

const RENDERERS: readonly DrawRenderer[] = [
  'playcanvas',
  'ours colour',
  'ours relit studio',
  'ours relit reference',
  'ours relit studio, compact',
  'ours relit reference, compact',
];

/** Our frame targets' bytes per pixel: G-buffer (src/render/gbuffer-pass.ts's layouts) + the 4 B output. */
function targetBytes(r: DrawRenderer): number | null {
  return r === 'playcanvas' ? null : r === 'ours colour' ? 8 + 4 : r.endsWith('compact') ? 16 + 4 : 24 + 4;
}

function sceneBytes(setup: DrawSetupResult, r: DrawRenderer): number {
  return r === 'playcanvas'
    ? setup.sceneGpuBytes.playcanvas
    : r === 'ours colour'
      ? setup.sceneGpuBytes.oursColour
      : setup.sceneGpuBytes.oursRelit;
}

/** The compact G-buffer's rows and the precise path each is compared with (image PSNR). */
const COMPACT_OF: Partial<Record<DrawRenderer, DrawRenderer>> = {
  'ours relit studio, compact': 'ours relit studio',
  'ours relit reference, compact': 'ours relit reference',
};

interface Row {
  renderer: DrawRenderer;
  /** Image PSNR against the precise G-buffer's frame (compact rows only). */
  psnrVsPrecise: number | null;
  frameMs: Sample;
  /** This renderer's frame time over PlayCanvas's, frame by frame in the same run (median of the per-round ratios). */
  overPlayCanvas: Sample | null;
}

export async function runDrawBench(o: DrawBenchOptions): Promise<{ markdown: string; json: Record<string, unknown> }> {
  const guitar = join(o.root, '..', 'shared', 'scenes', 'guitar.ply');
  if (!existsSync(guitar))
    return { markdown: 'Skipped: tests/fixtures/scenes/guitar.ply is missing.', json: { skipped: true } };
  const session = await startBrowserSession();
  try {
    const opened = await session.open('/bench/pages/draw.html', { viewport: { width: o.width, height: o.height } });
    const { page } = opened;
    const camera: DrawSetup['camera'] = {
      eye: [1.5, -2.4, 5.5],
      target: [0.08, -2.0, 0.2],
      up: [0, -1, 0],
      fovyDeg: 45,
    };
    const setup: DrawSetupResult = await page.evaluate(
      (s) => (window as unknown as { drawBench: DrawBenchApi }).drawBench.setup(s),
      { scene: '/tests/fixtures/scenes/guitar.ply', width: o.width, height: o.height, camera },
    );
    const times = new Map<DrawRenderer, number[]>(RENDERERS.map((r) => [r, []]));
    const ratios = new Map<DrawRenderer, number[]>(RENDERERS.map((r) => [r, []]));
    // One warm-up round, then `frames` rounds; the order within a round rotates so none always goes first.
    for (let round = -1; round < o.frames; round++) {
      const order = RENDERERS.map((_, i) => RENDERERS[(i + Math.max(0, round)) % RENDERERS.length]);
      const ms = new Map<DrawRenderer, number>();
      for (const r of order)
        ms.set(r, await page.evaluate((w) => (window as unknown as { drawBench: DrawBenchApi }).drawBench.frame(w), r));
      if (round < 0) continue;
      for (const r of RENDERERS) {
        times.get(r)!.push(ms.get(r)!);
        ratios.get(r)!.push(ms.get(r)! / ms.get('playcanvas')!);
      }
    }
    if (o.screenshotDir) {
      for (const which of ['ours', 'playcanvas'] as const) {
        await page.evaluate((w) => (window as unknown as { drawBench: DrawBenchApi }).drawBench.show(w), which);
        if (which === 'ours')
          await page.evaluate(() => (window as unknown as { drawBench: DrawBenchApi }).drawBench.frame('ours colour'));
        else
          await page.evaluate(() => (window as unknown as { drawBench: DrawBenchApi }).drawBench.frame('playcanvas'));
        await page.locator(`#${which}`).screenshot({ path: join(o.screenshotDir, `draw-${which}.png`) });
      }
    }
    const psnrs = new Map<DrawRenderer, number>();
    for (const [r, precise] of Object.entries(COMPACT_OF) as [DrawRenderer, DrawRenderer][]) {
      psnrs.set(
        r,
        await page.evaluate(([a, b]) => (window as unknown as { drawBench: DrawBenchApi }).drawBench.psnr(a, b), [
          r,
          precise,
        ] as const),
      );
    }
    await page.close();
    const rows: Row[] = RENDERERS.map((r) => ({
      renderer: r,
      frameMs: summarize(times.get(r)!),
      overPlayCanvas: r === 'playcanvas' ? null : summarize(ratios.get(r)!),
      psnrVsPrecise: psnrs.get(r) ?? null,
    }));
    const markdown =
      `guitar.ply (${setup.splats.toLocaleString('en')} splats, ${setup.visible.toLocaleString('en')} in front of the camera) at ${o.width}×${o.height} in headless Chromium ` +
      `(adapter: ${setup.adapter}); PlayCanvas ${setup.playcanvas.version} (${setup.playcanvas.deviceType}, unified gsplat: ${setup.playcanvas.unified}). ` +
      `Wall ms from a frame's first command to onSubmittedWorkDone, median (min–max) of ${o.frames} rounds; the ratio is per round.\n\n` +
      table(
        [
          'renderer',
          'frame ms',
          '× PlayCanvas',
          'scene GPU B/splat',
          'frame targets B/pixel',
          'image PSNR vs precise G-buffer',
        ],
        rows.map((r) => [
          r.renderer,
          spread(r.frameMs),
          r.overPlayCanvas
            ? `${fmt(r.overPlayCanvas.median)} (${fmt(r.overPlayCanvas.min)}–${fmt(r.overPlayCanvas.max)})`
            : '1',
          fmt(sceneBytes(setup, r.renderer) / setup.splats, 1),
          targetBytes(r.renderer)?.toString() ?? '–',
          r.psnrVsPrecise === null ? '–' : `${r.psnrVsPrecise.toFixed(1)} dB`,
        ]),
      ) +
      '\n\nScene GPU bytes: buffers and textures each device holds for the splats (counted by wrapping createBuffer/createTexture), ' +
      'ours the uploaded records, SH and order; PlayCanvas everything loading and drawing the splats added after an empty frame. ' +
      'Frame targets (ours: G-buffer + output) are not in the scene bytes; `compact` is the 16 B/pixel G-buffer layout (src/render/gbuffer-pass.ts).' +
      (setup.unknownFormats.length ? ` Formats counted as 4 B/texel: ${setup.unknownFormats.join(', ')}.` : '');
    return { markdown, json: { scene: 'guitar.ply', width: o.width, height: o.height, ...setup, rows } };
  } finally {
    await session.close();
  }
}
