// The element's script API in headless Chromium (WebGPU on SwiftShader): a property for every attribute of both
// tables (src/ui/element-properties.ts), reflected both ways and told like the attribute when invalid; the
// progress, load and error payloads in model-viewer's shape; toBlob({ mimeType, qualityArgument, idealAspect }) and
// toDataURL. The page is tests/browser/pages/element-api.ts.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { decode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import type {} from './pages/element-api.ts'; // window.elementApi typing

const PAGE = '/tests/browser/pages/element-api.html';

let session: BrowserSession;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/spheres.ply'))) await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

async function open(): Promise<OpenedPage> {
  const opened = await session.open(PAGE, { viewport: { width: 320, height: 240 } });
  await opened.page.evaluate(() => window.elementApi.defined);
  return opened;
}

describe('<relight-viewer> properties', () => {
  it('every attribute of both tables has a property of its kind, reflected both ways', async () => {
    const opened = await open();
    const r = await opened.page.evaluate(() => {
      const { properties, defaults } = window.elementApi;
      const el = document.createElement('relight-viewer') as unknown as HTMLElement & Record<string, unknown>;
      const failures: string[] = [];
      const check = (what: string, got: unknown, want: unknown) => {
        if (!Object.is(got, want)) failures.push(`${what}: got ${JSON.stringify(got)}, want ${JSON.stringify(want)}`);
      };
      const seen: string[] = [];
      for (const p of properties) {
        const { attribute: a, property: name } = p;
        seen.push(`${a}:${name}:${p.kind}`);
        if (!(name in Object.getPrototypeOf(el)) || Object.hasOwn(el, name))
          failures.push(`${name} is not an accessor`);
        const initial = p.option !== undefined ? defaults[p.option] : undefined;
        if (p.kind === 'boolean') {
          check(`${name} without ${a}`, el[name], false);
          el[name] = true;
          check(`${a} after ${name} = true`, el.getAttribute(a), '');
          el[name] = false;
          check(`${a} after ${name} = false`, el.hasAttribute(a), false);
          el.setAttribute(a, '');
          check(`${name} after setting ${a}`, el[name], true);
          el.removeAttribute(a);
          check(`${name} after removing ${a}`, el[name], false);
        } else if (p.kind === 'number') {
          const start = typeof initial === 'number' ? initial : 0;
          check(`${name} without ${a}`, el[name], p.option !== undefined ? start : null);
          // A value in range for any option: the default nudged, first up, then down.
          const up = start + 0.5;
          el[name] = up;
          check(`${a} after ${name} = ${up}`, el.getAttribute(a), String(up));
          check(`${name} after ${name} = ${up}`, el[name], up);
          const down = start / 2;
          el.setAttribute(a, String(down));
          check(`${name} after ${a}="${down}"`, el[name], down);
          el.removeAttribute(a);
          check(`${name} after removing ${a}`, el[name], p.option !== undefined ? start : null);
        } else {
          const absent = typeof initial === 'string' ? initial : null;
          check(`${name} without ${a}`, el[name], absent);
          el[name] = 'first text';
          check(`${a} after ${name} = 'first text'`, el.getAttribute(a), 'first text');
          el.setAttribute(a, 'second text');
          check(`${name} after ${a}="second text"`, el[name], 'second text');
          el[name] = null;
          check(`${a} after ${name} = null`, el.hasAttribute(a), false);
          check(`${name} after ${name} = null`, el[name], absent);
        }
      }
      return { failures, seen, early: document.getElementById('early')!.getAttribute('exposure') };
    });
    expect(r.failures).toEqual([]);
    // model-viewer's names for the attributes both have.
    for (const named of [
      'environment-image:environmentImage:string',
      'exposure:exposure:number',
      'tone-mapping:toneMapping:string',
      'camera-orbit:cameraOrbit:string',
      'camera-target:cameraTarget:string',
      'field-of-view:fieldOfView:string',
      'min-camera-orbit:minCameraOrbit:string',
      'max-camera-orbit:maxCameraOrbit:string',
      'auto-rotate:autoRotate:boolean',
      'camera-controls:cameraControls:boolean',
      'src:src:string',
      'poster:poster:string',
      'alt:alt:string',
      'loading:loading:string',
    ]) {
      expect(r.seen).toContain(named);
    }
    // Set on the page before the element was defined: the upgrade moved it onto the attribute.
    expect(r.early).toBe('2.5');
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('an invalid value through a property is told and ignored, as the same attribute value', async () => {
    const opened = await open();
    const r = await opened.page.evaluate(() => {
      const el = document.createElement('relight-viewer') as unknown as HTMLElement & {
        exposure: number;
        toneMapping: string | null;
      };
      const events: { type: string; code: string }[] = [];
      el.addEventListener('error', (e) =>
        events.push((e as unknown as CustomEvent<{ type: string; code: string }>).detail),
      );
      el.exposure = 1.5;
      el.exposure = -1; // exposure takes 0 and up
      const afterProperty = { exposure: el.exposure, attribute: el.getAttribute('exposure'), events: events.length };
      el.setAttribute('exposure', '1.5');
      el.setAttribute('exposure', '-1');
      const afterAttribute = { exposure: el.exposure, attribute: el.getAttribute('exposure'), events: events.length };
      el.toneMapping = 'sepia';
      return { afterProperty, afterAttribute, events };
    });
    expect(r.afterProperty).toEqual({ exposure: 1.5, attribute: '-1', events: 1 });
    expect(r.afterAttribute).toEqual({ exposure: 1.5, attribute: '-1', events: 2 });
    expect(r.events).toEqual([
      { type: 'invalidsetting', code: 'bad-attribute', message: expect.stringContaining('exposure') },
      { type: 'invalidsetting', code: 'bad-attribute', message: expect.stringContaining('exposure') },
      { type: 'invalidsetting', code: 'bad-attribute', message: expect.stringContaining('tone-mapping') },
    ]);
    await opened.page.close();
  }, 300_000);
});

describe('<relight-viewer> events and snapshots', () => {
  it('progress rises to 1, load carries the url, a missing file is a loadfailure in plain words', async () => {
    const opened = await open();
    const r = await opened.page.evaluate(async () => {
      const el = document.createElement('relight-viewer');
      const progress: number[] = [];
      el.addEventListener('progress', (e) => progress.push(e.detail.totalProgress));
      const loaded = new Promise<{ url: string; splats: number }>((resolve) =>
        el.addEventListener('load', (e) => resolve(e.detail), { once: true }),
      );
      el.setAttribute('mode', 'reference');
      el.setAttribute('loading', 'eager');
      el.setAttribute('src', '/scenes/spheres.ply');
      document.body.append(el);
      const load = await loaded;
      const first = [...progress];
      progress.length = 0;
      const failed = new Promise<{ type: string; code: string }>((resolve) =>
        el.addEventListener('error', (e) => resolve(e.detail), { once: true }),
      );
      el.src = '/scenes/does-not-exist.ply';
      const error = await failed;
      const message = el.shadowRoot!.querySelector('.message') as HTMLElement;
      return { load, first, second: [...progress], error, message: message.hidden ? null : message.textContent };
    });
    expect(r.load.url).toBe(`${session.server.origin}/scenes/spheres.ply`);
    expect(r.load.splats).toBeGreaterThan(0);
    for (const run of [r.first, r.second]) {
      expect(run.length).toBeGreaterThan(0);
      for (let i = 1; i < run.length; i++) expect(run[i]).toBeGreaterThanOrEqual(run[i - 1]);
      expect(run[0]).toBeGreaterThanOrEqual(0);
      expect(run.at(-1)).toBe(1);
    }
    expect(r.first.some((p) => p > 0 && p < 1)).toBe(true); // the bytes moved it before the end
    expect(r.error).toMatchObject({ type: 'loadfailure', code: 'fetch-failed' });
    expect(r.message).toBeTruthy();
    expect(r.message).not.toMatch(/fetch|failed|\(|-/);
    expect(opened.errors.filter((e) => !e.includes('404'))).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('toBlob crops to the scene aspect with idealAspect; toDataURL is a PNG of the same pixels as toBlob', async () => {
    const opened = await open();
    const r = await opened.page.evaluate(async () => {
      const el = document.createElement('relight-viewer');
      el.setAttribute('mode', 'reference');
      el.setAttribute('loading', 'eager');
      el.setAttribute('background', '#336699');
      el.setAttribute('src', '/scenes/spheres.ply');
      const loaded = new Promise<{ upAxis: string }>((resolve) =>
        el.addEventListener('load', (e) => resolve(e.detail), { once: true }),
      );
      document.body.append(el);
      const { upAxis } = await loaded;
      await el.ready;
      const bytes = async (b: Blob) => [...new Uint8Array(await b.arrayBuffer())];
      const whole = await el.toBlob();
      const cropped = await el.toBlob({ idealAspect: true });
      const jpeg = await el.toBlob({ mimeType: 'image/jpeg', qualityArgument: 0.8 });
      const positional = await el.toBlob('image/webp', 0.5);
      const url = el.toDataURL();
      const canvas = el.shadowRoot!.querySelector('canvas')!;
      // The scene's bounds, read from the element's viewer (private) to re-derive the crop here.
      const bounds = (el as unknown as { viewer: { scene: { bounds: { min: number[]; max: number[] } } } }).viewer.scene
        .bounds;
      return {
        upAxis,
        bounds: { min: [...bounds.min], max: [...bounds.max] },
        canvas: [canvas.width, canvas.height],
        whole: await bytes(whole),
        cropped: await bytes(cropped),
        types: [whole.type, cropped.type, jpeg.type, positional.type],
        url,
      };
    });
    const png = (b: number[]) => decode(new Uint8Array(b));
    const whole = png(r.whole);
    const cropped = png(r.cropped);
    expect([whole.width, whole.height]).toEqual(r.canvas);
    expect(r.types).toEqual(['image/png', 'image/png', 'image/jpeg', 'image/webp']);
    // idealAspect: the widest horizontal extent over the vertical one, fitted inside the frame, centred.
    const vertical = r.upAxis === 'z' ? 2 : 1;
    const size = [0, 1, 2].map((a) => r.bounds.max[a] - r.bounds.min[a]);
    const aspect = Math.max(...size.filter((_, a) => a !== vertical)) / size[vertical];
    const [w, h] = r.canvas;
    const expected = aspect > w / h ? [w, Math.round(w / aspect)] : [Math.round(h * aspect), h];
    expect([cropped.width, cropped.height]).toEqual(expected);
    expect(expected).not.toEqual(r.canvas); // the spheres' aspect is not the 4:3 frame's
    // The cropped image is the centre of the whole one.
    const x0 = Math.floor((w - cropped.width) / 2);
    const y0 = Math.floor((h - cropped.height) / 2);
    let maxDiff = 0;
    for (let y = 0; y < cropped.height; y += 7) {
      for (let x = 0; x < cropped.width; x += 7) {
        for (let c = 0; c < 3; c++) {
          const a = cropped.data[(y * cropped.width + x) * cropped.channels + c];
          const b = whole.data[((y + y0) * w + x + x0) * whole.channels + c];
          maxDiff = Math.max(maxDiff, Math.abs(a - b));
        }
      }
    }
    expect(maxDiff).toBeLessThanOrEqual(1);
    expect(r.url.startsWith('data:image/png;base64,')).toBe(true);
    const fromUrl = decode(new Uint8Array(Buffer.from(r.url.slice('data:image/png;base64,'.length), 'base64')));
    expect([fromUrl.width, fromUrl.height]).toEqual(r.canvas);
    expect(Buffer.from(fromUrl.data as Uint8Array).equals(Buffer.from(whole.data as Uint8Array))).toBe(true);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);
});
