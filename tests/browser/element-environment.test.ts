// The environment's life in <relight-viewer> (issue 17, defects 1 and 2), in headless Chromium on SwiftShader:
// - the background, the environment and the scene can change in any order, each ending on the same pixels as a page
//   set up that way at once (the sky of the last environment behind the object), with no error on the way: choosing
//   the sky after the scene is lit used to fail with render-unsupported and leave the stage blank;
// - an environment that cannot be loaded (404, not an HDR) keeps the product on screen, under the previous
//   environment or, with none, the built-in neutral one, and reports 'environment-failed', never a scene failure.
// Everything runs in mode="reference", whose maps build in about 2 s on a software rasteriser (the studio profile
// takes tens of seconds; tests/viewer/environment-life.test.ts covers its preview on Dawn).
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { decode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';

const PAGE = '/tests/browser/pages/environment-life.html';
const SCENE = '/scenes/chrome-sphere.ply';
/** Two bundled environments whose skies differ far more than any rendering noise. */
const FIRST = 'sunset';
const SECOND = 'forest';
const SOLID = '#2040c0';
const SOLID_RGB = [0x20, 0x40, 0xc0];
const BASE: Record<string, string> = { mode: 'reference', 'camera-orbit': '0deg 75deg 105%' };

interface Shot {
  width: number;
  height: number;
  data: Uint8Array;
  channels: number;
}

let session: BrowserSession;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/chrome-sphere.ply')))
    await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

async function openPage(attributes: Record<string, string>): Promise<OpenedPage> {
  const opened = await session.open(PAGE, { viewport: { width: 240, height: 180 } });
  await opened.page.waitForFunction(() => (window as unknown as { __defined?: boolean }).__defined === true);
  await setAttributes(opened, attributes);
  return opened;
}

async function setAttributes(opened: OpenedPage, attributes: Record<string, string>): Promise<void> {
  await opened.page.evaluate((attrs) => {
    const v = document.getElementById('viewer')!;
    for (const [k, val] of Object.entries(attrs)) v.setAttribute(k, val);
  }, attributes);
}

/** Lets the element draw two animation frames with whatever is on screen now (builds still in flight). */
async function drawFrames(opened: OpenedPage): Promise<void> {
  await opened.page.evaluate(
    () => new Promise<void>((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => resolve()))),
  );
}

async function settledShot(opened: OpenedPage): Promise<Shot> {
  await opened.page.evaluate(() =>
    (document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> }).renderFrame(),
  );
  const png = decode(await opened.page.locator('#viewer').screenshot({ type: 'png' }));
  return { width: png.width, height: png.height, data: png.data as Uint8Array, channels: png.channels };
}

/** The error events' details: model-viewer's `type` with our code and message. */
type ErrorDetail = { type: string; code: string; message: string };

async function errorsOf(opened: OpenedPage): Promise<ErrorDetail[]> {
  return opened.page.evaluate(() => (window as unknown as { __errors: ErrorDetail[] }).__errors);
}

async function messageOf(opened: OpenedPage): Promise<{ hidden: boolean; text: string }> {
  return opened.page.evaluate(() => {
    const m = document.getElementById('viewer')!.shadowRoot!.querySelector('[part=message]') as HTMLElement;
    return { hidden: m.hidden === true, text: m.textContent ?? '' };
  });
}

/** Hides the element's message, which lies over the canvas in a screenshot. */
async function hideMessage(opened: OpenedPage): Promise<void> {
  await opened.page.evaluate(() => {
    (document.getElementById('viewer')!.shadowRoot!.querySelector('[part=message]') as HTMLElement).hidden = true;
  });
}

/** Mean rgb of the 8×8 pixel squares in the four corners: where the background shows around the sphere. */
function cornerColour(s: Shot): number[] {
  const sum = [0, 0, 0];
  let n = 0;
  for (const [x0, y0] of [
    [0, 0],
    [s.width - 8, 0],
    [0, s.height - 8],
    [s.width - 8, s.height - 8],
  ]) {
    for (let y = y0; y < y0 + 8; y++)
      for (let x = x0; x < x0 + 8; x++) {
        for (let k = 0; k < 3; k++) sum[k] += s.data[(y * s.width + x) * s.channels + k];
        n++;
      }
  }
  return sum.map((v) => v / n);
}

/** Mean rgb of the 16×16 square at the centre: the chrome sphere. */
function centreColour(s: Shot): number[] {
  const sum = [0, 0, 0];
  let n = 0;
  const cx = Math.floor(s.width / 2) - 8,
    cy = Math.floor(s.height / 2) - 8;
  for (let y = cy; y < cy + 16; y++)
    for (let x = cx; x < cx + 16; x++) {
      for (let k = 0; k < 3; k++) sum[k] += s.data[(y * s.width + x) * s.channels + k];
      n++;
    }
  return sum.map((v) => v / n);
}

const distance = (a: readonly number[], b: readonly number[]) => Math.max(...a.map((v, k) => Math.abs(v - b[k])));

function meanDiff(a: Shot, b: Shot): number {
  let sum = 0;
  for (let i = 0; i < a.width * a.height; i++)
    for (let k = 0; k < 3; k++) sum += Math.abs(a.data[i * a.channels + k] - b.data[i * b.channels + k]);
  return sum / (3 * a.width * a.height);
}

type Step = 'background' | 'environment' | 'load';
const STEPS: Record<Step, Record<string, string>> = {
  background: { background: 'environment' },
  environment: { 'environment-image': SECOND },
  load: { src: SCENE },
};
const ORDERS: Step[][] = [
  ['background', 'environment', 'load'],
  ['background', 'load', 'environment'],
  ['environment', 'background', 'load'],
  ['environment', 'load', 'background'],
  ['load', 'background', 'environment'],
  ['load', 'environment', 'background'],
];

describe('background, environment and load in any order', () => {
  /** The page set up at once: the second environment's sky behind the sphere, and the first's, for contrast. */
  let expected: Shot;
  let firstShot: Shot;
  let firstSky: number[];

  beforeAll(async () => {
    const direct = await openPage({ ...BASE, src: SCENE, background: 'environment', 'environment-image': SECOND });
    expected = await settledShot(direct);
    expect(await errorsOf(direct)).toEqual([]);
    await direct.page.close();
    const first = await openPage({ ...BASE, src: SCENE, background: 'environment', 'environment-image': FIRST });
    firstShot = await settledShot(first);
    firstSky = cornerColour(firstShot);
    await first.page.close();
    // The two skies, and the sky and the solid colour, are far apart: the checks below tell them apart.
    expect(distance(cornerColour(expected), firstSky)).toBeGreaterThan(20);
    expect(distance(cornerColour(expected), SOLID_RGB)).toBeGreaterThan(20);
    expect(distance(centreColour(expected), centreColour(firstShot))).toBeGreaterThan(10);
  }, 300_000);

  it('skybox-image: the background from the skybox, the lighting from environment-image; alone, it lights too', async () => {
    const opened = await openPage({ ...BASE, src: SCENE, background: SOLID, 'environment-image': FIRST });
    await settledShot(opened);
    await setAttributes(opened, { 'skybox-image': SECOND });
    await drawFrames(opened);
    const both = await settledShot(opened);
    // The corners show the second environment's sky (not the solid colour); the chrome sphere reflects the first.
    expect(distance(cornerColour(both), cornerColour(expected))).toBeLessThan(2);
    expect(distance(centreColour(both), centreColour(firstShot))).toBeLessThan(2);
    expect(distance(centreColour(both), centreColour(expected))).toBeGreaterThan(10);
    // Without environment-image, the skybox lights the scene as well: the page set up with it as the environment.
    await opened.page.evaluate(() => document.getElementById('viewer')!.removeAttribute('environment-image'));
    const alone = await settledShot(opened);
    expect(meanDiff(alone, expected)).toBeLessThan(0.5);
    // Removing the skybox gives the solid background back, lit by the default environment.
    await opened.page.evaluate(() => document.getElementById('viewer')!.removeAttribute('skybox-image'));
    expect(distance(cornerColour(await settledShot(opened)), SOLID_RGB)).toBeLessThan(2);
    expect(await errorsOf(opened)).toEqual([]);
    await opened.page.close();
  }, 300_000);

  for (const order of ORDERS) {
    it(`${order.join(' → ')}: the sky of the last environment behind the object, then the solid colour back`, async () => {
      const opened = await openPage({ ...BASE, background: SOLID, 'environment-image': FIRST });
      for (const step of order) {
        await setAttributes(opened, STEPS[step]);
        // Once the scene is lit, the later steps start while it is on screen (the case that failed).
        if (step === 'load')
          await opened.page.evaluate(
            () => (document.getElementById('viewer') as unknown as { ready: Promise<void> }).ready,
          );
        await drawFrames(opened);
      }
      const shot = await settledShot(opened);
      expect(meanDiff(shot, expected)).toBeLessThan(0.5);
      expect(distance(cornerColour(shot), cornerColour(expected))).toBeLessThan(2);
      expect(distance(cornerColour(shot), firstSky)).toBeGreaterThan(20);

      await setAttributes(opened, { background: SOLID });
      await drawFrames(opened);
      const solid = await settledShot(opened);
      expect(distance(cornerColour(solid), SOLID_RGB)).toBeLessThan(2);
      // The sphere is still drawn over it.
      expect(distance(centreColour(solid), SOLID_RGB)).toBeGreaterThan(20);
      expect(await errorsOf(opened)).toEqual([]);
      expect((await messageOf(opened)).hidden).toBe(true);
      await opened.page.close();
    }, 300_000);
  }
});

describe('an environment that cannot be loaded', () => {
  it("after the scene is lit: the product stays under the previous environment; setEnvironment rejects with the event's error", async () => {
    const opened = await openPage({ ...BASE, src: SCENE, background: 'environment', 'environment-image': FIRST });
    const before = await settledShot(opened);
    const rejections = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as {
        setEnvironment(s: string | Uint8Array): Promise<void>;
      };
      const out: { name: string; code: string; message: string }[] = [];
      for (const source of ['/hdri/does-not-exist.hdr', new TextEncoder().encode('not a radiance file')]) {
        await v.setEnvironment(source).then(
          () => out.push({ name: 'resolved', code: '', message: '' }),
          (e: { name: string; code: string; message: string }) =>
            out.push({ name: e.name, code: e.code, message: e.message }),
        );
      }
      return out;
    });
    const errors = await errorsOf(opened);
    expect(rejections.map((r) => [r.name, r.code])).toEqual([
      ['RelightError', 'environment-failed'],
      ['RelightError', 'environment-failed'],
    ]);
    // The same error as the event: code and message; the event adds model-viewer's type (a load failure).
    expect(errors).toEqual(rejections.map(({ code, message }) => ({ type: 'loadfailure', code, message })));
    expect(errors[0].message).toContain('does-not-exist.hdr');
    // Bytes are read by their content (src/ibl/environment-decode.ts): text is no environment format at all.
    expect(errors[1].message).toContain('image-unknown');
    const message = await messageOf(opened);
    expect(message.hidden).toBe(false);
    expect(message.text).not.toContain('3D file could not be loaded');
    // The first environment is still on screen, sky and reflections alike (compared without the message over it).
    await hideMessage(opened);
    const after = await settledShot(opened);
    expect(meanDiff(after, before)).toBeLessThan(0.5);
    await opened.page.close();
  }, 300_000);

  it('before any environment is on screen: the built-in neutral one lights the product', async () => {
    const opened = await openPage({ ...BASE, src: SCENE, background: SOLID, 'environment-image': '/hdri/missing.hdr' });
    await settledShot(opened);
    const errors = await errorsOf(opened);
    expect(errors.map((e) => e.code)).toEqual(['environment-failed']);
    const message = await messageOf(opened);
    expect(message.hidden).toBe(false);
    expect(message.text).not.toContain('3D file could not be loaded');
    await hideMessage(opened);
    const shot = await settledShot(opened);
    expect(distance(cornerColour(shot), SOLID_RGB)).toBeLessThan(2);
    // The sphere is lit (not the background, not black), in grey: the neutral studio has no tint.
    const centre = centreColour(shot);
    expect(distance(centre, SOLID_RGB)).toBeGreaterThan(20);
    expect(Math.max(...centre)).toBeGreaterThan(40);
    expect(Math.max(...centre) - Math.min(...centre)).toBeLessThan(12);
    // A good environment then replaces it.
    await setAttributes(opened, { 'environment-image': SECOND });
    expect(meanDiff(await settledShot(opened), shot)).toBeGreaterThan(1);
    await opened.page.close();
  }, 300_000);
});
