// Browser-test harness: a dev server for test pages + headless Chromium with
// WebGPU on SwiftShader.
//
// Why a Vite dev server and not a hand-written static server: test pages need
// to import the project's TypeScript (`/src/render/foo.ts`, shaders via
// `?raw`, `gl-matrix`) without a build step, and Vite does exactly that with
// the same module resolution as the app. It is started programmatically on
// 127.0.0.1 (a secure context, so navigator.gpu exists; about:blank has none)
// with a random port, no HMR, no file watcher and no dependency
// pre-bundling (which would otherwise reload pages mid-test). A tiny
// middleware serves binary/text assets (.ply, .hdr, .wgsl, ...) from public/
// and the repo root with explicit MIME types, so `fetch('/scenes/x.ply')`
// behaves like the production static host.
//
// Chromium is the system one (CHROMIUM_PATH / /usr/bin/chromium, see
// scripts/ensure-chromium.mjs); nothing is ever downloaded. Playwright's
// launch() gives every browser a fresh temporary --user-data-dir of its own
// (it rejects an explicit one) and deletes it on close.

import { createReadStream, existsSync, readFileSync, statSync } from 'node:fs';
import { decode as decodeFastPng } from 'fast-png';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createServer, type Plugin, type ViteDevServer } from 'vite';
import { chromium, type Browser, type ConsoleMessage, type Page } from 'playwright-core';
import { findChromium } from '../../scripts/ensure-chromium.mjs';

export const REPO_ROOT = resolve(fileURLToPath(new URL('../..', import.meta.url)));

// ---------------------------------------------------------------------------
// Dev server

/** MIME types for files our middleware serves itself (Vite handles .html/.js/.ts/.json/...). */
export const ASSET_MIME_TYPES: Readonly<Record<string, string>> = {
  '.wgsl': 'text/plain; charset=utf-8',
  '.ply': 'application/octet-stream',
  '.hdr': 'application/octet-stream',
  '.exr': 'application/octet-stream',
  '.bin': 'application/octet-stream',
  '.splat': 'application/octet-stream',
  '.spz': 'application/octet-stream',
  '.sog': 'application/zip',
  '.glb': 'model/gltf-binary',
  '.webp': 'image/webp',
};

/** Streams a file in 16 KiB pieces paced to `bytesPerSecond`, stopping if the client goes away. */
function sendThrottled(file: string, bytesPerSecond: number, res: import('node:http').ServerResponse): void {
  const data = readFileSync(file);
  const piece = 16384;
  const started = Date.now();
  let sent = 0;
  const step = () => {
    if (res.destroyed) return;
    if (sent >= data.length) {
      res.end();
      return;
    }
    const end = Math.min(data.length, sent + piece);
    res.write(data.subarray(sent, end));
    sent = end;
    // Next piece when the rate allows it.
    setTimeout(step, Math.max(0, started + (sent / bytesPerSecond) * 1000 - Date.now()));
  };
  step();
}

function assetMimePlugin(root: string, publicDir: string, served: string[]): Plugin {
  return {
    name: 'relight-test-asset-mime',
    configureServer(server) {
      server.middlewares.use((req, res, next) => {
        if ((req.method !== 'GET' && req.method !== 'HEAD') || !req.url || req.url.includes('?')) return next();
        // Chromium asks for /favicon.ico on every page; answer it so the 404
        // does not show up as a console error in every test.
        if (req.url === '/favicon.ico' && !existsSync(join(publicDir, 'favicon.ico'))) {
          res.statusCode = 204;
          return res.end();
        }
        let pathname: string;
        try {
          pathname = decodeURIComponent(req.url.split('#')[0]!);
        } catch {
          return next();
        }
        // /throttled/<bytes per second>/<path>: the asset at a fixed rate, as a slow network serves it (the streaming
        // preview's test and bench).
        const throttle = /^\/throttled\/(\d+)(\/.*)$/.exec(pathname);
        const bytesPerSecond = throttle ? Number(throttle[1]) : 0;
        if (throttle) pathname = throttle[2]!;
        const type = ASSET_MIME_TYPES[extname(pathname).toLowerCase()];
        if (!type) return next();
        for (const [base, path] of [[publicDir, pathname] as const, [root, pathname] as const]) {
          const file = normalize(join(base, path));
          if (!file.startsWith(base + sep)) continue; // no ../ escapes
          if (!existsSync(file) || !statSync(file).isFile()) continue;
          res.statusCode = 200;
          res.setHeader('Content-Type', type);
          res.setHeader('Content-Length', statSync(file).size);
          res.setHeader('Cache-Control', 'no-store');
          served.push(pathname);
          if (req.method === 'HEAD') return res.end();
          if (bytesPerSecond > 0) {
            sendThrottled(file, bytesPerSecond, res);
            return;
          }
          createReadStream(file).on('error', next).pipe(res);
          return;
        }
        next();
      });
    },
  };
}

export interface DevServerOptions {
  /** Directory served at `/` (default: the repo root). */
  root?: string;
  /**
   * Vite config file to merge in. Default: `<root>/vite.config.ts` if it
   * exists (so pages see the app's aliases/plugins), else none. `false`: none.
   */
  configFile?: string | false;
}

export interface DevServer {
  /** e.g. `http://127.0.0.1:41234` */
  origin: string;
  /** Absolute URL of a path on the server, e.g. `url('/tests/browser/pages/x.html')`. */
  url(path: string): string;
  vite: ViteDevServer;
  /** Paths of the assets (.ply, .hdr, …) served so far, in order: what pages and their workers fetched. */
  readonly served: string[];
  close(): Promise<void>;
}

/** Starts a Vite dev server on 127.0.0.1 with a random free port. */
export async function startDevServer(opts: DevServerOptions = {}): Promise<DevServer> {
  const root = resolve(opts.root ?? REPO_ROOT);
  const defaultConfig = join(root, 'vite.config.ts');
  const configFile = opts.configFile ?? (existsSync(defaultConfig) ? defaultConfig : false);
  const publicDir = join(root, 'public');
  const served: string[] = [];
  const vite = await createServer({
    root,
    configFile,
    publicDir,
    appType: 'mpa', // 404 for unknown paths instead of an SPA index.html fallback
    logLevel: 'warn',
    clearScreen: false,
    server: { host: '127.0.0.1', port: 0, strictPort: false, hmr: false, watch: null },
    optimizeDeps: { noDiscovery: true, include: [] },
    plugins: [assetMimePlugin(root, publicDir, served)],
  });
  await vite.listen();
  const address = vite.httpServer?.address();
  if (!address || typeof address === 'string') {
    await vite.close();
    throw new Error('Vite dev server did not report a TCP address');
  }
  const origin = `http://127.0.0.1:${address.port}`;
  return {
    origin,
    url: (path) => new URL(path, origin).href,
    vite,
    served,
    close: () => vite.close(),
  };
}

// ---------------------------------------------------------------------------
// Chromium

/**
 * Flags that give headless Chromium WebGPU on SwiftShader (incl. canvas screenshots).
 * ANGLE runs on SwiftShader too: with `--use-angle=vulkan` the GPU process cannot create a Vulkan surface
 * (SwiftShader has no VK_KHR_surface) and the WebGPU device is lost shortly after the first frame a canvas
 * presents, so tests that draw more than one frame came out black.
 */
export const CHROMIUM_WEBGPU_ARGS: readonly string[] = [
  '--headless',
  '--no-sandbox',
  '--enable-unsafe-webgpu',
  '--enable-features=Vulkan',
  '--use-vulkan=swiftshader',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
];

/** The Chromium binary to use, or a thrown one-sentence fix. */
export function chromiumExecutable(): string {
  const p = findChromium();
  if (!p) {
    throw new Error(
      "No Chromium found for the browser tests: install Debian's `chromium` package (`apt-get install chromium`; `npm test` does this itself when run as root) or set CHROMIUM_PATH.",
    );
  }
  return p;
}

export interface LaunchOptions {
  /** Appended to {@link CHROMIUM_WEBGPU_ARGS}. */
  extraArgs?: readonly string[];
}

/** Launches the system Chromium headless with WebGPU on SwiftShader. Close it in afterAll. */
export async function launchChromium(opts: LaunchOptions = {}): Promise<Browser> {
  return chromium.launch({
    executablePath: chromiumExecutable(),
    headless: true,
    args: [...CHROMIUM_WEBGPU_ARGS, ...(opts.extraArgs ?? [])],
    timeout: 60_000,
  });
}

// ---------------------------------------------------------------------------
// Pages

export interface OpenedPage {
  page: Page;
  /** Every console message and uncaught page error, as `type: text`. */
  logs: string[];
  /** Uncaught exceptions and console.error messages only. */
  errors: string[];
}

export interface OpenPageOptions {
  /** Viewport size in CSS px (device scale factor is 1). Default 256x256. */
  viewport?: { width: number; height: number };
  /** Echo page console output to the test log (default true). */
  echo?: boolean;
  /** Script source run in every frame before the page's own scripts (instrumentation, feature removal). */
  init?: string;
}

/**
 * New page in its own context (viewport `opts.viewport`, DPR 1), console and
 * page errors captured (and echoed with a `[page]` prefix), navigated to
 * `url` and waited for `load`.
 */
export async function openPage(browser: Browser, url: string, opts: OpenPageOptions = {}): Promise<OpenedPage> {
  const context = await browser.newContext({
    viewport: opts.viewport ?? { width: 256, height: 256 },
    deviceScaleFactor: 1,
  });
  if (opts.init) await context.addInitScript(opts.init);
  const page = await context.newPage();
  page.on('close', () => void context.close().catch(() => {}));
  const logs: string[] = [];
  const errors: string[] = [];
  const echo = opts.echo ?? true;
  page.on('console', (m: ConsoleMessage) => {
    // Resource errors ("Failed to load resource: ... 404") only name the URL in location().
    const where = m.type() === 'error' && m.location().url ? ` (${m.location().url})` : '';
    const line = `${m.type()}: ${m.text()}${where}`;
    logs.push(line);
    if (m.type() === 'error') errors.push(`${m.text()}${where}`);
    if (echo && !(m.type() === 'debug' && m.text().startsWith('[vite]'))) console.log(`[page] ${line}`);
  });
  page.on('pageerror', (e: Error) => {
    const line = `pageerror: ${e.message}`;
    logs.push(line);
    errors.push(e.message);
    if (echo) console.log(`[page] ${line}`);
  });
  const res = await page.goto(url, { waitUntil: 'load', timeout: 60_000 });
  if (!res || !res.ok()) throw new Error(`GET ${url} -> ${res ? res.status() : 'no response'}`);
  return { page, logs, errors };
}

export interface BrowserSession {
  server: DevServer;
  browser: Browser;
  /** openPage() for a path on the dev server. */
  open(path: string, opts?: OpenPageOptions): Promise<OpenedPage>;
  close(): Promise<void>;
}

/** Dev server + Chromium, for beforeAll; call close() in afterAll. */
export async function startBrowserSession(opts: DevServerOptions & LaunchOptions = {}): Promise<BrowserSession> {
  const server = await startDevServer(opts);
  let browser: Browser;
  try {
    browser = await launchChromium(opts);
  } catch (e) {
    await server.close();
    throw e;
  }
  return {
    server,
    browser,
    open: (path, o) => openPage(browser, server.url(path), o),
    close: async () => {
      await browser.close().catch(() => {});
      await server.close();
    },
  };
}

// ---------------------------------------------------------------------------
// Screenshots

export interface DecodedImage {
  width: number;
  height: number;
  /** RGBA8, row-major, top row first. */
  data: Uint8Array;
}

/** Decodes a screenshot PNG (fast-png) to RGBA8, whatever its channel count. */
export function decodePng(png: Uint8Array): DecodedImage {
  const img = decodeFastPng(png);
  if (img.depth !== 8) throw new Error(`expected an 8-bit PNG, got ${img.depth}-bit`);
  const n = img.width * img.height,
    c = img.channels;
  const data = new Uint8Array(n * 4);
  for (let i = 0; i < n; i++) {
    const grey = c < 3;
    data[i * 4] = img.data[i * c];
    data[i * 4 + 1] = img.data[i * c + (grey ? 0 : 1)];
    data[i * 4 + 2] = img.data[i * c + (grey ? 0 : 2)];
    data[i * 4 + 3] = c === 4 ? img.data[i * c + 3] : c === 2 ? img.data[i * c + 1] : 255;
  }
  return { width: img.width, height: img.height, data };
}

export function pixelAt(img: DecodedImage, x: number, y: number): [number, number, number, number] {
  const i = (Math.floor(y) * img.width + Math.floor(x)) * 4;
  return [img.data[i]!, img.data[i + 1]!, img.data[i + 2]!, img.data[i + 3]!];
}
