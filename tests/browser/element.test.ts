// End-to-end tests of <relight-viewer> and the demo pages (index.html, grid.html) in headless Chromium on WebGPU
// (SwiftShader). The element requests a device with no features and default limits (checked here), so nothing
// depends on what Safari on iPhone lacks. Pixels come from screenshots; GPU textures are counted by wrapping
// GPUDevice.createTexture / GPUTexture.destroy before the page runs. Most cases use `mode="reference"`: its
// environment builds in ~2 s on a software rasteriser, the studio profile in ~50 s (one case covers studio).
//
// Regenerate the element's goldens (after a deliberate change; look at them before committing):
//   UPDATE_GOLDENS=1 npm test -- tests/browser/element.test.ts
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { decode, encode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { DELTA_E, MAX_DELTA_E, MAX_DIFFERENT, compareImages } from './image-compare.ts';

const GOLDENS = join(REPO_ROOT, 'tests/browser/goldens');
const UPDATE = process.env.UPDATE_GOLDENS === '1';

/** Counts live GPU textures and records every requestDevice descriptor (runs before the page's scripts). */
const INSTRUMENT = `
(() => {
  const stats = { live: 0, created: 0, devices: [], descriptors: [] };
  window.__gpuStats = stats;
  if (!window.GPUDevice) return;
  const create = GPUDevice.prototype.createTexture;
  GPUDevice.prototype.createTexture = function (d) {
    const t = create.call(this, d);
    stats.live++; stats.created++;
    let destroyed = false;
    const destroy = t.destroy.bind(t);
    t.destroy = () => { if (!destroyed) { destroyed = true; stats.live--; } destroy(); };
    return t;
  };
  const request = GPUAdapter.prototype.requestDevice;
  GPUAdapter.prototype.requestDevice = async function (d) {
    stats.descriptors.push(JSON.parse(JSON.stringify(d ?? {})));
    const device = await request.call(this, d);
    stats.devices.push(device);
    return device;
  };
})();
`;

interface GpuStats {
  live: number;
  created: number;
  devices: unknown[];
  descriptors: { requiredFeatures?: string[]; requiredLimits?: Record<string, number> }[];
}

let session: BrowserSession;

beforeAll(async () => {
  if (!['product', 'spheres', 'chrome-sphere'].every((s) => existsSync(join(REPO_ROOT, 'public/scenes', `${s}.ply`)))) {
    await generateScenes(join(REPO_ROOT, 'public/scenes'));
  }
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

interface Shot {
  width: number;
  height: number;
  data: Uint8Array;
  channels: number;
}

async function shot(opened: OpenedPage, selector = '#viewer'): Promise<Shot> {
  const png = decode(await opened.page.locator(selector).screenshot({ type: 'png' }));
  return { width: png.width, height: png.height, data: png.data as Uint8Array, channels: png.channels };
}

/** Mean absolute 8-bit difference over the pixels where `mask` holds (all when absent). */
function meanDiff(a: Shot, b: Shot, mask?: (i: number) => boolean): number {
  let sum = 0,
    n = 0;
  for (let i = 0; i < a.width * a.height; i++) {
    if (mask && !mask(i)) continue;
    for (let k = 0; k < 3; k++) sum += Math.abs(a.data[i * a.channels + k] - b.data[i * b.channels + k]);
    n++;
  }
  return n ? sum / (3 * n) : 0;
}

/** The product page, the viewer set up by `attributes`, drawn once (renderFrame). */
async function productPage(
  attributes: Record<string, string>,
  viewport = { width: 640, height: 360 },
): Promise<OpenedPage> {
  const opened = await session.open('/index.html', { viewport, init: INSTRUMENT });
  await opened.page.evaluate(async (attrs) => {
    const v = document.getElementById('viewer')!;
    // The demo's hotspots (its product's labelled buttons, element-hotspot*.test.ts) stay out of these pictures, and
    // out of gbuffer="auto"'s choice: a viewer with hotspots reads depth back, so auto draws the precise layout.
    for (const h of v.querySelectorAll('[slot^="hotspot-"]')) h.remove();
    // The interaction prompt (a hand over an idle view, element-camera.test.ts) stays out of these pictures.
    for (const [k, val] of Object.entries({ 'interaction-prompt': 'none', ...attrs })) v.setAttribute(k, val);
    await (v as unknown as { renderFrame(): Promise<void> }).renderFrame();
  }, attributes);
  return opened;
}

async function setAndDraw(opened: OpenedPage, attributes: Record<string, string>): Promise<Shot> {
  await opened.page.evaluate(async (attrs) => {
    const v = document.getElementById('viewer') as unknown as HTMLElement & {
      renderFrame(): Promise<void>;
      jumpCameraToGoal(): void;
    };
    for (const [k, val] of Object.entries(attrs)) v.setAttribute(k, val);
    v.jumpCameraToGoal(); // camera attributes interpolate (interpolation-decay); the shot is of the goal
    await v.renderFrame();
  }, attributes);
  return shot(opened);
}

const REFERENCE = {
  mode: 'reference',
  background: 'environment',
  'environment-image': 'studio',
  src: 'scenes/chrome-sphere.ply',
  'camera-orbit': '0deg 75deg 105%',
};

describe('<relight-viewer> on the demo product page', () => {
  it('requests a Safari-like device: no optional features, default limits', async () => {
    const opened = await productPage({ mode: 'reference' });
    const stats = await opened.page.evaluate(() => (window as unknown as { __gpuStats: GpuStats }).__gpuStats);
    expect(stats.descriptors).toHaveLength(1);
    expect(stats.descriptors[0].requiredFeatures ?? []).toEqual([]);
    expect(Object.keys(stats.descriptors[0].requiredLimits ?? {})).toEqual([]);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('switching the environment changes the reflections and the sky; the diffuse base stays', async () => {
    const opened = await productPage(REFERENCE);
    const shadedA = await shot(opened);
    const baseA = await setAndDraw(opened, { 'debug-view': 'base' });
    const alpha = await setAndDraw(opened, { 'debug-view': 'alpha' });
    await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        setEnvironment(s: string): Promise<void>;
      };
      v.setAttribute('debug-view', 'base');
      await v.setEnvironment('sunset');
    });
    const baseB = await setAndDraw(opened, {});
    const shadedB = await setAndDraw(opened, { 'debug-view': 'shaded' });
    const onObject = (i: number) => alpha.data[i * alpha.channels] > 250;
    const sky = (i: number) => alpha.data[i * alpha.channels] < 5;
    const object = meanDiff(shadedA, shadedB, onObject),
      background = meanDiff(shadedA, shadedB, sky),
      base = meanDiff(baseA, baseB);
    console.log(
      `studio → sunset: reflections Δ ${object.toFixed(1)}, sky Δ ${background.toFixed(1)}, base Δ ${base.toFixed(2)} (8-bit means)`,
    );
    expect(object).toBeGreaterThan(5);
    expect(background).toBeGreaterThan(5);
    expect(base).toBeLessThan(0.5);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it("gbuffer: auto (the default) draws the compact 16 B/pixel G-buffer where the scene fits it, precise for the depth view; bad values and compact's missing depth view report their codes", async () => {
    const opened = await productPage(REFERENCE);
    const auto = await shot(opened);
    const precise = await setAndDraw(opened, { gbuffer: 'precise' });
    const compact = await setAndDraw(opened, { gbuffer: 'compact' });
    const alpha = await setAndDraw(opened, { 'debug-view': 'alpha' });
    const onObject = (i: number) => alpha.data[i * alpha.channels] > 250;
    const object = meanDiff(precise, compact, onObject),
      whole = meanDiff(precise, compact);
    console.log(
      `precise → compact G-buffer: chrome sphere Δ ${object.toFixed(2)}, whole frame Δ ${whole.toFixed(2)} (8-bit means)`,
    );
    // The product page's base colours are bounded well inside the compact range, so auto is compact, pixel for pixel.
    expect(meanDiff(auto, compact)).toBe(0);
    // 10-bit normals move a mirror's reflections a little (reference-render.test.ts: 55.6 → 45.1 dB against float64);
    // a wrong decode (the normal's 2·x − α, the base range) moves them by tens of levels.
    expect(object).toBeGreaterThan(0);
    expect(object).toBeLessThan(2);
    // auto draws the depth view with the precise layout: the same image as asking for precise.
    const depthPrecise = await setAndDraw(opened, { gbuffer: 'precise', 'debug-view': 'depth' });
    const depthAuto = await setAndDraw(opened, { gbuffer: 'auto' });
    expect(meanDiff(depthPrecise, depthAuto)).toBe(0);
    expect(meanDiff(depthAuto, alpha)).toBeGreaterThan(1);
    const codes = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & { renderFrame(): Promise<void> };
      const wait = () =>
        new Promise<string>((resolve) =>
          v.addEventListener('error', (e) => resolve((e as unknown as CustomEvent<{ code: string }>).detail.code), {
            once: true,
          }),
        );
      const depth = wait();
      v.setAttribute('gbuffer', 'compact');
      void v.renderFrame().catch(() => undefined);
      const a = await depth;
      const bad = wait();
      v.setAttribute('gbuffer', 'tiny');
      return { a, b: await bad };
    });
    expect(codes).toEqual({ a: 'render-unsupported', b: 'bad-attribute' });
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('rotating the environment moves the sky and the reflections together', async () => {
    // The chrome sphere is (nearly) symmetric about its up axis: turning the camera and the environment by the same
    // angle must give the same image; turning the environment alone must not. A reflection matrix that differed
    // from the sky's would break the first.
    const opened = await productPage(REFERENCE, { width: 320, height: 240 });
    const a = await shot(opened);
    const both = await setAndDraw(opened, { 'environment-rotation': '70', 'camera-orbit': '70deg 75deg 105%' });
    const envOnly = await setAndDraw(opened, { 'environment-rotation': '70', 'camera-orbit': '0deg 75deg 105%' });
    const together = meanDiff(a, both),
      apart = meanDiff(a, envOnly);
    console.log(
      `environment and camera turned together: Δ ${together.toFixed(2)}; environment alone: Δ ${apart.toFixed(2)}`,
    );
    expect(apart).toBeGreaterThan(5);
    expect(together).toBeLessThan(0.25 * apart);
    await opened.page.close();
  }, 300_000);

  it('a touch drag orbits the camera and fires camera-change', async () => {
    const opened = await productPage({ mode: 'reference', src: 'scenes/product.ply' }, { width: 400, height: 300 });
    const before = await shot(opened);
    const result = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        getCameraOrbit(): { theta: number };
        renderFrame(): Promise<void>;
      };
      const canvas = v.shadowRoot!.querySelector('canvas')!;
      const theta0 = v.getCameraOrbit().theta;
      let changes = 0;
      v.addEventListener('camera-change', () => changes++);
      const r = canvas.getBoundingClientRect();
      const at = (x: number) => ({
        pointerId: 7,
        pointerType: 'touch',
        isPrimary: true,
        clientX: r.left + x,
        clientY: r.top + r.height / 2,
        bubbles: true,
      });
      canvas.dispatchEvent(new PointerEvent('pointerdown', at(100)));
      for (let x = 110; x <= 200; x += 10) canvas.dispatchEvent(new PointerEvent('pointermove', at(x)));
      canvas.dispatchEvent(new PointerEvent('pointerup', at(200)));
      await v.renderFrame();
      return { dTheta: v.getCameraOrbit().theta - theta0, changes };
    });
    const after = await shot(opened);
    console.log(
      `touch drag of 100 px: Δθ ${result.dTheta.toFixed(3)} rad, ${result.changes} camera-change events, image Δ ${meanDiff(before, after).toFixed(1)}`,
    );
    expect(result.dTheta).toBeLessThan(-0.1); // dragging right turns the object right: the camera goes left
    expect(result.changes).toBeGreaterThan(0);
    expect(meanDiff(before, after)).toBeGreaterThan(1);
    await opened.page.close();
  }, 300_000);

  it('the material override changes the relit image; toBlob gives a PNG of the frame; bad environments report their codes', async () => {
    const opened = await productPage(REFERENCE, { width: 320, height: 240 });
    const trained = await shot(opened);
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        materialOverride: { reflectance: number; roughness: number } | null;
        renderFrame(): Promise<void>;
        toBlob(): Promise<Blob>;
        setEnvironment(s: string | Uint8Array): Promise<void>;
      };
      v.materialOverride = { reflectance: 0, roughness: 1 };
      await v.renderFrame();
      const blob = await v.toBlob();
      const head = new Uint8Array(await blob.slice(0, 8).arrayBuffer());
      let rangeError = '';
      try {
        v.materialOverride = { reflectance: 2, roughness: 0 };
      } catch (e) {
        rangeError = (e as Error).name;
      }
      const codes: string[] = [];
      v.addEventListener('error', (e) => codes.push((e as unknown as CustomEvent<{ code: string }>).detail.code));
      await v.setEnvironment('hdri/does-not-exist.hdr').catch(() => undefined);
      await v.setEnvironment(new Uint8Array([1, 2, 3, 4])).catch(() => undefined);
      // The environment on screen stays: the viewer still draws.
      const stillDraws = await v.renderFrame().then(
        () => true,
        () => false,
      );
      return {
        stillDraws,
        type: blob.type,
        size: blob.size,
        png: [...head.slice(1, 4)].map((c) => String.fromCharCode(c)).join(''),
        rangeError,
        codes,
      };
    });
    // A matte override turns the chrome sphere from a mirror into a flat, lighter diffuse disc.
    const matte = await shot(opened);
    expect(meanDiff(trained, matte)).toBeGreaterThan(3);
    expect([r.type, r.png]).toEqual(['image/png', 'PNG']);
    expect(r.size).toBeGreaterThan(1000);
    expect(r.rangeError).toBe('RangeError');
    expect(r.codes).toEqual(['environment-failed', 'environment-failed']);
    expect(r.stillDraws).toBe(true);
    await opened.page.close();
  }, 300_000);

  it('auto-rotate turns the camera, and stops under prefers-reduced-motion', async () => {
    const opened = await productPage({ mode: 'reference', src: 'scenes/spheres.ply' }, { width: 320, height: 240 });
    // Frames on SwiftShader can take longer than the per-frame step cap (0.1 s), so the turn is awaited, not timed:
    // it must start, and never run faster than 30°/s of wall time (plus one capped step).
    const turn = async (reduce: boolean) => {
      await opened.page.emulateMedia({ reducedMotion: reduce ? 'reduce' : 'no-preference' });
      return opened.page.evaluate(async (reduce) => {
        const v = document.getElementById('viewer') as unknown as HTMLElement & { getCameraOrbit(): { theta: number } };
        v.setAttribute('auto-rotate', '');
        const t0 = v.getCameraOrbit().theta,
          start = performance.now();
        const deadline = start + (reduce ? 1500 : 60_000);
        while (performance.now() < deadline && (reduce || v.getCameraOrbit().theta - t0 <= 0.05)) {
          await new Promise((r) => setTimeout(r, 50));
        }
        const dt = v.getCameraOrbit().theta - t0,
          seconds = (performance.now() - start) / 1000;
        v.removeAttribute('auto-rotate');
        return { dt, seconds };
      }, reduce);
    };
    const reduced = await turn(true),
      normal = await turn(false);
    console.log(
      `auto-rotate: Δθ ${reduced.dt.toFixed(3)} rad in ${reduced.seconds.toFixed(1)} s with reduced motion, ` +
        `${normal.dt.toFixed(3)} rad in ${normal.seconds.toFixed(1)} s without`,
    );
    expect(reduced.dt).toBe(0);
    expect(normal.dt).toBeGreaterThan(0.05);
    // The first frame's step may cover up to the 0.1 s cap of time before the attribute was set.
    expect(normal.dt).toBeLessThanOrEqual(((normal.seconds + 0.1) * 30 * Math.PI) / 180 + 1e-6);
    await opened.page.close();
  }, 300_000);

  it('pinch zooms, a two-finger drag pans, the keyboard orbits and zooms; all within the orbit limits', async () => {
    const opened = await productPage(
      { mode: 'reference', src: 'scenes/product.ply', 'max-camera-orbit': 'auto 100deg 130%' },
      { width: 400, height: 300 },
    );
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        getCameraOrbit(): { theta: number; phi: number; radius: number };
        renderFrame(): Promise<void>;
        jumpCameraToGoal(): void;
      };
      const canvas = v.shadowRoot!.querySelector('canvas')!;
      const rect = canvas.getBoundingClientRect();
      const ev = (type: string, id: number, x: number, y: number) =>
        canvas.dispatchEvent(
          new PointerEvent(type, {
            pointerId: id,
            pointerType: 'touch',
            clientX: rect.left + x,
            clientY: rect.top + y,
            bubbles: true,
          }),
        );
      const o0 = v.getCameraOrbit();
      // Pinch out: two fingers move apart, the distance shrinks.
      ev('pointerdown', 1, 150, 150);
      ev('pointerdown', 2, 250, 150);
      for (let d = 0; d <= 40; d += 10) {
        ev('pointermove', 1, 150 - d, 150);
        ev('pointermove', 2, 250 + d, 150);
      }
      const zoomed = v.getCameraOrbit();
      // Two-finger drag down: the orbit stays, the target moves (camera-change fires).
      let changes = 0;
      v.addEventListener('camera-change', () => changes++);
      for (let dy = 0; dy <= 40; dy += 10) {
        ev('pointermove', 1, 110, 150 + dy);
        ev('pointermove', 2, 290, 150 + dy);
      }
      ev('pointerup', 1, 110, 190);
      ev('pointerup', 2, 290, 190);
      const panned = v.getCameraOrbit();
      // Keyboard: ArrowUp raises φ by 10° per press until max-camera-orbit's 100°; '-' zooms out to 130 % at most.
      canvas.focus();
      for (let i = 0; i < 10; i++)
        canvas.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowUp', bubbles: true }));
      for (let i = 0; i < 30; i++) canvas.dispatchEvent(new KeyboardEvent('keydown', { key: '-', bubbles: true }));
      v.jumpCameraToGoal(); // key steps interpolate; their goal is what the limits hold
      const keyed = v.getCameraOrbit();
      await v.renderFrame();
      return { o0, zoomed, panned, keyed, changes };
    });
    expect(r.zoomed.radius).toBeLessThan(0.9 * r.o0.radius);
    expect(r.panned.radius).toBeCloseTo(r.zoomed.radius, 6);
    expect(r.changes).toBeGreaterThan(0);
    expect(r.keyed.phi).toBeCloseTo((100 * Math.PI) / 180, 6);
    // 130 % of the framing distance, which is the default orbit's 105 % / 1.05.
    expect(r.keyed.radius).toBeCloseTo((r.o0.radius / 1.05) * 1.3, 6);
    await opened.page.close();
  }, 300_000);

  it('a viewer scrolled out of view stops drawing (no GPU submits while auto-rotating off screen)', async () => {
    const opened = await session.open('/grid.html?count=6&mode=reference', {
      viewport: { width: 480, height: 300 },
      init:
        INSTRUMENT +
        `
      (() => { const s = window.__gpuStats; s.submits = 0; const submit = GPUQueue.prototype.submit;
        GPUQueue.prototype.submit = function (b) { s.submits++; return submit.call(this, b); }; })();`,
    });
    const r = await opened.page.evaluate(async () => {
      const stats = (window as unknown as { __gpuStats: { submits: number } }).__gpuStats;
      const viewers = [...document.querySelectorAll('relight-viewer')] as unknown as (HTMLElement & {
        ready: Promise<void>;
        renderFrame(): Promise<void>;
      })[];
      await Promise.all(viewers.map((v) => v.ready));
      // Draw every tile once and let them settle, so only the auto-rotating one has a reason to draw.
      await Promise.all(viewers.map((v) => v.renderFrame()));
      window.scrollTo(0, 0);
      const first = viewers[0] as unknown as HTMLElement & { getCameraOrbit(): { theta: number } };
      const errors: string[] = [];
      first.addEventListener('error', (e) =>
        errors.push((e as unknown as CustomEvent<{ code: string; message: string }>).detail.message),
      );
      first.setAttribute('auto-rotate', '');
      const count = async () => {
        await new Promise((res) => setTimeout(res, 1000));
        const before = stats.submits,
          theta = first.getCameraOrbit().theta;
        await new Promise((res) => setTimeout(res, 4000)); // SwiftShader draws a frame in about a second
        return { submits: stats.submits - before, turned: first.getCameraOrbit().theta - theta };
      };
      const onScreen = await count();
      if (errors.length) throw new Error(errors.join('; '));
      window.scrollTo(0, document.body.scrollHeight);
      // A frame already requested when the page scrolled may still be drawn (a SwiftShader frame takes about a
      // second, and the IntersectionObserver reports after it): let it finish before counting.
      await new Promise((res) => setTimeout(res, 3000));
      const offScreen = await count();
      return { onScreen, offScreen };
    });
    console.log(
      `in 4 s of auto-rotate: on screen ${r.onScreen.submits} GPU submits, Δθ ${r.onScreen.turned.toFixed(3)}; scrolled away ${r.offScreen.submits} submits, Δθ ${r.offScreen.turned.toFixed(3)}`,
    );
    expect(r.onScreen.submits).toBeGreaterThan(0);
    expect(r.onScreen.turned).toBeGreaterThan(0);
    expect(r.offScreen.submits).toBe(0);
    expect(r.offScreen.turned).toBe(0);
    await opened.page.close();
  }, 300_000);

  it('a broken src shows the message and fires error with the loader code; a bad attribute reports bad-attribute', async () => {
    const opened = await productPage({ mode: 'reference' }, { width: 320, height: 240 });
    const codes = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer')!;
      const wait = () =>
        new Promise<string>((resolve) =>
          v.addEventListener('error', (e) => resolve((e as unknown as CustomEvent<{ code: string }>).detail.code), {
            once: true,
          }),
        );
      const missing = wait();
      v.setAttribute('src', 'scenes/does-not-exist.ply');
      const a = await missing;
      const notPly = wait();
      v.setAttribute('src', 'hdri/park.hdr');
      const b = await notPly;
      const message = v.shadowRoot!.querySelector('.message') as HTMLElement;
      const badOrbit = wait();
      v.setAttribute('camera-orbit', 'sideways');
      const c = await badOrbit;
      return { a, b, c, message: message.hidden ? null : message.textContent };
    });
    expect(codes.a).toBe('fetch-failed');
    expect(codes.b).toBe('format-unknown');
    expect(codes.c).toBe('bad-attribute');
    expect(codes.message).toBeTruthy();
    expect(opened.errors.filter((e) => !e.includes('404'))).toEqual([]); // the 404 itself is logged by the browser
    await opened.page.close();
  }, 300_000);

  it('without WebGPU: the poster and a message in the element, an error event, no uncaught error', async () => {
    const opened = await session.open('/index.html', {
      viewport: { width: 320, height: 240 },
      init: 'Object.defineProperty(Navigator.prototype, "gpu", { get: () => undefined });',
    });
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer')!;
      const code = new Promise<string>((resolve) =>
        v.addEventListener('error', (e) => resolve((e as unknown as CustomEvent<{ code: string }>).detail.code), {
          once: true,
        }),
      );
      v.setAttribute('poster', 'data:image/gif;base64,R0lGODlhAQABAAAAACw=');
      v.setAttribute('src', 'scenes/spheres.ply');
      const c = await code;
      const root = v.shadowRoot!;
      return {
        code: c,
        message: (root.querySelector('.message') as HTMLElement).hidden
          ? null
          : root.querySelector('.message')!.textContent,
        poster: !(root.querySelector('img.poster') as HTMLElement).hidden,
      };
    });
    expect(r.code).toBe('webgpu-unavailable');
    expect(r.message).toMatch(/This browser can't show this 3D view/); // plain words for shoppers (issue 17, defect 5)
    expect(r.poster).toBe(true);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('recovers from a lost device: error event device-lost, then a new device and the scene drawn again', async () => {
    const opened = await productPage({ mode: 'reference', src: 'scenes/spheres.ply' }, { width: 320, height: 240 });
    const before = await shot(opened);
    const r = await opened.page.evaluate(async () => {
      const stats = (window as unknown as { __gpuStats: { devices: GPUDevice[] } }).__gpuStats;
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        ready: Promise<void>;
        renderFrame(): Promise<void>;
      };
      const lost = new Promise<string>((resolve) =>
        v.addEventListener('error', (e) => resolve((e as unknown as CustomEvent<{ code: string }>).detail.code), {
          once: true,
        }),
      );
      stats.devices[0].destroy();
      const code = await lost;
      await new Promise((res) => v.addEventListener('load', res, { once: true }));
      await v.renderFrame();
      return { code, devices: stats.devices.length };
    });
    const after = await shot(opened);
    expect(r.code).toBe('device-lost');
    expect(r.devices).toBe(2);
    expect(meanDiff(before, after)).toBeLessThan(1);
    await opened.page.close();
  }, 300_000);

  it('50 rapid environment switches end on the last one, with no growth in live GPU textures', async () => {
    const opened = await productPage(REFERENCE, { width: 320, height: 240 });
    const r = await opened.page.evaluate(async () => {
      const stats = (window as unknown as { __gpuStats: { live: number } }).__gpuStats;
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        setEnvironment(s: string): Promise<void>;
      };
      const names = ['apartment', 'city', 'forest', 'night', 'park', 'studio', 'sunset', 'warehouse'];
      let lastKey = '';
      v.addEventListener('environment-change', (e) => (lastKey = (e as CustomEvent<{ key: string }>).detail.key));
      const burst = async (offset: number) => {
        const all: Promise<void>[] = [];
        for (let i = 0; i < 50; i++) all.push(v.setEnvironment(names[(i + offset) % names.length]));
        await Promise.all(all);
        return { live: stats.live, key: lastKey, expected: names[(49 + offset) % names.length] };
      };
      const start = stats.live;
      // Six bursts ending on six different names: the cache (4 idle + the one on screen) is full after the fourth.
      const bursts = [];
      for (const offset of [0, 1, 2, 3, 4, 5]) bursts.push(await burst(offset));
      return { start, bursts };
    });
    const lives = r.bursts.map((b) => b.live);
    console.log(`live GPU textures: ${r.start} before, ${lives.join(' / ')} after each burst of 50 switches`);
    for (const b of r.bursts) expect(b.key).toContain(`hdri/${b.expected}.hdr|`);
    // The cache holds at most 4 environments beyond the one on screen, of 2–3 textures each (the cube, its shading
    // atlas, the sky when it is the background); once it is full, switching more creates nothing that stays.
    for (const live of lives) expect(live).toBeLessThanOrEqual(r.start + 12);
    expect(lives[4]).toBeLessThanOrEqual(lives[3]);
    expect(lives[5]).toBeLessThanOrEqual(lives[3]);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 600_000);

  it.each([
    // Pinned to the precise G-buffer: at the mirror's grazing edge compact's 10-bit normal moves 7 of 129,600 pixels by
    // up to ΔE 25.6, past the golden's worst-pixel bound; the product golden below checks the default (auto: compact).
    [
      'element-reference-spheres',
      {
        gbuffer: 'precise',
        mode: 'reference',
        src: 'scenes/spheres.ply',
        'environment-image': 'park',
        background: 'white',
        'camera-orbit': '0deg 80deg 60%',
      },
    ],
    [
      'element-studio-product-sky',
      {
        mode: 'studio',
        src: 'scenes/product.ply',
        'environment-image': 'sunset',
        background: 'environment',
        'camera-orbit': '30deg 70deg 105%',
      },
    ],
  ] as const)(
    '%s matches its golden',
    async (name, attributes) => {
      const opened = await productPage(attributes, { width: 480, height: 270 });
      const s = await shot(opened);
      const file = join(GOLDENS, `${name}.png`);
      if (UPDATE || !existsSync(file)) {
        if (!UPDATE)
          throw new Error(`no golden ${file}: run UPDATE_GOLDENS=1 npm test -- tests/browser/element.test.ts`);
        writeFileSync(file, encode({ width: s.width, height: s.height, data: s.data, channels: s.channels }));
        return;
      }
      const golden = decode(readFileSync(file));
      const { different, worst } = compareImages(
        s.data,
        golden.data as Uint8Array,
        s.width * s.height,
        s.channels,
        golden.channels,
      );
      console.log(
        `${name}: ${(100 * different).toFixed(2)} % of pixels over ΔE ${DELTA_E}, worst ΔE ${worst.toFixed(1)}`,
      );
      expect(different).toBeLessThanOrEqual(MAX_DIFFERENT);
      expect(worst).toBeLessThanOrEqual(MAX_DELTA_E);
      await opened.page.close();
    },
    600_000,
  );
});

describe('the grid page: many viewers, one device', () => {
  it('12 viewers share one GPUDevice and all render; lazy ones fetch nothing before they are scrolled to', async () => {
    const plyServed = () => session.server.served.filter((p) => p.endsWith('.ply')).length;
    const start = plyServed();
    const opened = await session.open('/grid.html?count=12&mode=reference', {
      viewport: { width: 480, height: 300 },
      init: INSTRUMENT,
    });
    // The eager eight load now (drawn or not: most are off screen); the lazy four must have fetched nothing.
    await opened.page.evaluate(async () => {
      const viewers = [...document.querySelectorAll('relight-viewer')].slice(0, 8) as unknown as {
        ready: Promise<void>;
      }[];
      await Promise.all(viewers.map((v) => v.ready));
    });
    const eagerRequests = plyServed() - start;
    expect(eagerRequests).toBe(8);
    // Scroll the rest into view: they load and draw.
    const drawn = await opened.page.evaluate(async () => {
      const viewers = [...document.querySelectorAll('relight-viewer')] as unknown as (HTMLElement & {
        ready: Promise<void>;
        renderFrame(): Promise<void>;
      })[];
      for (const v of viewers) {
        v.scrollIntoView();
        await new Promise((r) => setTimeout(r, 50));
      }
      await Promise.all(viewers.map((v) => v.renderFrame()));
      return viewers.length;
    });
    expect(drawn).toBe(12);
    expect(plyServed() - start).toBe(12);
    const stats = await opened.page.evaluate(
      () => (window as unknown as { __gpuStats: GpuStats }).__gpuStats.devices.length,
    );
    expect(stats).toBe(1);
    // Every tile shows something other than its white background.
    for (let i = 0; i < 12; i++) {
      const el = opened.page.locator('relight-viewer').nth(i);
      await el.scrollIntoViewIfNeeded();
      const png = decode(await el.screenshot({ type: 'png' }));
      let covered = 0;
      for (let p = 0; p < png.width * png.height; p++) {
        const o = p * png.channels;
        if (png.data[o] + png.data[o + 1] + png.data[o + 2] < 3 * 235) covered++;
      }
      expect(covered, `viewer ${i}`).toBeGreaterThan(200);
    }
    console.log(`grid: ${eagerRequests} .ply requests before scrolling (8 eager), 12 after; one device`);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 600_000);
});
