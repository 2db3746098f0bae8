// Every splat format in <relight-viewer> (headless Chromium, WebGPU on SwiftShader): each file splat-transform wrote
// from the same capture loads by content through the worker, comes up the same way up, and draws within a stated
// PSNR of the PLY it was written from; a PLY streaming over a slow network is drawn before its last byte arrives.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { decode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { prepareCompactWriter, writeCompactGltf } from '../../src/loader/formats/compact-writer.ts';

/**
 * Lowest PSNR (dB, 8-bit RGB over the whole 320×240 frame, white background) of each format's frame against the
 * PLY source's, under the formats' quantisation: compressed PLY and SPZ keep 8–11 bits per attribute, SOG's
 * codebooks fewer, glTF stores float32 (near-identical).
 */
const MIN_PSNR_DB: Readonly<Record<string, number>> = {
  'compressed.ply': 55,
  spz: 55,
  'v3.spz': 55,
  sog: 55,
  splat: 45,
  glb: 75,
};

/**
 * splat-transform writes the .glb turned half a turn about Z ((x, y, z) → (−x, −y, z): +Y up, as glTF requires),
 * so the same view of the object is the orbit turned by 180°; the other formats keep the PLY's axes.
 */
const ORBIT_THETA_DEG: Readonly<Record<string, number>> = { glb: 210 };

let session: BrowserSession;
beforeAll(async () => {
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

interface Loaded {
  format: string;
  splats: number;
  upAxis: string;
  upAxisSource: string;
}

/**
 * A page of the element alone: the demo page (index.html) adds its product's hotspots to the viewer, which sit at
 * scene positions and so move with each format's orbit and axes, and a camera-controls prompt.
 */
async function viewerPage(): Promise<OpenedPage> {
  return session.open('/tests/browser/pages/formats.html', { viewport: { width: 320, height: 240 } });
}

/** Sets `src` and fixed camera attributes, waits for `load` and `ready`, draws once; returns the load event. */
async function loadInto(
  opened: OpenedPage,
  src: string,
  thetaDeg = 30,
  extra: Record<string, string> = {},
): Promise<Loaded> {
  return opened.page.evaluate(
    async ({ url, thetaDeg, extra }) => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        ready: Promise<void>;
        renderFrame(): Promise<void>;
      };
      const loaded = new Promise<Loaded>((resolve, reject) => {
        v.addEventListener('load', (e) => resolve((e as CustomEvent<Loaded>).detail), { once: true });
        v.addEventListener('error', (e) => reject(new Error(JSON.stringify((e as unknown as CustomEvent).detail))), {
          once: true,
        });
      });
      v.setAttribute('background', 'white');
      v.setAttribute('interaction-prompt', 'none'); // its wiggle would turn the camera of these pictures
      v.setAttribute('camera-orbit', `${thetaDeg}deg 75deg 110%`);
      for (const [k, value] of Object.entries(extra)) v.setAttribute(k, value);
      v.setAttribute('src', url);
      const detail = await loaded;
      await v.ready;
      await v.renderFrame();
      return detail;
    },
    { url: src, thetaDeg, extra },
  );
}

async function frame(opened: OpenedPage): Promise<{ data: Uint8Array; channels: number; pixels: number }> {
  const png = decode(await opened.page.locator('#viewer').screenshot({ type: 'png' }));
  return { data: png.data as Uint8Array, channels: png.channels, pixels: png.width * png.height };
}

function psnr(a: { data: Uint8Array; channels: number; pixels: number }, b: typeof a): number {
  let sum = 0;
  for (let i = 0; i < a.pixels; i++)
    for (let k = 0; k < 3; k++) sum += (a.data[i * a.channels + k] - b.data[i * b.channels + k]) ** 2;
  const mse = sum / (3 * a.pixels);
  return mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse);
}

describe('<relight-viewer> reads every splat format', () => {
  it('loads each format of the guitar capture by content, the right way up, within its PSNR of the PLY', async () => {
    const opened = await viewerPage();
    const base = '/tests/fixtures/formats/guitar-3k';
    const ply = await loadInto(opened, `${base}.ply`);
    expect(ply).toMatchObject({ format: 'ply', splats: 3029, upAxis: '-y', upAxisSource: 'guess' });
    const reference = await frame(opened);
    // The capture covers part of the frame: a blank frame would be all white.
    expect(reference.data.some((v, i) => i % reference.channels < 3 && v < 200)).toBe(true);
    const results: Record<string, number> = {};
    for (const [suffix, minDb] of Object.entries(MIN_PSNR_DB)) {
      const loaded = await loadInto(opened, `${base}.${suffix}`, ORBIT_THETA_DEG[suffix]);
      expect(loaded.splats, suffix).toBe(3029);
      expect(loaded.upAxis, suffix).toBe(suffix === 'glb' ? 'y' : '-y');
      results[suffix] = psnr(reference, await frame(opened));
      expect(results[suffix], `${suffix} PSNR`).toBeGreaterThan(minDb);
    }
    console.log(
      `frame PSNR against the PLY: ${Object.entries(results)
        .map(([k, v]) => `${k} ${v.toFixed(1)} dB`)
        .join(', ')}`,
    );
    // An unzipped SOG: meta.json, its images fetched beside it.
    expect(await loadInto(opened, `${base}-sog/meta.json`)).toMatchObject({ format: 'sog', splats: 3029 });
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it("relights the compact relightable .glb (written from the PLY by relight convert's writer) like the PLY itself", async () => {
    const scenes = join(REPO_ROOT, 'public/scenes');
    if (!existsSync(join(scenes, 'product.ply'))) await generateScenes(scenes);
    const cloud = parsePly(new Uint8Array(readFileSync(join(scenes, 'product.ply')))).cloud;
    await prepareCompactWriter();
    mkdirSync(join(REPO_ROOT, 'test-results'), { recursive: true });
    const glb = writeCompactGltf(cloud, { quality: 'medium', upAxis: 'z' });
    writeFileSync(join(REPO_ROOT, 'test-results/product.glb'), glb);
    const opened = await viewerPage();
    const relit = { mode: 'reference', 'environment-image': 'studio' };
    expect(await loadInto(opened, '/scenes/product.ply', 30, relit)).toMatchObject({ format: 'ply', upAxis: 'z' });
    const reference = await frame(opened);
    expect(await loadInto(opened, '/test-results/product.glb', 30, relit)).toMatchObject({
      format: 'gltf',
      upAxis: 'y',
      splats: cloud.count,
    });
    const db = psnr(reference, await frame(opened));
    console.log(
      `compact .glb (${(glb.length / cloud.count).toFixed(1)} B/splat) relit in the element: ${db.toFixed(1)} dB against the PLY`,
    );
    expect(glb.length / cloud.count).toBeLessThan(24);
    expect(db).toBeGreaterThan(50);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('draws a streaming PLY before its last byte: a preview of the splats read so far, then the whole scene', async () => {
    // A 3DGS SH3 scene of ~3 MB served at 1 MB/s: the sh3 fixture's splats tiled 6 times.
    const source = readFileSync(join(REPO_ROOT, 'tests/fixtures/formats/sh3-2k.ply'));
    const text = source.subarray(0, 4096).toString('latin1');
    const headerEnd = text.indexOf('end_header\n') + 'end_header\n'.length;
    const body = source.subarray(headerEnd);
    const copies = 6;
    const rowBytes = body.length / 2048;
    const out = Buffer.alloc(body.length * copies);
    for (let c = 0; c < copies; c++) {
      body.copy(out, c * body.length);
      // Shift each copy along x so the tiles do not overlap.
      for (let r = 0; r < 2048; r++) {
        const o = c * body.length + r * rowBytes;
        out.writeFloatLE(out.readFloatLE(o) + 2.2 * c, o);
      }
    }
    const header = Buffer.from(
      text.slice(0, headerEnd).replace('element vertex 2048', `element vertex ${2048 * copies}`),
      'latin1',
    );
    mkdirSync(join(REPO_ROOT, 'test-results'), { recursive: true });
    writeFileSync(join(REPO_ROOT, 'test-results/streaming.ply'), Buffer.concat([header, out]));
    const opened = await viewerPage();
    const timeline = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & { ready: Promise<void> };
      const t0 = performance.now();
      const events: { type: string; t: number; splats?: number; loadedBytes?: number }[] = [];
      v.addEventListener('progress', (e) =>
        events.push({ type: 'progress', t: performance.now() - t0, ...(e as unknown as CustomEvent).detail }),
      );
      v.addEventListener('preview', (e) =>
        events.push({ type: 'preview', t: performance.now() - t0, ...(e as CustomEvent).detail }),
      );
      const loaded = new Promise<void>((resolve) =>
        v.addEventListener(
          'load',
          (e) => {
            events.push({ type: 'load', t: performance.now() - t0, ...(e as CustomEvent).detail });
            resolve();
          },
          { once: true },
        ),
      );
      v.setAttribute('background', 'white');
      v.setAttribute('src', '/throttled/1000000/test-results/streaming.ply');
      await loaded;
      await v.ready;
      return events;
    });
    const preview = timeline.find((e) => e.type === 'preview');
    const load = timeline.find((e) => e.type === 'load')!;
    console.log(
      `streaming PLY (${2048 * copies} splats, 1 MB/s): first preview frame at ${preview?.t.toFixed(0)} ms with ${preview?.splats} splats, load at ${load.t.toFixed(0)} ms`,
    );
    expect(preview).toBeDefined();
    expect(preview!.t).toBeLessThan(load.t);
    expect(preview!.splats).toBeGreaterThan(0);
    expect(preview!.splats).toBeLessThan(2048 * copies);
    expect(load.splats).toBe(2048 * copies);
    // Progress counts splats as they stream.
    const counts = timeline.filter((e) => e.type === 'progress').map((e) => e.splats!);
    expect(counts.some((n) => n > 0 && n < 2048 * copies)).toBe(true);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);
});
