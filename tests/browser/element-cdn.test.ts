// The built library as a shop would use it: dist/ served from a "CDN" origin (with CORS), the element imported
// from there into a page on another origin under a strict Content-Security-Policy (no 'unsafe-eval', no inline
// script; workers only from blob: and the CDN, which module workers need: their imports are fetched as workers),
// without cross-origin isolation (so no SharedArrayBuffer). The loader worker must start through its blob
// bootstrap, and the viewer must draw the scene.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createReadStream, existsSync, mkdtempSync, rmSync, statSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import { tmpdir } from 'node:os';
import { extname, join, normalize, sep } from 'node:path';
import { build } from 'vite';
import { decode } from 'fast-png';
import { REPO_ROOT, launchChromium } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import type { Browser } from 'playwright-core';

const TYPES: Record<string, string> = {
  '.js': 'text/javascript',
  '.html': 'text/html',
  '.ply': 'application/octet-stream',
  '.hdr': 'application/octet-stream',
  '.map': 'application/json',
};

function serve(
  files: (path: string) => string | null,
  headers: Record<string, string>,
): Promise<{ server: Server; origin: string }> {
  return new Promise((resolve) => {
    const server = createServer((req, res) => {
      const path = decodeURIComponent((req.url ?? '/').split('?')[0]);
      const file = files(path);
      if (!file || !existsSync(file) || !statSync(file).isFile()) {
        res.statusCode = 404;
        return res.end();
      }
      res.writeHead(200, { 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream', ...headers });
      createReadStream(file).pipe(res);
    });
    server.listen(0, '127.0.0.1', () => {
      const address = server.address();
      resolve({ server, origin: `http://127.0.0.1:${typeof address === 'object' && address ? address.port : 0}` });
    });
  });
}

const inside = (base: string, path: string): string | null => {
  const file = normalize(join(base, path));
  return file.startsWith(base + sep) ? file : null;
};

let dist: string;
let cdn: { server: Server; origin: string };
let site: { server: Server; origin: string };
let browser: Browser;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/spheres.ply'))) await generateScenes(join(REPO_ROOT, 'public/scenes'));
  dist = mkdtempSync(join(tmpdir(), 'relight-dist-'));
  await build({
    configFile: join(REPO_ROOT, 'vite.config.ts'),
    root: REPO_ROOT,
    logLevel: 'warn',
    build: { outDir: dist, emptyOutDir: true },
  });
  cdn = await serve((p) => inside(dist, p), { 'Access-Control-Allow-Origin': '*' });
  const page = `<!doctype html><html><head><meta charset="utf-8">
<title>relight-viewer from a CDN under a strict CSP</title><link rel="stylesheet" href="/page.css"></head><body>
<relight-viewer id="viewer" src="/scenes/spheres.ply" mode="reference" environment-image="park" background="white" loading="eager"></relight-viewer>
<script type="module" src="@CDN@/relight-viewer-element.js"></script>
<script type="module" src="/boot.js"></script>
</body></html>`;
  const boot = `customElements.whenDefined('relight-viewer').then(() => {
  const v = document.getElementById('viewer');
  v.constructor.hdriBase = '/hdri/';
  v.addEventListener('error', (e) => { window.__error = e.detail.code + ': ' + e.detail.message; });
  v.setAttribute('environment-image', 'park');
  window.__drawn = v.renderFrame().then(() => true, (e) => String(e));
});`;
  site = await new Promise((resolve) => {
    const csp = (workerSrc: string) =>
      `default-src 'self'; script-src 'self' CDN; worker-src ${workerSrc}; connect-src 'self' CDN; style-src 'self'`;
    const server = createServer((req, res) => {
      const path = (req.url ?? '/').split('?')[0];
      const origin = cdnOrigin();
      if (path === '/' || path === '/index.html') {
        // ?no-workers: a policy that refuses every worker, so the page must get a typed error, not a hang.
        const policy = csp((req.url ?? '').includes('no-workers') ? "'none'" : 'blob: CDN');
        res.writeHead(200, {
          'Content-Type': 'text/html',
          'Content-Security-Policy': policy.replaceAll('CDN', origin),
        });
        return res.end(page.replace('@CDN@', origin));
      }
      if (path === '/favicon.ico') {
        res.statusCode = 204;
        return res.end();
      }
      if (path === '/page.css') {
        res.writeHead(200, { 'Content-Type': 'text/css' });
        return res.end('body { margin: 0 } #viewer { width: 320px; height: 200px }');
      }
      if (path === '/boot.js') {
        res.writeHead(200, { 'Content-Type': 'text/javascript' });
        return res.end(boot);
      }
      const file = inside(join(REPO_ROOT, 'public'), decodeURIComponent(path));
      if (!file || !existsSync(file)) {
        res.statusCode = 404;
        return res.end();
      }
      res.writeHead(200, { 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream' });
      createReadStream(file).pipe(res);
    });
    server.listen(0, '127.0.0.1', () => {
      const address = server.address();
      resolve({ server, origin: `http://127.0.0.1:${typeof address === 'object' && address ? address.port : 0}` });
    });
  });
  browser = await launchChromium();
}, 180_000);

const cdnOrigin = () => cdn.origin;

afterAll(async () => {
  await browser?.close();
  cdn?.server.close();
  site?.server.close();
  if (dist) rmSync(dist, { recursive: true, force: true });
});

describe('the built element from another origin, under a strict CSP, without cross-origin isolation', () => {
  it('starts its loader and environment workers through the blob bootstrap and draws the scene', async () => {
    const context = await browser.newContext({ viewport: { width: 320, height: 200 } });
    const page = await context.newPage();
    const problems: string[] = [];
    page.on('console', (m) => {
      console.log(`[page] ${m.type()}: ${m.text()}`);
      if (m.type() === 'error') problems.push(m.text());
    });
    page.on('pageerror', (e) => problems.push(e.message));
    page.on('response', (r) => {
      if (r.status() >= 400) problems.push(`${r.status()} ${r.url()}`);
    });
    page.on('requestfailed', (r) => problems.push(`failed ${r.url()}: ${r.failure()?.errorText}`));
    // Both workers live beside the library on the CDN; each must start (through a blob module), or the HDR would
    // be decoded on the page's thread.
    const workers: string[] = [];
    page.on('worker', (w) => workers.push(w.url()));
    await page.goto(site.origin + '/', { waitUntil: 'load' });
    const drawn = await page
      .waitForFunction(() => (window as unknown as { __drawn?: Promise<unknown> }).__drawn, undefined, {
        timeout: 60_000,
      })
      .catch((e: unknown) => {
        throw new Error(`never drawn: ${String(e)}; page said: ${problems.join(' | ')}`);
      })
      .then(() => page.evaluate(() => (window as unknown as { __drawn: Promise<unknown> }).__drawn));
    const state = await page.evaluate(() => ({
      isolated: crossOriginIsolated,
      sab: typeof SharedArrayBuffer,
      error: (window as unknown as { __error?: string }).__error ?? null,
    }));
    expect(state.isolated).toBe(false);
    expect(state.error).toBeNull();
    expect(drawn).toBe(true);
    const png = decode(await page.locator('#viewer').screenshot({ type: 'png' }));
    let covered = 0;
    for (let i = 0; i < png.width * png.height; i++)
      if (png.data[i * png.channels] + png.data[i * png.channels + 1] + png.data[i * png.channels + 2] < 3 * 230)
        covered++;
    expect(covered).toBeGreaterThan(300);
    expect(workers.length).toBe(2);
    expect(workers.every((url) => url.startsWith('blob:'))).toBe(true);
    // The PLY and RGBE readers stop the download once the last vertex / scanline is read (shown as ERR_ABORTED).
    expect(problems.filter((p) => !/(scenes\/spheres\.ply|hdri\/park\.hdr): net::ERR_ABORTED/.test(p))).toEqual([]);
    await context.close();
  }, 300_000);

  it('under a policy that refuses its workers, ends in worker-unavailable with a message, never a hang', async () => {
    const context = await browser.newContext({ viewport: { width: 320, height: 200 } });
    const page = await context.newPage();
    await page.goto(site.origin + '/?no-workers', { waitUntil: 'load' });
    await page.waitForFunction(() => (window as unknown as { __error?: string }).__error, undefined, {
      timeout: 60_000,
    });
    const error = await page.evaluate(() => (window as unknown as { __error: string }).__error);
    expect(error).toMatch(/^worker-unavailable: .*worker-src/);
    // The shopper is told in words (the element's message part), not left with a blank box.
    const message = await page.evaluate(() => {
      const m = document.getElementById('viewer')?.shadowRoot?.querySelector<HTMLElement>('[part="message"]');
      return m && !m.hidden ? m.textContent : null;
    });
    expect(message?.length ?? 0).toBeGreaterThan(10);
    await context.close();
  }, 120_000);
});
