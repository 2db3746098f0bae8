// Screenshot tests: the generated scenes rendered relit (reference mode: every debug view; studio mode: both tone
// maps, exposure, the sky; the material override) and the real 3DGS capture guitar.ply (its captured colour) into a
// WebGPU canvas in headless Chromium, compared with golden PNGs under tests/browser/goldens/ with a perceptual
// tolerance.
//
// Regenerate the goldens (after a deliberate change, and look at them before committing):
//   UPDATE_GOLDENS=1 npm test -- tests/browser/render-goldens.test.ts
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { decode, encode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import type { RenderRequest } from './pages/render-reference.ts';
import { DEBUG_VIEWS } from '../../src/render/shade-pass.ts';
import { MAX_DELTA_E, MAX_DIFFERENT, DELTA_E, compareImages } from './image-compare.ts';

const PAGE = '/tests/browser/pages/render-reference.html';
const GOLDENS = join(REPO_ROOT, 'tests/browser/goldens');
const UPDATE = process.env.UPDATE_GOLDENS === '1';

const base = { up: 'y', yawDeg: 0, background: [1, 1, 1] } as const;
const CASES: { name: string; request: RenderRequest }[] = [
  ...DEBUG_VIEWS.map((view) => ({
    name: `spheres-park-${view}`,
    request: {
      ...base,
      scene: 'spheres',
      hdr: 'park',
      view,
      camera: { eye: [0.8, 1.2, 9.5], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40 },
    } as RenderRequest,
  })),
  {
    name: 'chrome-sphere-studio-sky',
    request: {
      ...base,
      scene: 'chrome-sphere',
      hdr: 'studio',
      view: 'shaded',
      background: 'environment',
      camera: { eye: [0.6, 0.5, 3.8], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40 },
    },
  },
  {
    name: 'product-sunset-zup-yaw60',
    request: {
      ...base,
      scene: 'product',
      hdr: 'sunset',
      view: 'shaded',
      up: 'z',
      yawDeg: 60,
      camera: { eye: [2.5, -5.5, 2.2], target: [0, 0, 0.4], up: [0, 0, 1], fovyDeg: 40 },
    },
  },
  {
    name: 'spheres-park-matte-override',
    request: {
      ...base,
      scene: 'spheres',
      hdr: 'park',
      view: 'shaded',
      materialOverride: { reflectance: 0.1, roughness: 0.9 },
      camera: { eye: [0.8, 1.2, 9.5], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40 },
    },
  },
  {
    name: 'studio-spheres-park-neutral',
    request: {
      ...base,
      scene: 'spheres',
      hdr: 'park',
      mode: 'studio',
      view: 'shaded',
      camera: { eye: [0.8, 1.2, 9.5], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40 },
    },
  },
  {
    name: 'studio-product-sunset-aces-ev1',
    request: {
      ...base,
      scene: 'product',
      hdr: 'sunset',
      mode: 'studio',
      toneMap: 'aces',
      exposureEv: 1,
      view: 'shaded',
      up: 'z',
      yawDeg: 60,
      camera: { eye: [2.5, -5.5, 2.2], target: [0, 0, 0.4], up: [0, 0, 1], fovyDeg: 40 },
    },
  },
  {
    name: 'studio-chrome-sphere-studio-sky',
    request: {
      ...base,
      scene: 'chrome-sphere',
      hdr: 'studio',
      mode: 'studio',
      view: 'shaded',
      background: 'environment',
      camera: { eye: [0.6, 0.5, 3.8], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 40 },
    },
  },
  {
    name: 'guitar-3dgs-white',
    request: {
      ...base,
      scene: 'guitar',
      hdr: 'park',
      view: 'shaded',
      camera: { eye: [1.5, -2.4, 5.5], target: [0.08, -2.0, 0.2], up: [0, -1, 0], fovyDeg: 45 },
    },
  },
  {
    name: 'guitar-3dgs-park-sky',
    request: {
      ...base,
      scene: 'guitar',
      hdr: 'park',
      view: 'shaded',
      background: 'environment',
      up: '-y',
      camera: { eye: [-3.5, -2.8, 3.5], target: [0.08, -2.0, 0.2], up: [0, -1, 0], fovyDeg: 50 },
    },
  },
];

describe('reference-mode screenshots in headless Chromium (goldens)', () => {
  let session: BrowserSession;
  let opened: OpenedPage;

  beforeAll(async () => {
    session = await startBrowserSession();
    opened = await session.open(PAGE);
    await opened.page.waitForFunction(() => window.renderReference !== undefined, undefined, { timeout: 30_000 });
    mkdirSync(GOLDENS, { recursive: true });
  });
  afterAll(async () => {
    await session?.close();
  });

  it.each(CASES)(
    '$name matches its golden',
    async ({ name, request }) => {
      const r = await opened.page.evaluate((req) => window.renderReference!.render(req), request);
      expect(r.visible).toBeGreaterThan(0);
      const shot = decode(await opened.page.locator('#c').screenshot({ type: 'png' }));
      expect([shot.width, shot.height]).toEqual([128, 128]);
      const file = join(GOLDENS, `${name}.png`);
      if (UPDATE || !existsSync(file)) {
        if (!UPDATE)
          throw new Error(`no golden ${file}: run UPDATE_GOLDENS=1 npm test -- tests/browser/render-goldens.test.ts`);
        writeFileSync(
          file,
          encode({ width: shot.width, height: shot.height, data: shot.data, channels: shot.channels }),
        );
        return;
      }
      const golden = decode(readFileSync(file));
      const { different, worst } = compareImages(
        shot.data as Uint8Array,
        golden.data as Uint8Array,
        128 * 128,
        shot.channels,
        golden.channels,
      );
      console.log(
        `${name}: ${(100 * different).toFixed(2)} % of pixels over ΔE ${DELTA_E}, worst ΔE ${worst.toFixed(1)}`,
      );
      expect(different).toBeLessThanOrEqual(MAX_DIFFERENT);
      expect(worst).toBeLessThanOrEqual(MAX_DELTA_E);
      expect(opened.errors).toEqual([]);
    },
    300_000,
  );
});
