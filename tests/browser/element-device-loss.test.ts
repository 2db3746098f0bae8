// <relight-viewer> over a lost GPU device at every stage (issue 18 §2), in headless Chromium on SwiftShader, with
// `device.destroy()` as the loss. The page (tests/browser/pages/element-device-loss.ts) reaches the shared device by
// recording every device the page opens, and destroys it during parse, upload, the environment build, mid-frame
// with a camera motion running, a toBlob() and a pick, and twice in a row. After one loss the element must be back by
// itself on a new device: the same frame as a fresh load (pixels compared), the same live GPU bytes on the new
// device as a fresh load's (tests/support/gpu-memory-tracker.ts), nothing it holds made by the old device
// (tests/support/device-reach.ts), and exactly one non-fatal `device-lost` error event. A second loss in a row is
// one fatal `device-lost` with the shopper's message up; reload() then tries again. The Viewer's own state machine
// over each stage is tests/viewer/device-loss.test.ts.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT, decodePng, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';

const PAGE = '/tests/browser/pages/element-device-loss.html';
const SCENE = '/scenes/chrome-sphere.ply';
const ATTRIBUTES = {
  mode: 'reference',
  src: SCENE,
  'environment-image': 'studio',
  background: 'white',
  gbuffer: 'precise',
};
/** The element's size in the page (CSS px, DPR 1): the pick below is its centre. */
const WIDTH = 160;
const HEIGHT = 120;

interface Baseline {
  /** The element's screenshot, RGBA8. */
  pixels: Uint8Array;
  /** toBlob()'s PNG, decoded to RGBA8. */
  blob: Uint8Array;
  bytes: number;
  pick: { x: number; y: number; z: number } | null;
}

interface PageState {
  devices: number;
  errors: { type: string; code: string; message: string }[];
  loads: number;
  message: string | null;
  poster: boolean;
  memory: { bytes: number; buffers: number; textures: number };
  oldReached: string[];
  whileLost: { message: string | null; poster: boolean }[];
}

let session: BrowserSession;
let baseline: Baseline;
/** Recovery times (destroy → the load event on the new device), ms, by stage: logged for docs/RELIABILITY.md. */
const recoveries: Record<string, number> = {};

const meanDiff = (a: Uint8Array, b: Uint8Array) => {
  let sum = 0;
  for (let i = 0; i < a.length; i++) if (i % 4 !== 3) sum += Math.abs(a[i] - b[i]);
  return sum / ((a.length / 4) * 3);
};

async function open(attributes: Record<string, string> = ATTRIBUTES): Promise<OpenedPage> {
  const opened = await session.open(PAGE, { viewport: { width: WIDTH, height: HEIGHT } });
  await opened.page.evaluate((attrs) => window.loss.open(attrs), attributes);
  return opened;
}

async function screenshot(opened: OpenedPage): Promise<Uint8Array> {
  await opened.page.evaluate(() => window.loss.viewer.renderFrame());
  return decodePng(await opened.page.locator('#viewer').screenshot({ type: 'png' })).data;
}

/** The page's view of what it holds now. */
const state = (opened: OpenedPage): Promise<PageState> => opened.page.evaluate(() => window.loss.state());

/** Waits for `ready` and then for the sort of the camera now on screen (a frame drawn, the order that follows). */
async function settle(opened: OpenedPage): Promise<void> {
  await opened.page.evaluate(async () => {
    await window.loss.viewer.ready;
    await window.loss.viewer.renderFrame();
    await new Promise((resolve) => setTimeout(resolve, 300));
    await window.loss.viewer.renderFrame();
  });
}

/** Back on a new device, as a fresh load: frame, live bytes, nothing of the old device, one non-fatal report. */
async function expectRecovered(opened: OpenedPage, stage: string, devices = 2): Promise<void> {
  await settle(opened);
  const after = await screenshot(opened);
  const s = await state(opened);
  const ms = await opened.page.evaluate(() => window.loss.recoveryMs());
  if (ms !== null) recoveries[stage] = ms;
  console.log(`${stage}: recovered in ${ms?.toFixed(0)} ms; live GPU ${s.memory.bytes} B (fresh: ${baseline.bytes} B)`);
  expect(s.devices).toBe(devices);
  expect(s.errors.map((e) => [e.type, e.code])).toEqual([['webglcontextlost', 'device-lost']]);
  // While it came back: the shopper's words over the poster (the canvas is empty); both gone once the scene is.
  expect(s.whileLost).toEqual([{ message: 'The display was reset. The 3D view is coming back…', poster: true }]);
  expect(s.message).toBeNull();
  expect(s.poster).toBe(false);
  expect(s.memory.bytes).toBe(baseline.bytes);
  expect(s.oldReached).toEqual([]);
  expect(meanDiff(after, baseline.pixels)).toBeLessThan(1);
  expect(opened.errors).toEqual([]);
}

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/chrome-sphere.ply')))
    await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
  const opened = await open();
  await settle(opened);
  const pixels = await screenshot(opened);
  const png = await opened.page.evaluate(async () => {
    const blob = await window.loss.viewer.toBlob();
    return [...new Uint8Array(await blob.arrayBuffer())];
  });
  const pick = await opened.page.evaluate(
    async ([x, y]) => (await window.loss.viewer.positionAndNormalFromPoint(x, y))?.position ?? null,
    [WIDTH / 2, HEIGHT / 2],
  );
  const s = await state(opened);
  expect(s.errors).toEqual([]);
  baseline = { pixels, blob: decodePng(new Uint8Array(png)).data, bytes: s.memory.bytes, pick };
  console.log(`fresh load: live GPU ${s.memory.bytes} B in ${s.memory.buffers} buffers, ${s.memory.textures} textures`);
  await opened.page.close();
}, 300_000);

afterAll(async () => {
  console.log(`recovery times (ms, SwiftShader): ${JSON.stringify(recoveries)}`);
  await session?.close();
});

describe('<relight-viewer> over a lost device', () => {
  it('during parse (the worker still decoding a throttled file): back by itself, as a fresh load', async () => {
    const opened = await open({ ...ATTRIBUTES, src: `/throttled/2000000${SCENE}` });
    await opened.page.evaluate(() => window.loss.destroyAtEvent('progress'));
    await expectRecovered(opened, 'parse');
    await opened.page.close();
  }, 300_000);

  it('during upload (the splat buffers being made)', async () => {
    const opened = await open();
    await opened.page.evaluate(() => window.loss.destroyAtBuffer('SplatBuffers.records'));
    await expectRecovered(opened, 'upload');
    await opened.page.close();
  }, 300_000);

  it('during the environment build (its first submit): the environment comes back with the scene', async () => {
    const opened = await open();
    await opened.page.evaluate(() => window.loss.destroyAfterSubmitFollowing('load'));
    await expectRecovered(opened, 'environment build');
    await opened.page.close();
  }, 300_000);

  it('mid-frame, with a camera motion running: the camera goes on from where it was', async () => {
    const opened = await open();
    await settle(opened);
    const r = await opened.page.evaluate(async () => {
      const v = window.loss.viewer;
      const frame = () => new Promise((resolve) => requestAnimationFrame(resolve));
      v.setAttribute('camera-orbit', '90deg 60deg 120%'); // a smooth approach (interpolation-decay)
      await frame();
      await frame();
      const moving = v.getCameraOrbit().theta;
      window.loss.destroyAfterNextSubmit(); // the next frame's submit
      const back = window.loss.nextLoad();
      await back;
      const afterLoss = v.getCameraOrbit().theta;
      return { moving, afterLoss };
    });
    // Not framed afresh (theta 0): the reload kept the camera on its way to 90°.
    expect(r.afterLoss).toBeGreaterThanOrEqual(r.moving);
    expect(r.afterLoss).toBeGreaterThan(0);
    await opened.page.evaluate(() => {
      window.loss.viewer.removeAttribute('camera-orbit');
      window.loss.viewer.jumpCameraToGoal();
    });
    await expectRecovered(opened, 'mid-frame');
    await opened.page.close();
  }, 300_000);

  it('during toBlob(): the image is of the recovered view', async () => {
    const opened = await open();
    await settle(opened);
    const png = await opened.page.evaluate(async () => {
      const blob = window.loss.viewer.toBlob();
      window.loss.destroyNow();
      return [...new Uint8Array(await (await blob).arrayBuffer())];
    });
    expect(meanDiff(decodePng(new Uint8Array(png)).data, baseline.blob)).toBeLessThan(1);
    await expectRecovered(opened, 'toBlob');
    await opened.page.close();
  }, 300_000);

  it('during a pick (positionAndNormalFromPoint reads the G-buffer back): the same point, from the new device', async () => {
    const opened = await open();
    await settle(opened);
    const pick = await opened.page.evaluate(
      async ([x, y]) => {
        const hit = window.loss.viewer.positionAndNormalFromPoint(x, y);
        window.loss.destroyNow();
        return (await hit)?.position ?? null;
      },
      [WIDTH / 2, HEIGHT / 2],
    );
    expect(baseline.pick).not.toBeNull();
    expect(pick).not.toBeNull();
    for (const k of ['x', 'y', 'z'] as const) expect(pick![k]).toBeCloseTo(baseline.pick![k], 3);
    await expectRecovered(opened, 'pick');
    await opened.page.close();
  }, 300_000);

  it('twice in a row: one fatal device-lost with its message; reload() tries again and comes back', async () => {
    const opened = await open();
    await settle(opened);
    const r = await opened.page.evaluate(async () => {
      // The second device is destroyed at its first submit: during the recovery's environment build.
      window.loss.destroyDeviceWhenOpened(2);
      const twoErrors = new Promise<void>((resolve) => {
        const v = window.loss.viewer;
        const seen = () => window.loss.state().errors.length >= 2 && (v.removeEventListener('error', seen), resolve());
        v.addEventListener('error', seen);
      });
      window.loss.destroyNow();
      await twoErrors;
      const failed = await window.loss.viewer.ready.then(
        () => null,
        (e: { code?: string }) => e.code ?? 'untyped',
      );
      return { failed, state: window.loss.state() };
    });
    expect(r.failed).toBe('device-lost');
    expect(r.state.errors.map((e) => [e.type, e.code])).toEqual([
      ['webglcontextlost', 'device-lost'],
      ['webglcontextlost', 'device-lost'],
    ]);
    expect(r.state.message).toMatch(/stopped/);
    expect(r.state.poster).toBe(true);
    expect(r.state.devices).toBe(2);
    // The page's "try again".
    const retried = await opened.page.evaluate(async () => {
      await window.loss.viewer.reload();
      return window.loss.state();
    });
    expect(retried.devices).toBe(3);
    expect(retried.message).toBeNull();
    await settle(opened);
    const s = await state(opened);
    expect(s.memory.bytes).toBe(baseline.bytes);
    expect(s.oldReached).toEqual([]);
    expect(meanDiff(await screenshot(opened), baseline.pixels)).toBeLessThan(1);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);
});
