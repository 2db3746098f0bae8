// GPU faults and device limits in <relight-viewer> (issue 18 §2), in headless Chromium on SwiftShader. The page
// (tests/browser/pages/element-gpu-faults.ts) shadows the real device's `limits` (smaller, as a phone's; or larger,
// so the viewer's own checks pass and the real device rejects the work) and can raise a buffer's size past the real
// maxBufferSize: every WebGPU error here is a genuine one, met through the viewer's own upload and build paths.
// Protects: a scene over the device's buffers loads with fewer SH bands, or is refused with scene-too-large before
// anything is allocated; the page's max-splats / max-sh-degree; the budget in the load event; a validation error in
// the scene upload or an environment build ends as an error event with a code and a shopper message, the scene
// failing (poster) or the old lighting staying; an error outside every scope is told once.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { defaultMaxSplats } from '../../src/viewer/splat-budget.ts';
import type { DeviceChanges, RecordedEvent } from './pages/element-gpu-faults.ts';

const PAGE = '/tests/browser/pages/element-gpu-faults.html';
/** 2048 3DGS splats at SH degree 3: SH stream 92 B/splat (188,416 B), records 28 B/splat (57,344 B). */
const SH3 = '/tests/fixtures/formats/sh3-2k.ply';
const SH3_SPLATS = 2048;
/** A Ref-Gaussian scene (relit: it needs an environment). */
const RELIT = '/scenes/spheres.ply';

let session: BrowserSession;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/spheres.ply'))) await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

async function open(changes: DeviceChanges): Promise<OpenedPage> {
  const opened = await session.open(PAGE, { viewport: { width: 320, height: 240 } });
  await opened.page.evaluate((c) => window.gpuFaults.setup(c), changes);
  return opened;
}

interface LoadDetail {
  splats: number;
  shDegree: number;
  fileShDegree: number;
  budget: { maxSplats: number; maxShDegree: number; maxStreamBytes: number; maxSplatsSource: string };
}
interface ErrorDetail {
  type: string;
  code: string;
  message: string;
}

/** Makes a viewer and waits for its load or its error, whichever comes first. */
async function loadOrError(
  opened: OpenedPage,
  attributes: Record<string, string>,
): Promise<{ event: RecordedEvent; message: { hidden: boolean; text: string }; state: string }> {
  return opened.page.evaluate(async (attrs) => {
    const from = window.gpuFaults.events.length;
    const el = window.gpuFaults.make({ loading: 'eager', ...attrs });
    const event = await new Promise<RecordedEvent>((resolve) => {
      const poll = () => {
        const hit = window.gpuFaults.events.slice(from).find((e) => e.type === 'load' || e.type === 'error');
        if (hit) resolve(hit);
        else setTimeout(poll, 20);
      };
      poll();
    });
    // A frame's worth of time for the element to show its message and poster.
    await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
    const state = await el.renderFrame().then(
      () => 'drawn',
      (e: { code?: string }) => `failed:${e.code}`,
    );
    return { event, message: window.gpuFaults.message(el), state };
  }, attributes);
}

describe('<relight-viewer> under device limits', () => {
  it('drops SH bands until the SH stream fits a smaller storage binding, and reports the budget in load', async () => {
    const opened = await open({ limits: { maxStorageBufferBindingSize: 150_000 } });
    try {
      const { event, state } = await loadOrError(opened, { src: SH3 });
      expect(event.type).toBe('load');
      const memory = await opened.page.evaluate(() => (navigator as { deviceMemory?: number }).deviceMemory);
      const detail = event.detail as LoadDetail;
      // SH3 needs 188,416 B, SH2 98,304 B: two bands fit 150,000 B, three do not.
      expect(detail).toMatchObject({ splats: SH3_SPLATS, shDegree: 2, fileShDegree: 3 });
      expect(detail.budget).toEqual({
        maxSplats: defaultMaxSplats({ maxBufferSize: 268_435_456, maxStorageBufferBindingSize: 150_000 }, memory),
        maxShDegree: 3,
        maxStreamBytes: 150_000,
        maxSplatsSource: 'device',
      });
      expect(state).toBe('drawn');
    } finally {
      await opened.page.close();
    }
  });

  it('refuses a scene whose records cannot fit with scene-too-large, before allocating: message, no load', async () => {
    const opened = await open({ limits: { maxStorageBufferBindingSize: 50_000 } });
    try {
      const { event, message, state } = await loadOrError(opened, { src: SH3 });
      const error = event.detail as ErrorDetail;
      expect(event.type).toBe('error');
      expect(error.code).toBe('scene-too-large');
      expect(error.type).toBe('loadfailure');
      expect(error.message).toContain('records buffer of 57344 bytes');
      expect(message).toEqual({ hidden: false, text: 'This 3D view is too large for this device to show.' });
      expect(state).toBe('failed:scene-too-large');
      // Refused at the header: no WebGPU error was raised anywhere.
      expect(opened.errors.filter((e) => /WebGPU|GPU/.test(e))).toEqual([]);
    } finally {
      await opened.page.close();
    }
  });

  it("max-sh-degree drops bands; max-splats below the scene's count refuses it with scene-too-large", async () => {
    const opened = await open({});
    try {
      const lower = await loadOrError(opened, { src: SH3, 'max-sh-degree': '1' });
      expect(lower.event.type).toBe('load');
      const detail = lower.event.detail as LoadDetail;
      expect([detail.shDegree, detail.fileShDegree, detail.budget.maxShDegree]).toEqual([1, 3, 1]);
      expect(lower.state).toBe('drawn');

      const refused = await loadOrError(opened, { src: SH3, 'max-splats': '2000' });
      const error = refused.event.detail as ErrorDetail;
      expect([refused.event.type, error.code]).toEqual(['error', 'scene-too-large']);
      expect(error.message).toContain("the page's max-splats is 2000 splats");
      expect(refused.message.text).toBe('This 3D view is too large for this device to show.');

      const fits = await loadOrError(opened, { src: SH3, 'max-splats': String(SH3_SPLATS) });
      expect(fits.event.type).toBe('load');
      expect((fits.event.detail as LoadDetail).budget).toMatchObject({
        maxSplats: SH3_SPLATS,
        maxSplatsSource: 'page',
      });
    } finally {
      await opened.page.close();
    }
  });
});

describe('<relight-viewer> GPU faults', () => {
  it('a scene upload the GPU rejects (a buffer past maxBufferSize) fails with gpu-validation, shown, not blank', async () => {
    const opened = await open({ oversize: ['SplatBuffers.order'] });
    try {
      const { event, message, state } = await loadOrError(opened, { src: SH3 });
      const error = event.detail as ErrorDetail;
      expect([event.type, error.code, error.type]).toEqual(['error', 'gpu-validation', 'renderfailure']);
      expect(error.message).toMatch(/^scene upload: the GPU rejected the work/);
      expect(message).toEqual({
        hidden: false,
        text: 'Something went wrong while showing this 3D view. Reloading the page may help.',
      });
      expect(state).toBe('failed:gpu-validation');
    } finally {
      await opened.page.close();
    }
  });

  it('an environment build the GPU rejects keeps the old lighting on screen and says so', async () => {
    // The device claims 16384-texel textures; the real one has 8192, so an 8200-wide equirect passes the viewer's own
    // check and the real device rejects its texture inside the build's scopes.
    const opened = await open({ limits: { maxTextureDimension2D: 16384 } });
    try {
      const r = await opened.page.evaluate(async (src) => {
        const small = window.gpuFaults.hdrUrl(64, 32);
        const el = window.gpuFaults.make({ loading: 'eager', mode: 'reference', src, 'environment-image': small });
        await window.gpuFaults.next('environment-change', true);
        await el.renderFrame();
        const keyBefore = (
          window.gpuFaults.events.find((e) => e.type === 'environment-change')!.detail as { key: string }
        ).key;
        const failed = window.gpuFaults.next('error');
        el.setAttribute('environment-image', window.gpuFaults.hdrUrl(8200, 4));
        const error = (await failed).detail;
        await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
        const drawn = await el.renderFrame().then(
          () => true,
          () => false,
        );
        const changes = window.gpuFaults.events.filter((e) => e.type === 'environment-change').length;
        return { error, drawn, changes, keyBefore, message: window.gpuFaults.message(el) };
      }, RELIT);
      const error = r.error as ErrorDetail;
      expect(error.code).toBe('environment-failed');
      expect(error.message).toContain('gpu-validation: environment build: the GPU rejected the work');
      expect(r.drawn).toBe(true);
      expect(r.changes).toBe(1);
      expect(r.message).toEqual({
        hidden: false,
        text: "The new lighting couldn't be loaded, so the product is shown in the lighting it had.",
      });
    } finally {
      await opened.page.close();
    }
  });

  it('an error outside every scope, while a scene is drawn, is told once as a non-fatal gpu-validation', async () => {
    const opened = await open({});
    try {
      const r = await opened.page.evaluate(async (src) => {
        const el = window.gpuFaults.make({ loading: 'eager', src });
        await window.gpuFaults.next('load', true);
        await el.renderFrame();
        const device = window.gpuFaults.device!;
        const first = window.gpuFaults.next('error');
        // Two genuine validation errors with no scope open: a buffer past maxBufferSize, twice.
        for (let i = 0; i < 2; i++)
          device.createBuffer({ size: device.limits.maxBufferSize * 4, usage: GPUBufferUsage.STORAGE });
        // The errors reach the page once the device's work is flushed.
        await device.queue.onSubmittedWorkDone();
        const error = (await first).detail;
        await new Promise((resolve) => setTimeout(resolve, 200));
        const drawn = await el.renderFrame().then(
          () => true,
          () => false,
        );
        return { error, errors: window.gpuFaults.events.filter((e) => e.type === 'error').length, drawn };
      }, SH3);
      const error = r.error as ErrorDetail;
      expect([error.code, error.type]).toEqual(['gpu-validation', 'renderfailure']);
      expect(error.message).toMatch(/^drawing: the GPU rejected the work/);
      expect(r.errors).toBe(1);
      expect(r.drawn).toBe(true);
    } finally {
      await opened.page.close();
    }
  });
});

describe('<relight-viewer> render-suspect', () => {
  /** Draws `frames` lit frames of a relit scene, lets the check's read-back land, and returns the events seen. */
  async function drawnFrames(opened: OpenedPage, attributes: Record<string, string>, frames: number) {
    return opened.page.evaluate(
      async ({ src, attrs, frames }) => {
        const el = window.gpuFaults.make({ loading: 'eager', mode: 'reference', src, ...attrs });
        for (let i = 0; i < frames; i++) await el.renderFrame();
        await window.gpuFaults.device!.queue.onSubmittedWorkDone();
        await new Promise((resolve) => setTimeout(resolve, 300));
        return window.gpuFaults.events.map((e) => ({
          type: e.type,
          detail: e.type === 'render-suspect' ? e.detail : null,
        }));
      },
      { src: RELIT, attrs: attributes, frames },
    );
  }

  it('a normal frame is never reported', async () => {
    const opened = await open({});
    try {
      const events = await drawnFrames(opened, {}, 6);
      expect(events.map((e) => e.type)).toContain('load');
      expect(events.filter((e) => e.type === 'render-suspect' || e.type === 'error')).toEqual([]);
    } finally {
      await opened.page.close();
    }
  });

  // The studio profile applies exposure (the reference one shows radiance as it is); its full build takes tens of
  // seconds on SwiftShader, hence the longer limit.
  it('a frame that really comes out black (exposure 1e-5: every covered pixel rounds to 0) is reported once', async () => {
    const opened = await open({});
    try {
      const events = await drawnFrames(opened, { mode: 'studio', exposure: '0.00001' }, 6);
      const suspects = events.filter((e) => e.type === 'render-suspect');
      expect(suspects).toHaveLength(1);
      const detail = suspects[0].detail as { reason: string; covered: number; sampled: number };
      expect(detail.reason).toBe('black');
      expect(detail.sampled).toBe(64);
      // The six spheres cross the middle of the view: a good part of the 8 × 8 grid is on them.
      expect(detail.covered).toBeGreaterThanOrEqual(4);
      expect(events.filter((e) => e.type === 'error')).toEqual([]);
    } finally {
      await opened.page.close();
    }
  }, 240_000);
});
