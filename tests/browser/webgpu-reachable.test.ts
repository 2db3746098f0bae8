// Proves WebGPU is reachable from the browser harness: headless Chromium
// (SwiftShader) loads a Vite-served page that requests a Safari-like device
// (no features, default limits), runs a compute dispatch, reads it back with
// mapAsync and returns exact values; then draws to a WebGPU canvas and the
// test checks a real screenshot of it.

import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { decodePng, pixelAt, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { formatAdapterInfo, smokeExpected } from '../gpu/webgpu-common.ts';
import type {} from './pages/webgpu-smoke.ts'; // window.webgpuSmoke typing

const PAGE = '/tests/browser/pages/webgpu-smoke.html';

describe('WebGPU in headless Chromium', () => {
  let session: BrowserSession;
  let opened: OpenedPage;

  beforeAll(async () => {
    session = await startBrowserSession();
    console.log(`[browser] Chromium ${session.browser.version()} at ${session.server.origin}`);
    opened = await session.open(PAGE);
    await opened.page.waitForFunction(() => window.webgpuSmoke !== undefined, undefined, { timeout: 30_000 });
  });

  afterAll(async () => {
    await session?.close();
  });

  it('runs a compute dispatch on a Safari-like device and reads back exact values', async () => {
    const r = await opened.page.evaluate(() => window.webgpuSmoke!.compute());
    console.log(`[browser] adapter: ${formatAdapterInfo(r.adapterInfo)}`);
    console.log(`[browser] device features: ${r.deviceFeatures.join(', ') || '(none)'}`);
    expect(r.adapterInfo.vendor.length + r.adapterInfo.architecture.length).toBeGreaterThan(0);
    expect(r.problems).toEqual([]);
    expect(r.deviceFeatures).not.toContain('float32-filterable');
    expect(r.deviceFeatures).not.toContain('subgroups');
    expect(r.maxColorAttachmentBytesPerSample).toBe(32);
    const want = smokeExpected();
    expect(r.values.u32).toEqual(want.u32);
    expect(r.values.f32).toEqual(want.f32);
    expect(opened.errors).toEqual([]);
  });

  it('presents a WebGPU canvas that shows up in a screenshot', async () => {
    const r = await opened.page.evaluate(() => window.webgpuSmoke!.drawCanvas());
    expect(r.width).toBe(128);
    const png = await opened.page.locator('#c').screenshot({ type: 'png' });
    const img = decodePng(png);
    expect([img.width, img.height]).toEqual([128, 64]);
    const close = (got: number[], want: number[]) => got.every((v, i) => Math.abs(v - want[i]!) <= 2);
    const left = pixelAt(img, 32, 32);
    const right = pixelAt(img, 96, 32);
    expect(close(left, [255, 0, 255, 255]), `left pixel ${left}`).toBe(true);
    expect(close(right, [0, 0, 255, 255]), `right pixel ${right}`).toBe(true);
    expect(opened.errors).toEqual([]);
  });
});
