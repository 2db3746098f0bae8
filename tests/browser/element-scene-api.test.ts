// The element's scene queries and loading rows of model-viewer, in headless Chromium (WebGPU on SwiftShader):
// getDimensions() / getBoundingBoxCenter() / getIdealAspect() against the test scene's known bounds, in the displayed
// axes after the up axis; modelIsVisible and `model-visibility` as the element scrolls out of view and back;
// `preload` on an eager viewer below the fold; with-credentials as the credentials the requests carry.
// The page is tests/browser/pages/element-scene-api.ts.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { SCENES, generateScenes } from '../../scripts/generate-scenes.ts';
import type {} from './pages/element-scene-api.ts'; // window.sceneApi typing

const PAGE = '/tests/browser/pages/element-scene-api.html';

let session: BrowserSession;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/spheres.ply'))) await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

async function open(): Promise<OpenedPage> {
  const opened = await session.open(PAGE, { viewport: { width: 320, height: 240 } });
  await opened.page.evaluate(() => window.sceneApi.defined);
  return opened;
}

/** The spheres scene's centre box as the generator wrote it (no strays: the robust box is the whole one). */
function spheresBounds(): { min: readonly number[]; max: readonly number[] } {
  const entry = SCENES.find((s) => s.name === 'spheres')!;
  return entry.build().description.bounds;
}

/** Size and centre along (right, up, front) for a scene up axis, re-derived here from the axes' definitions. */
function displayed(bounds: { min: readonly number[]; max: readonly number[] }, up: string) {
  const size = [0, 1, 2].map((a) => bounds.max[a] - bounds.min[a]);
  const c = [0, 1, 2].map((a) => (bounds.min[a] + bounds.max[a]) / 2);
  // y up: x right, z front; -y up (COLMAP): x right, −z front; z up (Blender): x right, −y front.
  if (up === 'y') return { size, center: c };
  if (up === '-y') return { size, center: [c[0], -c[1], -c[2]] };
  return { size: [size[0], size[2], size[1]], center: [c[0], c[2], -c[1]] };
}

describe('<relight-viewer> scene queries', () => {
  it('getDimensions and getBoundingBoxCenter give the scene box in the displayed axes; getIdealAspect its aspect', async () => {
    const opened = await open();
    const r = await opened.page.evaluate(async () => {
      const el = window.sceneApi.make({ loading: 'eager', src: '/scenes/spheres.ply' });
      const v = (p: { x: number; y: number; z: number; toString(): string }) => ({
        xyz: [p.x, p.y, p.z],
        text: p.toString(),
      });
      const before = { size: v(el.getDimensions()), center: v(el.getBoundingBoxCenter()), aspect: el.getIdealAspect() };
      const { upAxis } = await new Promise<{ upAxis: string }>((resolve) =>
        el.addEventListener('load', (e) => resolve(e.detail), { once: true }),
      );
      const loaded = { size: v(el.getDimensions()), center: v(el.getBoundingBoxCenter()), aspect: el.getIdealAspect() };
      el.setAttribute('up-axis', 'z');
      const zUp = { size: v(el.getDimensions()), center: v(el.getBoundingBoxCenter()), aspect: el.getIdealAspect() };
      return { before, upAxis, loaded, zUp };
    });
    expect(r.before).toEqual({
      size: { xyz: [0, 0, 0], text: '0m 0m 0m' },
      center: { xyz: [0, 0, 0], text: '0m 0m 0m' },
      aspect: null,
    });
    const bounds = spheresBounds();
    for (const [got, up] of [
      [r.loaded, r.upAxis],
      [r.zUp, 'z'],
    ] as const) {
      const want = displayed(bounds, up);
      for (let a = 0; a < 3; a++) {
        expect(got.size.xyz[a]).toBeCloseTo(want.size[a], 5);
        expect(got.center.xyz[a]).toBeCloseTo(want.center[a], 5);
      }
      expect(got.size.text).toBe(`${got.size.xyz[0]}m ${got.size.xyz[1]}m ${got.size.xyz[2]}m`);
      // The widest horizontal extent over the vertical one: what toBlob({ idealAspect: true }) crops to.
      expect(got.aspect).toBeCloseTo(Math.max(want.size[0], want.size[2]) / want.size[1], 5);
    }
    expect(r.zUp.size.xyz).not.toEqual(r.loaded.size.xyz); // the spheres are not a cube: the axes matter
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('an eager viewer below the fold fires preload, loaded and sorted but not visible; model-visibility follows the scroll', async () => {
    const opened = await open();
    const { page } = opened;
    await page.evaluate(() => {
      window.sceneApi.make({ loading: 'eager', src: '/scenes/spheres.ply' }, 1);
    });
    const events = () =>
      page.evaluate(() => [...window.sceneApi.events.get(document.querySelector('relight-viewer')!)!]);
    const state = () =>
      page.evaluate(() => {
        const el = document.querySelector('relight-viewer')!;
        return { visible: el.modelIsVisible, events: [...window.sceneApi.events.get(el)!] };
      });
    await page.waitForFunction(
      () => window.sceneApi.events.get(document.querySelector('relight-viewer')!)!.length >= 2,
      {
        timeout: 240_000,
      },
    );
    await page.evaluate(() => document.querySelector('relight-viewer')!.ready);
    // Off-screen: loaded and sorted (preload), never drawn, so not visible.
    expect(await state()).toEqual({ visible: false, events: ['load', 'preload'] });
    await page.evaluate(() => document.querySelector('relight-viewer')!.scrollIntoView());
    await page.waitForFunction(() => document.querySelector('relight-viewer')!.modelIsVisible, { timeout: 120_000 });
    expect(await events()).toEqual(['load', 'preload', 'model-visibility:true']);
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.waitForFunction(() => !document.querySelector('relight-viewer')!.modelIsVisible, { timeout: 60_000 });
    await page.evaluate(() => document.querySelector('relight-viewer')!.scrollIntoView());
    await page.waitForFunction(() => document.querySelector('relight-viewer')!.modelIsVisible, { timeout: 60_000 });
    expect(await events()).toEqual([
      'load',
      'preload',
      'model-visibility:true',
      'model-visibility:false',
      'model-visibility:true',
    ]);
    // A new src: the old scene is gone at once (not visible), the new one is told again once drawn.
    await page.evaluate(() => document.querySelector('relight-viewer')!.setAttribute('src', '/scenes/product.ply'));
    await page.waitForFunction(
      () => window.sceneApi.events.get(document.querySelector('relight-viewer')!)!.length >= 9,
      { timeout: 240_000 },
    );
    const after = (await events()).slice(5);
    // Hidden at once; shown again once drawn (a streaming preview's frame counts), and preload after load.
    expect(after[0]).toBe('model-visibility:false');
    expect([...after].sort()).toEqual(['load', 'model-visibility:false', 'model-visibility:true', 'preload']);
    expect(after.indexOf('preload')).toBeGreaterThan(after.indexOf('load'));
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 600_000);

  it('with-credentials fetches the scene and its environment with credentials: include, else same-origin', async () => {
    const opened = await open();
    const { page } = opened;
    const origin = new URL(page.url()).origin;
    const cdn = 'https://assets.test';
    await page
      .context()
      .addCookies([
        { name: 'shop-session', value: 'abc123', domain: 'assets.test', path: '/', secure: true, sameSite: 'None' },
      ]);
    const seen: { url: string; cookie: string | null }[] = [];
    const files: Record<string, Buffer> = {
      '/spheres.ply': readFileSync(join(REPO_ROOT, 'public/scenes/spheres.ply')),
      '/room.hdr': readFileSync(join(REPO_ROOT, 'public/hdri/studio.hdr')),
    };
    await page.route(`${cdn}/**`, async (route) => {
      const request = route.request();
      const path = new URL(request.url()).pathname;
      seen.push({ url: path, cookie: (await request.allHeaders()).cookie ?? null });
      await route.fulfill({
        status: 200,
        headers: {
          'access-control-allow-origin': origin,
          'access-control-allow-credentials': 'true',
          'content-type': 'application/octet-stream',
        },
        body: files[path],
      });
    });
    const run = (attributes: Record<string, string>) =>
      page.evaluate(async (attributes) => {
        const el = window.sceneApi.make({
          loading: 'eager',
          src: 'https://assets.test/spheres.ply',
          'environment-image': 'https://assets.test/room.hdr',
          ...attributes,
        });
        await el.ready;
        const events = [...window.sceneApi.events.get(el)!];
        el.remove();
        return events;
      }, attributes);
    expect(await run({})).toEqual(['load', 'preload']);
    const plain = seen.splice(0);
    expect(await run({ 'with-credentials': '' })).toEqual(['load', 'preload']);
    const credentialed = seen.splice(0);
    const byFile = (list: typeof seen) => Object.fromEntries(list.map((s) => [s.url, s.cookie]));
    // Cross-origin without with-credentials: no cookie (fetch's same-origin mode); with it: the page's cookie.
    expect(byFile(plain)).toEqual({ '/spheres.ply': null, '/room.hdr': null });
    expect(byFile(credentialed)).toEqual({
      '/spheres.ply': 'shop-session=abc123',
      '/room.hdr': 'shop-session=abc123',
    });
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 600_000);
});
