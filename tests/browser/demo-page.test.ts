// The demo product page (index.html, what `npm start` serves) as shoppers see it (issue 17, item 9, defect 6):
// at phone and desktop sizes in both orientations the viewer is on screen within the width, nothing scrolls
// sideways, the title and the environment thumbnails can be reached, and the product is drawn; every product the page
// offers loads on a fresh checkout (after the same asset step as `npm start`) and the title follows it; the
// thumbnails follow environment switches made through the API; a photo lights the product or is refused in words; and
// the page never asks for something that is not there.
//
// Regenerate the goldens (after a deliberate change to the page or the rendering; look at them before committing):
//   UPDATE_GOLDENS=1 node scripts/test.mjs tests/browser/demo-page.test.ts
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { decode, encode } from 'fast-png';
import type { Page } from 'playwright-core';
import { REPO_ROOT, startBrowserSession, type BrowserSession } from './harness.ts';
import { DELTA_E, MAX_DELTA_E, MAX_DIFFERENT, compareImages } from './image-compare.ts';
import { PRODUCTS } from '../../demo/catalogue.ts';

const GOLDENS = join(REPO_ROOT, 'tests/browser/goldens');
const UPDATE = process.env.UPDATE_GOLDENS === '1';

let session: BrowserSession;

beforeAll(async () => {
  // The asset step `npm start` runs first (prestart), so the page is tested as a fresh clone serves it.
  const prepared = spawnSync(process.execPath, [join(REPO_ROOT, 'scripts/prepare-demo-assets.mjs')], {
    cwd: REPO_ROOT,
    encoding: 'utf8',
  });
  if (prepared.status !== 0) throw new Error(`prepare-demo-assets failed: ${prepared.stdout}${prepared.stderr}`);
  session = await startBrowserSession();
}, 180_000);
afterAll(async () => {
  await session?.close();
});

/**
 * Requests that failed or were answered with an error status, from now on. A request the browser logs as
 * net::ERR_ABORTED is left to element-network.test.ts, which checks every fetch completes: here the page's own
 * product switches may cancel a load in flight, which is expected.
 */
function recordBadRequests(page: Page): string[] {
  const bad: string[] = [];
  page.on('requestfailed', (r) => {
    const reason = r.failure()?.errorText ?? 'failed';
    if (reason !== 'net::ERR_ABORTED') bad.push(`${r.url()}: ${reason}`);
  });
  page.on('response', (r) => {
    if (r.status() >= 400) bad.push(`${r.url()}: HTTP ${r.status()}`);
  });
  return bad;
}

/** Sets `mode="reference"` on the viewer as the parser creates it, before the element upgrades (a fast build). */
const REFERENCE_MODE = `
new MutationObserver((records, observer) => {
  const v = document.getElementById('viewer');
  if (v) { v.setAttribute('mode', 'reference'); observer.disconnect(); }
}).observe(document, { childList: true, subtree: true });
`;

/** Sets `interaction-prompt="none"` on the viewer as the parser creates it, before the element upgrades. */
const NO_INTERACTION_PROMPT = `
new MutationObserver((records, observer) => {
  const v = document.getElementById('viewer');
  if (v) { v.setAttribute('interaction-prompt', 'none'); observer.disconnect(); }
}).observe(document, { childList: true, subtree: true });
`;

interface Layout {
  innerWidth: number;
  innerHeight: number;
  scrollWidth: number;
  viewer: { left: number; top: number; right: number; bottom: number };
  /** The title and each thumbnail after scrolling it into view: its box, and whether the viewport holds it. */
  reachable: { what: string; left: number; right: number; width: number; inView: boolean }[];
  thumbnailsLoaded: boolean;
}

async function measure(page: Page): Promise<Layout> {
  return page.evaluate(async () => {
    const box = (el: Element) => el.getBoundingClientRect();
    const viewer = box(document.getElementById('viewer')!);
    const targets: [string, Element][] = [
      ['title', document.getElementById('title')!],
      ...[...document.querySelectorAll('#env-picker button')].map((b, i) => [`thumbnail ${i}`, b] as [string, Element]),
    ];
    const reachable = targets.map(([what, el]) => {
      el.scrollIntoView({ block: 'nearest', inline: 'nearest' });
      const r = box(el);
      const inView =
        r.width > 0 && r.height > 0 && r.left >= 0 && r.right <= innerWidth && r.top >= 0 && r.bottom <= innerHeight;
      return { what, left: r.left, right: r.right, width: r.width, inView };
    });
    window.scrollTo(0, 0);
    const images = [...document.querySelectorAll<HTMLImageElement>('#env-picker img')];
    await Promise.all(images.map((img) => img.decode().catch(() => undefined)));
    return {
      innerWidth,
      innerHeight,
      scrollWidth: document.documentElement.scrollWidth,
      viewer: { left: viewer.left, top: viewer.top, right: viewer.right, bottom: viewer.bottom },
      reachable,
      thumbnailsLoaded: images.length > 0 && images.every((img) => img.complete && img.naturalWidth > 0),
    };
  });
}

/** The share of the viewer's pixels that are not its white background (the product drawn). */
async function productCoverage(page: Page): Promise<number> {
  const png = decode(await page.locator('#viewer').screenshot({ type: 'png' }));
  const c = png.channels;
  let drawn = 0;
  for (let i = 0; i < png.width * png.height; i++) {
    const [r, g, b] = [png.data[i * c], png.data[i * c + 1], png.data[i * c + 2]];
    if (Math.max(255 - r, 255 - g, 255 - b) > 24) drawn++;
  }
  return drawn / (png.width * png.height);
}

const SIZES = [
  { name: 'phone-portrait', width: 390, height: 844 },
  { name: 'phone-landscape', width: 844, height: 390 },
  { name: 'desktop-landscape', width: 1280, height: 800 },
  { name: 'desktop-portrait', width: 800, height: 1280 },
] as const;

describe('the demo product page', () => {
  it('at phone and desktop sizes, both orientations: the viewer fits, nothing scrolls sideways, the title and thumbnails are reachable, the product is drawn, nothing 404s', async () => {
    const first = SIZES[0];
    // The screenshots show the page as it loads, without the prompt that camera-controls adds 3 s after the load
    // (when it appears in a screenshot depends only on how long the sizes before took to draw).
    const opened = await session.open('/index.html', {
      viewport: { width: first.width, height: first.height },
      init: NO_INTERACTION_PROMPT,
    });
    const bad = recordBadRequests(opened.page);
    for (const size of SIZES) {
      await opened.page.setViewportSize({ width: size.width, height: size.height });
      await opened.page.evaluate(async () => {
        const v = document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> };
        await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
        await v.renderFrame();
      });
      const layout = await measure(opened.page);
      const coverage = await productCoverage(opened.page);
      console.log(
        `${size.name}: viewer ${Math.round(layout.viewer.right - layout.viewer.left)}×${Math.round(layout.viewer.bottom - layout.viewer.top)} at y ${Math.round(layout.viewer.top)}, product on ${(100 * coverage).toFixed(1)} % of it`,
      );
      expect(layout.scrollWidth, `${size.name}: horizontal scroll`).toBeLessThanOrEqual(layout.innerWidth);
      expect(layout.viewer.left).toBeGreaterThanOrEqual(0);
      expect(layout.viewer.right).toBeLessThanOrEqual(layout.innerWidth);
      expect(layout.viewer.top).toBeLessThan(layout.innerHeight);
      // The viewer is the first thing on the page and at least a third of the screen's height.
      expect(layout.viewer.top).toBe(0);
      expect(layout.viewer.bottom - layout.viewer.top).toBeGreaterThanOrEqual(layout.innerHeight / 3);
      if (size.width < size.height) expect(layout.viewer.right - layout.viewer.left).toBe(layout.innerWidth);
      for (const r of layout.reachable) expect(r.inView, `${size.name}: ${r.what} reachable`).toBe(true);
      expect(layout.thumbnailsLoaded).toBe(true);
      // The coupe covers about a fifth of the view (a clipped or blank view is under 1 %).
      expect(coverage, `${size.name}: product drawn`).toBeGreaterThan(0.05);

      const shot = decode(await opened.page.screenshot({ type: 'png' }));
      const file = join(GOLDENS, `demo-page-${size.name}.png`);
      if (UPDATE) {
        writeFileSync(
          file,
          encode({ width: shot.width, height: shot.height, data: shot.data, channels: shot.channels }),
        );
      } else {
        if (!existsSync(file))
          throw new Error(
            `no golden ${file}: run UPDATE_GOLDENS=1 node scripts/test.mjs tests/browser/demo-page.test.ts`,
          );
        const golden = decode(readFileSync(file));
        expect([golden.width, golden.height]).toEqual([shot.width, shot.height]);
        const { different, worst } = compareImages(
          shot.data as Uint8Array,
          golden.data as Uint8Array,
          shot.width * shot.height,
          shot.channels,
          golden.channels,
        );
        console.log(
          `${size.name}: ${(100 * different).toFixed(2)} % of pixels over ΔE ${DELTA_E}, worst ΔE ${worst.toFixed(1)}`,
        );
        expect(different).toBeLessThanOrEqual(MAX_DIFFERENT);
        expect(worst).toBeLessThanOrEqual(MAX_DELTA_E);
      }
    }
    expect(bad).toEqual([]);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 600_000);

  it('every product it offers loads, and the title, price and page title follow the product', async () => {
    const opened = await session.open('/index.html', { viewport: { width: 390, height: 844 }, init: REFERENCE_MODE });
    // The first scene in first: switching while it streams would cancel its request, which is expected but not
    // what this case checks.
    await opened.page.evaluate(() =>
      (document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> }).renderFrame(),
    );
    const bad = recordBadRequests(opened.page);
    for (const product of [...PRODUCTS.slice(1), PRODUCTS[0]]) {
      const shown = await opened.page.evaluate(async (src) => {
        const v = document.getElementById('viewer') as unknown as HTMLElement & { renderFrame(): Promise<void> };
        const errors: string[] = [];
        v.addEventListener('error', (e: Event) => errors.push((e as CustomEvent).detail.code));
        const loaded = new Promise((r) => v.addEventListener('load', r, { once: true }));
        (document.querySelector(`#products button[data-src="${src}"]`) as HTMLButtonElement).click();
        // renderFrame waits for the newest load (a late event of the previous scene cannot stand in for it).
        await v.renderFrame();
        await loaded;
        return {
          errors,
          src: v.getAttribute('src'),
          title: document.getElementById('title')!.textContent,
          price: document.getElementById('price')!.textContent,
          documentTitle: document.title,
          hotspots: [...v.querySelectorAll('[slot^="hotspot-"]')].map((h) => h.getAttribute('slot')),
          checked: document.querySelector('#products [aria-checked="true"]')?.getAttribute('data-src'),
        };
      }, product.src);
      expect(shown.errors, product.src).toEqual([]);
      expect(shown.src).toBe(product.src);
      expect(shown.title).toBe(product.title);
      expect(shown.price).toBe(product.price);
      expect(shown.documentTitle).toContain(product.title);
      expect(shown.checked).toBe(product.src);
      expect(shown.hotspots).toEqual(product.hotspots.map((h) => `hotspot-${h.id}`));
      expect(await productCoverage(opened.page), `${product.src} drawn`).toBeGreaterThan(0.01);
    }
    // The product (coupe) has its hotspots as the element's slots, in scene units.
    expect(PRODUCTS[0].hotspots.length).toBeGreaterThanOrEqual(2);
    expect(bad).toEqual([]);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 600_000);

  it('the thumbnails follow environment switches made through the API; a photo lights the product, a bad one is refused in words', async () => {
    const opened = await session.open('/index.html', { viewport: { width: 1280, height: 800 }, init: REFERENCE_MODE });
    const bad = recordBadRequests(opened.page);
    const checked = () =>
      opened.page.evaluate(() =>
        [...document.querySelectorAll('#env-picker [aria-checked="true"]')].map((b) => b.getAttribute('data-env')),
      );
    await opened.page.evaluate(() =>
      (document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> }).renderFrame(),
    );
    expect(await checked()).toEqual(['studio']);
    await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        setEnvironment(s: string): Promise<void>;
      };
      const changed = new Promise((r) => v.addEventListener('environment-change', r, { once: true }));
      await v.setEnvironment('park');
      await changed;
    });
    expect(await checked()).toEqual(['park']);

    // A photo (an .hdr works today): the product is lit by it, and no thumbnail stays checked.
    const lit = opened.page.evaluate(
      () =>
        new Promise((r) =>
          document.getElementById('viewer')!.addEventListener('environment-change', r, { once: true }),
        ),
    );
    await opened.page.locator('#photo-input').setInputFiles({
      name: 'my-room.hdr',
      mimeType: 'application/octet-stream',
      buffer: readFileSync(join(REPO_ROOT, 'public/hdri/night.hdr')),
    });
    await lit;
    await opened.page.waitForFunction(() => document.getElementById('photo-status')!.textContent!.startsWith('Lit by'));
    expect(await checked()).toEqual([]);

    // A file that is no image: refused with a sentence for the shopper, the code only in the Developer panel.
    await opened.page.locator('#photo-input').setInputFiles({
      name: 'not-a-photo.jpg',
      mimeType: 'image/jpeg',
      buffer: Buffer.from('this is not an image at all'),
    });
    await opened.page.waitForFunction(() => document.getElementById('photo-status')!.classList.contains('refused'));
    const refusal = await opened.page.evaluate(() => ({
      status: document.getElementById('photo-status')!.textContent!,
      code: document.getElementById('error-code')!.textContent!,
    }));
    expect(refusal.status).toMatch(/could not be used as lighting/);
    expect(refusal.status).not.toMatch(/[a-z]+-[a-z]+-?/); // no error code in the shopper's words
    expect(refusal.code).not.toBe('');
    expect(bad).toEqual([]);
    await opened.page.close();
  }, 600_000);
});
