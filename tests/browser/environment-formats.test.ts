// Environment formats beyond .hdr in <relight-viewer> (headless Chromium, WebGPU on SwiftShader): a JPEG, PNG and
// WebP photo, a gain-map JPEG and an OpenEXR file (tests/fixtures/environments/, scripts/generate-environment-
// fixtures.ts) each light the chrome sphere: its reflections differ from the studio's, drawn without errors; the
// browser's own image decoders run in the environment worker, not on the page; and setEnvironment(bytes of a JPEG),
// the demo's "light it with your own photo", draws the same frame as the JPEG's URL.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { decode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';

const FIXTURES = '/tests/fixtures/environments';

/** Records the name of every Worker the page starts (runs before the page's scripts). */
const COUNT_WORKERS = `
(() => {
  window.__workers = [];
  const Original = window.Worker;
  window.Worker = class extends Original {
    constructor(url, options) { super(url, options); window.__workers.push(options?.name ?? String(url)); }
  };
})();
`;

let session: BrowserSession;
beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/chrome-sphere.ply')))
    await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

interface Shot {
  data: Uint8Array;
  channels: number;
  pixels: number;
}

async function shot(opened: OpenedPage): Promise<Shot> {
  const png = decode(await opened.page.locator('#viewer').screenshot({ type: 'png' }));
  return { data: png.data as Uint8Array, channels: png.channels, pixels: png.width * png.height };
}

function meanDiff(a: Shot, b: Shot): number {
  let sum = 0;
  for (let i = 0; i < a.pixels; i++)
    for (let k = 0; k < 3; k++) sum += Math.abs(a.data[i * a.channels + k]! - b.data[i * b.channels + k]!);
  return sum / (3 * a.pixels);
}

/** Sets attributes and draws; returns the codes of any error events meanwhile. */
async function draw(opened: OpenedPage, attributes: Record<string, string>): Promise<string[]> {
  return opened.page.evaluate(async (attrs) => {
    const v = document.getElementById('viewer') as unknown as HTMLElement & {
      renderFrame(): Promise<void>;
      ready: Promise<void>;
    };
    const codes: string[] = [];
    const onError = (e: Event) => codes.push((e as CustomEvent<{ code: string }>).detail.code);
    v.addEventListener('error', onError);
    // The interaction prompt's wiggle would turn the camera of these pictures.
    for (const [k, val] of Object.entries({ 'interaction-prompt': 'none', ...attrs })) v.setAttribute(k, val);
    await v.ready;
    await v.renderFrame();
    v.removeEventListener('error', onError);
    return codes;
  }, attributes);
}

describe('<relight-viewer> environments in every format', () => {
  it('a JPEG, PNG, WebP, gain-map JPEG and EXR each light the scene, decoded in the environment worker', async () => {
    const opened = await session.open('/index.html', { viewport: { width: 320, height: 240 }, init: COUNT_WORKERS });
    // The demo's hotspots and its interaction prompt (a hand that appears 3 s after load) stay out of the frames.
    await opened.page.evaluate(() => {
      for (const h of document.querySelectorAll('#viewer [slot^="hotspot-"]')) h.remove();
    });
    const scene = {
      'interaction-prompt': 'none',
      mode: 'reference',
      background: 'white',
      src: 'scenes/chrome-sphere.ply',
      'camera-orbit': '0deg 75deg 105%',
      'environment-image': 'studio',
    };
    expect(await draw(opened, scene)).toEqual([]);
    const studio = await shot(opened);
    const frames: Record<string, Shot> = {};
    for (const file of ['sky.jpg', 'sky.png', 'sky.webp', 'sky-gainmap.jpg', 'sky.exr']) {
      // From the studio each time (cached, so cheap): a frame that differs from it shows this file on screen.
      expect(await draw(opened, { 'environment-image': 'studio' })).toEqual([]);
      expect(meanDiff(studio, await shot(opened))).toBe(0);
      expect(await draw(opened, { 'environment-image': `${FIXTURES}/${file}` }), file).toEqual([]);
      frames[file] = await shot(opened);
      const d = meanDiff(studio, frames[file]!);
      console.log(`studio → ${file}: frame Δ ${d.toFixed(3)} (8-bit mean)`);
      expect(d, file).toBeGreaterThan(2);
    }
    const pairs = (['sky.jpg', 'sky.webp', 'sky-gainmap.jpg', 'sky.exr'] as const).map(
      (f) => `png → ${f} Δ ${meanDiff(frames['sky.png']!, frames[f]!).toFixed(3)}`,
    );
    console.log(`between formats: ${pairs.join(', ')}`);
    // The same sky in its LDR encodings lights the sphere alike (lossy JPEG/WebP within a few levels of the PNG);
    // the HDR ones (gain map, EXR) carry the same radiance as each other.
    expect(meanDiff(frames['sky.png']!, frames['sky.jpg']!)).toBeLessThan(3);
    expect(meanDiff(frames['sky.png']!, frames['sky.webp']!)).toBeLessThan(3);
    expect(meanDiff(frames['sky-gainmap.jpg']!, frames['sky.exr']!)).toBeLessThan(3);
    const workers = await opened.page.evaluate(() => (window as unknown as { __workers: string[] }).__workers);
    expect(workers).toContain('relight-environment');
    expect(opened.errors).toEqual([]);

    // setEnvironment with the bytes of a JPEG: the same frame as its URL.
    const codes = await opened.page.evaluate(async (url) => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        setEnvironment(s: Uint8Array): Promise<void>;
        renderFrame(): Promise<void>;
      };
      const codes: string[] = [];
      v.addEventListener('error', (e) => codes.push((e as unknown as CustomEvent<{ code: string }>).detail.code));
      v.setAttribute('environment-image', 'studio');
      await v.renderFrame();
      await v.setEnvironment(new Uint8Array(await (await fetch(url)).arrayBuffer()));
      await v.renderFrame();
      return codes;
    }, `${FIXTURES}/sky.jpg`);
    expect(codes).toEqual([]);
    expect(meanDiff(await shot(opened), frames['sky.jpg']!)).toBeLessThan(0.5);
    await opened.page.close();
  }, 600_000);
});
