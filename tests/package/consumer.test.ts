// The package as a shop gets it. `npm pack` (prepack builds dist/) into a temp folder, the tarball installed offline
// into fresh projects there (every other package from the npm cache, at this repo's lockfile versions), then what
// the README promises:
//   (a) without `webgpu`: `npx relight inspect` prints the scene, and `relight render` stops with one line and exit 2;
//   (b) with it: `npx relight render` writes a non-blank PNG, the CLI setting up Dawn's Vulkan environment itself;
//   (c) a page importing `relight-viewer/element` builds with Vite for ES2020 and draws, in headless Chromium, a
//       Ref-Gaussian scene relit by a bundled environment named in the markup; so does the installed dist/ served
//       as from a CDN to a page at another nested URL, with the default hdriBase (beside the module);
//   (d) TypeScript 5 type-checks a consumer of both entries, with nothing but the package installed.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { spawnSync, type SpawnSyncReturns } from 'node:child_process';
import { createHash } from 'node:crypto';
import {
  cpSync,
  createReadStream,
  existsSync,
  mkdirSync,
  mkdtempSync,
  readdirSync,
  readFileSync,
  rmSync,
  statSync,
  writeFileSync,
} from 'node:fs';
import { createServer, type Server } from 'node:http';
import { tmpdir } from 'node:os';
import { extname, join, normalize, sep } from 'node:path';
import { transformSync } from 'esbuild';
import { decode } from 'fast-png';
import type { Browser } from 'playwright-core';
import { REPO_ROOT, launchChromium } from '../browser/harness.ts';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { gpuEnv } from '../../src/node/gpu-env.ts';
import { consumerLock, type Lockfile } from './consumer-lock.ts';

const log = (line: string) => process.stdout.write(`consumer: ${line}\n`);
let tmp: string;
let tarball: string;

function run(cmd: string, args: string[], cwd: string, env: NodeJS.ProcessEnv = process.env): SpawnSyncReturns<string> {
  const r = spawnSync(cmd, args, { cwd, env, encoding: 'utf8', maxBuffer: 64 << 20 });
  if (r.error) throw r.error;
  return r;
}
function mustRun(cmd: string, args: string[], cwd: string, env?: NodeJS.ProcessEnv): string {
  const r = run(cmd, args, cwd, env);
  if (r.status !== 0)
    throw new Error(`${cmd} ${args.join(' ')} (in ${cwd}) exited ${r.status}:\n${r.stdout}\n${r.stderr}`);
  return r.stdout;
}

/** A fresh project in tmp/<name> holding the tarball and `extra` (consumer name → the repo's lock path), installed offline. */
function installProject(name: string, extra: Record<string, string>): string {
  const dir = join(tmp, name);
  mkdirSync(dir, { recursive: true });
  const manifest = JSON.parse(readFileSync(join(REPO_ROOT, 'package.json'), 'utf8'));
  const integrity = `sha512-${createHash('sha512')
    .update(readFileSync(join(tmp, tarball)))
    .digest('base64')}`;
  const repoLock = JSON.parse(readFileSync(join(REPO_ROOT, 'package-lock.json'), 'utf8')) as Lockfile;
  const { lock, dependencies } = consumerLock(repoLock, {
    name,
    fromRepo: extra,
    tarball: { manifest, file: `../${tarball}`, integrity },
  });
  writeFileSync(
    join(dir, 'package.json'),
    JSON.stringify({ name, private: true, type: 'module', dependencies }, null, 2),
  );
  writeFileSync(join(dir, 'package-lock.json'), JSON.stringify(lock, null, 2));
  // --ignore-scripts: webgpu's postinstall only fetches what its package already ships; nothing else here has one.
  mustRun('npm', ['ci', '--offline', '--ignore-scripts', '--no-audit', '--no-fund', '--loglevel=error'], dir);
  return dir;
}

/** Pixels of an RGBA/RGB PNG darker than the white background: what the viewer drew. */
function coveredPixels(png: Uint8Array): number {
  const img = decode(png);
  let covered = 0;
  for (let i = 0; i < img.width * img.height; i++) {
    const o = i * img.channels;
    const alpha = img.channels === 4 ? img.data[o + 3]! : 255;
    if (alpha > 0 && img.data[o]! + img.data[o + 1]! + img.data[o + 2]! < 3 * 230) covered++;
  }
  return covered;
}

beforeAll(() => {
  tmp = mkdtempSync(join(tmpdir(), 'relight-consumer-'));
  const t0 = Date.now();
  mustRun('npm', ['pack', '--pack-destination', tmp, '--loglevel=error'], REPO_ROOT);
  tarball = readdirSync(tmp).find((f) => f.endsWith('.tgz'))!;
  log(
    `npm pack (with its build): ${tarball}, ${(statSync(join(tmp, tarball)).size / 2 ** 20).toFixed(1)} MiB, ${((Date.now() - t0) / 1000).toFixed(0)} s`,
  );
}, 240_000);

afterAll(() => {
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

describe('the packed package, installed offline into a fresh project', () => {
  it('ships dist/, the CLI, the panoramas, LICENSE and README, and no sources or tests', () => {
    const listing = mustRun('tar', ['-tzf', join(tmp, tarball)], tmp)
      .split('\n')
      .filter(Boolean)
      .map((f) => f.replace(/^package\//, ''));
    log(`tarball: ${listing.length} files`);
    for (const f of [
      'package.json',
      'LICENSE',
      'README.md',
      'bin/relight.mjs',
      'dist/cli/relight.js',
      'dist/relight-viewer-element.js',
      'dist/relight-viewer.js',
      'dist/types/index.d.ts',
      'dist/types/ui/index.d.ts',
      'dist/hdri/studio.hdr',
    ]) {
      expect(listing).toContain(f);
    }
    expect(listing.filter((f) => /^(src|tests|bench|scripts|shaders)\//.test(f))).toEqual([]);
  });

  it('(a) without webgpu: relight inspect prints the scene; relight render says to install webgpu and exits 2', () => {
    const dir = installProject('shop-no-gpu', {});
    expect(existsSync(join(dir, 'node_modules/webgpu'))).toBe(false);
    const ply = join(REPO_ROOT, 'tests/fixtures/formats/guitar-3k.ply');
    const out = mustRun('npx', ['--offline', 'relight', 'inspect', ply], dir);
    log(
      `relight inspect: ${out
        .split('\n')
        .slice(1, 4)
        .map((l) => l.trim())
        .join('; ')}`,
    );
    expect(out).toMatch(/format:\s+PLY/);
    expect(out).toMatch(/splats:\s+3029 kept of 3029/);
    const render = run(
      'npx',
      [
        '--offline',
        'relight',
        'render',
        ply,
        '--camera',
        'eye=0,0,3;target=0,0,0;up=0,1,0;fovy=40',
        '--size',
        '32x32',
        '--out',
        join(dir, 'x.png'),
      ],
      dir,
    );
    log(`relight render without webgpu: exit ${render.status}, "${render.stderr.trim()}"`);
    expect(render.status).toBe(2);
    expect(render.stderr.trim().split('\n')).toHaveLength(1);
    expect(render.stderr).toContain('npm install webgpu');
  }, 120_000);

  describe('with webgpu, vite, playwright-core and TypeScript 5', () => {
    let shop: string;
    beforeAll(() => {
      shop = installProject('shop', {
        webgpu: 'node_modules/webgpu',
        vite: 'node_modules/vite',
        'playwright-core': 'node_modules/playwright-core',
        typescript: 'node_modules/typescript-5',
      });
    }, 180_000);

    it('every browser module of the installed dist/ is ES2020 (no top-level await)', () => {
      const dist = join(shop, 'node_modules/relight-viewer/dist');
      const files = readdirSync(dist, { recursive: true, encoding: 'utf8' }).filter(
        (f) => f.endsWith('.js') && !f.startsWith(`cli${sep}`),
      );
      const failures = files.flatMap((f) => {
        try {
          transformSync(readFileSync(join(dist, f), 'utf8'), { loader: 'js', format: 'esm', target: 'es2020' });
          return [];
        } catch (e) {
          return [`${f}: ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`];
        }
      });
      log(`ES2020 parse of ${files.length} browser modules: ${failures.length} failures`);
      expect(failures).toEqual([]);
    });

    it("(b) relight render writes a non-blank PNG, setting up Dawn's environment itself", () => {
      // The variables gpu-env would add are taken out, so the CLI has to re-run itself with them.
      const env = { ...process.env };
      delete env.RELIGHT_GPU_ENV_APPLIED;
      const bare = { ...env };
      delete bare.LD_LIBRARY_PATH;
      delete bare.VK_ICD_FILENAMES;
      for (const k of Object.keys(gpuEnv(bare))) delete env[k];
      const out = join(shop, 'frame.png');
      mustRun(
        'npx',
        [
          '--offline',
          'relight',
          'render',
          join(REPO_ROOT, 'tests/fixtures/formats/guitar-3k.ply'),
          '--camera',
          'eye=0,-1,4;target=0,-2,0;up=0,-1,0;fovy=50',
          '--size',
          '96x72',
          '--out',
          out,
        ],
        shop,
        env,
      );
      const covered = coveredPixels(readFileSync(out));
      log(`relight render: ${out.split(sep).pop()} 96×72, ${covered} pixels drawn`);
      expect(covered).toBeGreaterThan(200);
    }, 120_000);

    describe('(c) in headless Chromium', () => {
      let server: Server;
      let origin: string;
      let browser: Browser;
      const served: string[] = [];
      beforeAll(async () => {
        // The shop's page: its bundler does not copy the package's panoramas, so it serves them itself as the README
        // says (dist/hdri into its public folder) and points hdriBase there.
        writeFileSync(
          join(shop, 'vite.config.mjs'),
          "export default { base: './', logLevel: 'warn', build: { target: 'es2020', outDir: 'dist' } };\n",
        );
        mkdirSync(join(shop, 'public'), { recursive: true });
        cpSync(join(shop, 'node_modules/relight-viewer/dist/hdri'), join(shop, 'public/hdri'), { recursive: true });
        const scene = SCENES.find((s) => s.name === 'spheres')!;
        writeFileSync(join(shop, 'public/scene.ply'), encodePly(scene.build()));
        const viewer = (src: string) =>
          `<relight-viewer id="viewer" src="${src}" mode="reference" environment-image="studio" background="white" loading="eager" style="width:200px;height:150px"></relight-viewer>`;
        const boot =
          "const v = document.getElementById('viewer'); v.addEventListener('error', (e) => { window.__error = e.detail.code + ': ' + e.detail.message; }); window.__drawn = v.renderFrame().then(() => true, (e) => String(e));";
        writeFileSync(
          join(shop, 'index.html'),
          `<!doctype html><html><head><meta charset="utf-8"><title>shop</title></head><body style="margin:0">${viewer('scene.ply')}<script type="module" src="./main.js"></script></body></html>\n`,
        );
        writeFileSync(
          join(shop, 'main.js'),
          `import { RelightViewerElement } from 'relight-viewer/element';\nRelightViewerElement.hdriBase = new URL('hdri/', document.baseURI).href;\n${boot}\n`,
        );
        const t0 = Date.now();
        const build = run(process.execPath, [join(shop, 'node_modules/vite/bin/vite.js'), 'build'], shop);
        const said = `${build.stdout}${build.stderr}`.trim();
        log(
          `vite build (target es2020): exit ${build.status}, ${((Date.now() - t0) / 1000).toFixed(1)} s${said ? `\n${said}` : ''}`,
        );
        // Rolldown only warns about a top-level await it cannot lower, so the log is part of the check.
        if (build.status !== 0 || /top-level await/i.test(said))
          throw new Error(`the ES2020 build failed or warned:\n${said}`);
        // /shop/product/ is the shop's build; /cdn/relight-viewer/ the installed dist/ as a CDN serves it, to a page
        // at /store/item/ that names the environment and nothing else.
        const page = `<!doctype html><html><head><meta charset="utf-8"></head><body style="margin:0">${viewer('/shop/product/scene.ply')}<script type="module" src="/cdn/relight-viewer/relight-viewer-element.js"></script><script type="module">${boot}</script></body></html>`;
        const roots: [string, string][] = [
          ['/shop/product/', join(shop, 'dist')],
          ['/cdn/relight-viewer/', join(shop, 'node_modules/relight-viewer/dist')],
        ];
        server = createServer((req, res) => {
          const path = decodeURIComponent((req.url ?? '/').split('?')[0]!);
          if (path === '/favicon.ico') {
            res.statusCode = 204;
            return res.end();
          }
          if (path === '/store/item/') {
            res.writeHead(200, { 'Content-Type': 'text/html' });
            return res.end(page);
          }
          const root = roots.find(([prefix]) => path.startsWith(prefix));
          const file = root ? normalize(join(root[1], path.slice(root[0].length) || 'index.html')) : null;
          if (!root || !file || !file.startsWith(root[1] + sep) || !existsSync(file) || !statSync(file).isFile()) {
            res.statusCode = 404;
            return res.end();
          }
          served.push(path);
          const types: Record<string, string> = {
            '.html': 'text/html',
            '.js': 'text/javascript',
            '.json': 'application/json',
          };
          res.writeHead(200, { 'Content-Type': types[extname(file)] ?? 'application/octet-stream' });
          createReadStream(file).pipe(res);
        });
        await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
        const address = server.address();
        origin = `http://127.0.0.1:${typeof address === 'object' && address ? address.port : 0}`;
        browser = await launchChromium();
      }, 180_000);
      afterAll(async () => {
        await browser?.close();
        server?.close();
      });

      const drawAt = async (path: string) => {
        const context = await browser.newContext({ viewport: { width: 200, height: 150 } });
        const page = await context.newPage();
        const problems: string[] = [];
        page.on('pageerror', (e) => problems.push(e.message));
        page.on('console', (m) => {
          if (m.type() === 'error') problems.push(m.text());
        });
        page.on('response', (r) => {
          if (r.status() >= 400) problems.push(`${r.status()} ${r.url()}`);
        });
        await page.goto(origin + path, { waitUntil: 'load' });
        await page
          .waitForFunction(() => (window as unknown as { __drawn?: unknown }).__drawn, undefined, { timeout: 60_000 })
          .catch((e: unknown) => {
            throw new Error(`never drawn: ${String(e)}; page said: ${problems.join(' | ')}`);
          });
        const drawn = await page.evaluate(() => (window as unknown as { __drawn: Promise<unknown> }).__drawn);
        const error = await page.evaluate(() => (window as unknown as { __error?: string }).__error ?? null);
        const covered = coveredPixels(await page.locator('#viewer').screenshot({ type: 'png' }));
        await context.close();
        return { drawn, error, covered, problems };
      };

      it('the shop\'s ES2020 Vite build draws the scene under the bundled "studio"', async () => {
        const r = await drawAt('/shop/product/');
        log(
          `vite-built page /shop/product/: drawn ${r.drawn}, ${r.covered} pixels, panorama ${served.filter((p) => p.endsWith('.hdr')).join(', ')}`,
        );
        expect(r.error).toBeNull();
        expect(r.drawn).toBe(true);
        expect(r.covered).toBeGreaterThan(500);
        expect(served).toContain('/shop/product/hdri/studio.hdr');
        expect(r.problems).toEqual([]);
      }, 120_000);

      it('the installed dist/ from a CDN path finds "studio" beside itself, from a page at another nested URL', async () => {
        served.length = 0;
        const r = await drawAt('/store/item/');
        log(
          `CDN page /store/item/: drawn ${r.drawn}, ${r.covered} pixels, panorama ${served.filter((p) => p.endsWith('.hdr')).join(', ')}`,
        );
        expect(r.error).toBeNull();
        expect(r.drawn).toBe(true);
        expect(r.covered).toBeGreaterThan(500);
        expect(served).toContain('/cdn/relight-viewer/hdri/studio.hdr');
        expect(r.problems).toEqual([]);
      }, 120_000);
    });

    it('(d) TypeScript 5 type-checks a consumer of both entries (no skipLibCheck, no @webgpu/types of its own)', () => {
      writeFileSync(
        join(shop, 'tsconfig.json'),
        JSON.stringify({
          compilerOptions: {
            target: 'ES2022',
            module: 'ESNext',
            moduleResolution: 'Bundler',
            lib: ['ES2022', 'DOM', 'DOM.Iterable'],
            strict: true,
            noEmit: true,
            skipLibCheck: false,
            types: [],
          },
          files: ['check.ts'],
        }),
      );
      writeFileSync(
        join(shop, 'check.ts'),
        [
          "import { BUNDLED_HDRIS, BUNDLED_HDRI_BASE, RelightViewerElement, type RelightViewerLoadDetail } from 'relight-viewer/element';",
          "import { parsePly, SplatBuffers, type SplatCloud } from 'relight-viewer';",
          "const viewer = document.querySelector<RelightViewerElement>('relight-viewer');",
          "viewer?.addEventListener('load', (e) => { const detail: RelightViewerLoadDetail = (e as CustomEvent<RelightViewerLoadDetail>).detail; console.log(detail.splats); });",
          'const names: readonly string[] = BUNDLED_HDRIS;',
          'const base: string = BUNDLED_HDRI_BASE;',
          'const cloud: SplatCloud = parsePly(new Uint8Array(0)).cloud;',
          'export function upload(device: GPUDevice): unknown { return SplatBuffers; }',
          'console.log(names, base, cloud, RelightViewerElement.hdriBase);',
          '',
        ].join('\n'),
      );
      const tsc = join(shop, 'node_modules/typescript/bin/tsc');
      const version = mustRun(process.execPath, [tsc, '--version'], shop).trim();
      const r = run(process.execPath, [tsc, '-p', 'tsconfig.json'], shop);
      log(
        `${version}: ${r.status === 0 ? 'no errors' : `${r.stdout.split('\n').filter((l) => /error TS/.test(l)).length} errors`}`,
      );
      expect(version).toMatch(/^Version 5\./);
      expect(r.stdout + r.stderr).toBe('');
      expect(r.status).toBe(0);
    }, 120_000);
  });
});
