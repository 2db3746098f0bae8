// The dynamic render scale of <relight-viewer> (src/viewer/render-scale.ts applied in src/ui/relight-viewer.ts) in
// headless Chromium: with every frame made slow by a busy-wait in the page's own animation-frame callback, the
// element steps its canvas's backing size down (render-scale events with scale < 1, reason slow-frames) to the
// floor and no further; a higher minimumRenderScale lifts it at once; a still (auto-rotate off) is drawn at full
// size and the measured scale returns with the motion; without the throttle it steps back up to 1 and stays.
// The CSS size never changes. SwiftShader on the shared test machine draws this page at a few frames a second, far
// from the default 30 fps target, so the page sets RelightViewerElement.renderScaleTargetMs to 600 ms: slow above
// 750 ms (the throttle makes every frame take over 1 s), fast below 360 ms (the page's frames unthrottled).
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { startBrowserSession, type BrowserSession } from './harness.ts';

let session: BrowserSession;

beforeAll(async () => {
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

interface Detail {
  reason: string;
  scale: number;
  pixelRatio: number;
  renderedDpr: number;
  minimumDpr: number;
  reportedDpr: number;
  pixelWidth: number;
  pixelHeight: number;
}

describe('<relight-viewer> dynamic render scale', () => {
  it('steps down under throttled frames to the floor, and back up to 1 once the throttle is gone', async () => {
    const opened = await session.open('/tests/browser/pages/render-scale.html', {
      viewport: { width: 320, height: 240 },
    });
    const { page } = opened;
    await page.evaluate(async () => {
      const v = document.getElementById('viewer') as HTMLElement & { renderFrame(): Promise<void> };
      const w = window as unknown as { scaleEvents: unknown[] };
      w.scaleEvents = [];
      (customElements.get('relight-viewer') as unknown as { renderScaleTargetMs: number }).renderScaleTargetMs = 600;
      v.addEventListener('render-scale', (e) => w.scaleEvents.push((e as CustomEvent).detail));
      v.setAttribute('src', '/tests/fixtures/formats/guitar-3k.ply');
      await v.renderFrame();
    });
    const canvasSize = () =>
      page.evaluate(() => {
        const v = document.getElementById('viewer')!;
        const c = v.shadowRoot!.querySelector('canvas')!;
        const r = c.getBoundingClientRect();
        return { width: c.width, height: c.height, cssWidth: r.width, cssHeight: r.height };
      });
    const events = () => page.evaluate(() => (window as unknown as { scaleEvents: Detail[] }).scaleEvents);
    /** Waits (polling, at most `seconds`) until the last render-scale event satisfies `done`. */
    const waitFor = (done: string, seconds: number) =>
      page.evaluate(
        async ({ done, seconds }) => {
          const w = window as unknown as { scaleEvents: { scale: number; reason: string }[] };
          const test = new Function('e', `return ${done}`) as (e: unknown) => boolean;
          const end = performance.now() + seconds * 1000;
          while (performance.now() < end) {
            const last = w.scaleEvents[w.scaleEvents.length - 1];
            if (last && test(last)) return true;
            await new Promise((r) => setTimeout(r, 100));
          }
          return false;
        },
        { done, seconds },
      );

    const full = await canvasSize();
    expect(full).toEqual({ width: 240, height: 160, cssWidth: 240, cssHeight: 160 });
    expect(await events()).toEqual([]);

    // Throttled: each frame busy-waits 1000 ms, above the 750 ms slow threshold.
    await page.evaluate(() => {
      (window as unknown as { throttleFrames(ms: number): void }).throttleFrames(1000);
      document.getElementById('viewer')!.setAttribute('auto-rotate', '');
    });
    expect(await waitFor('e.scale === 0.5', 150)).toBe(true);
    const down = await events();
    expect(down.length).toBeGreaterThanOrEqual(3);
    for (const e of down) {
      expect(e.reason).toBe('slow-frames');
      expect(e.scale).toBeLessThan(1);
      expect(e.scale).toBeGreaterThanOrEqual(0.5);
      expect(e.pixelRatio).toBeCloseTo(e.scale, 12); // device pixel ratio 1
      expect(e.renderedDpr).toBe(e.pixelRatio);
      expect(e.minimumDpr).toBe(0.5);
      expect(e.reportedDpr).toBe(1);
      expect(e.pixelWidth).toBe(Math.round(240 * e.scale));
      expect(e.pixelHeight).toBe(Math.round(160 * e.scale));
    }
    // Each event a step down: strictly decreasing.
    for (let i = 1; i < down.length; i++) expect(down[i].scale).toBeLessThan(down[i - 1].scale);
    // The floor holds: more slow frames change nothing, the canvas is at half its size, the CSS box unchanged.
    await page.waitForTimeout(12_000);
    expect((await events()).length).toBe(down.length);
    expect(await canvasSize()).toEqual({ width: 120, height: 80, cssWidth: 240, cssHeight: 160 });

    // A higher floor for every viewer lifts it at once; lowered again, the slow frames take it back down.
    const setFloor = (floor: number) =>
      page.evaluate((floor) => {
        (customElements.get('relight-viewer') as unknown as { minimumRenderScale: number }).minimumRenderScale = floor;
      }, floor);
    await setFloor(0.75);
    expect(await waitFor("e.reason === 'minimum-changed'", 30)).toBe(true);
    const lifted = (await events()).at(-1)!;
    expect(lifted).toMatchObject({ reason: 'minimum-changed', scale: 0.75, minimumDpr: 0.75, pixelWidth: 180 });
    expect((await canvasSize()).width).toBe(180);
    await setFloor(0.5);
    expect(await waitFor('e.scale === 0.5', 150)).toBe(true);
    const throttled = await events();
    expect(throttled.slice(down.length + 1).every((e) => e.reason === 'slow-frames')).toBe(true);

    // The motion stopped, the still is drawn at full resolution; moving again, the measured scale is back.
    await page.evaluate(() => document.getElementById('viewer')!.removeAttribute('auto-rotate'));
    expect(await waitFor("e.reason === 'settled'", 30)).toBe(true);
    expect((await events()).at(-1)).toMatchObject({ scale: 1, pixelRatio: 1, pixelWidth: 240, pixelHeight: 160 });
    await page.waitForTimeout(1000);
    expect(await canvasSize()).toEqual(full);
    await page.evaluate(() => document.getElementById('viewer')!.setAttribute('auto-rotate', ''));
    expect(await waitFor("e.reason === 'animating'", 30)).toBe(true);
    expect((await events()).at(-1)).toMatchObject({ scale: 0.5, pixelWidth: 120, pixelHeight: 80 });
    const resumed = await events();

    // The throttle removed: frames are fast again, and the scale steps back up to 1, then stays there.
    await page.evaluate(() => (window as unknown as { throttleFrames(ms: number): void }).throttleFrames(0));
    const back = await waitFor('e.scale === 1', 150);
    await page.waitForTimeout(5000);
    const all = await events();
    console.log(
      `render-scale events: ${all.map((e) => `${e.reason} ${e.scale.toFixed(3)} (${e.pixelWidth}×${e.pixelHeight})`).join(', ')}`,
    );
    expect(back).toBe(true);
    const up = all.slice(resumed.length);
    expect(up.map((e) => e.reason)).toEqual(['headroom', 'headroom', 'headroom']);
    expect(up.map((e) => e.pixelWidth)).toEqual([150, 188, 240]); // 240 × 0.625, × 0.78125, × 1
    expect(await canvasSize()).toEqual(full);
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 500_000);
});
