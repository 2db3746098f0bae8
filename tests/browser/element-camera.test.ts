// The element's camera in headless Chromium (SwiftShader): camera changes approach their goal over several frames
// (interpolation-decay), jumpCameraToGoal ends the approach, disable-zoom leaves the wheel to the page, disable-pan
// stops the two-finger pan, touch-action reaches the host's CSS, and the accessibility tree shows a controllable view
// (not an image), named once, whose live region names the view after a key press.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';

let session: BrowserSession;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/product.ply'))) await generateScenes(join(REPO_ROOT, 'public/scenes'));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

interface Orbit {
  theta: number;
  phi: number;
  radius: number;
}

/** The element's camera API, as a page sees it. */
type CameraElement = HTMLElement & {
  renderFrame(): Promise<void>;
  getCameraOrbit(): Orbit;
  getCameraTarget(): { x: number; y: number; z: number };
  getFieldOfView(): number;
  jumpCameraToGoal(): void;
};

/** The demo product page (camera-controls on), the viewer set up by `attributes` and drawn once. */
async function productPage(
  attributes: Record<string, string>,
  viewport = { width: 480, height: 320 },
): Promise<OpenedPage> {
  const opened = await session.open('/index.html', { viewport });
  await opened.page.evaluate(async (attrs) => {
    const v = document.getElementById('viewer') as unknown as CameraElement;
    // The interaction prompt's wiggle would turn the camera these tests measure (the prompt test asks for it).
    for (const [k, val] of Object.entries({ 'interaction-prompt': 'none', ...attrs })) v.setAttribute(k, val);
    await v.renderFrame();
    v.jumpCameraToGoal();
  }, attributes);
  return opened;
}

describe('<relight-viewer> camera', () => {
  it('a camera-orbit change moves over several frames, then reaches its goal; jumpCameraToGoal ends it at once', async () => {
    const opened = await productPage({ mode: 'reference', 'camera-orbit': '0deg 75deg 105%' });
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as CameraElement;
      const thetas: number[] = [];
      const sources = new Set<string>();
      const record = (e: Event) => {
        thetas.push(v.getCameraOrbit().theta);
        sources.add((e as CustomEvent<{ source: string }>).detail.source);
      };
      v.addEventListener('camera-change', record);
      v.setAttribute('interpolation-decay', '200');
      v.setAttribute('camera-orbit', '60deg 75deg 105%');
      const atOnce = v.getCameraOrbit().theta;
      const goal = (60 * Math.PI) / 180;
      const deadline = performance.now() + 120_000;
      while (performance.now() < deadline && v.getCameraOrbit().theta !== goal) {
        await new Promise((res) => setTimeout(res, 50));
      }
      const reached = v.getCameraOrbit().theta;
      v.removeEventListener('camera-change', record);
      // A second change, ended by jumpCameraToGoal before any frame.
      v.setAttribute('camera-orbit', '-30deg 60deg 105%');
      const before = v.getCameraOrbit().theta;
      v.jumpCameraToGoal();
      const jumped = v.getCameraOrbit();
      return { atOnce, thetas, reached, goal, before, jumped, sources: [...sources] };
    });
    const between = r.thetas.filter((t) => t > 1e-9 && t < r.goal - 1e-9);
    console.log(
      `camera-orbit 0° → 60° at interpolation-decay 200: ${between.length} frames on the way, θ ${between.map((t) => ((t * 180) / Math.PI).toFixed(1)).join(', ')}°`,
    );
    expect(r.atOnce).toBe(0);
    expect(between.length).toBeGreaterThanOrEqual(3);
    // Critically damped from rest: it only ever moves towards the goal.
    for (let i = 1; i < r.thetas.length; i++) expect(r.thetas[i]).toBeGreaterThanOrEqual(r.thetas[i - 1]);
    expect(r.reached).toBe(r.goal);
    expect(r.sources).toEqual(['none']);
    expect(r.before).toBe(r.goal);
    expect(r.jumped.theta).toBeCloseTo((-30 * Math.PI) / 180, 12);
    expect(r.jumped.phi).toBeCloseTo((60 * Math.PI) / 180, 12);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('the wheel zooms only while the viewer is engaged, and never under disable-zoom: the page scrolls instead', async () => {
    const opened = await productPage({ mode: 'reference' });
    const { page } = opened;
    await page.evaluate(() => {
      document.body.style.minHeight = '4000px';
      window.scrollTo(0, 0);
    });
    const box = (await page.locator('#viewer').boundingBox())!;
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    /** One wheel notch over the viewer: the page's scroll and the goal radius it leaves. */
    const wheel = async (setup: string) => {
      await page.evaluate((setup) => {
        const v = document.getElementById('viewer') as unknown as CameraElement;
        const canvas = v.shadowRoot!.querySelector('canvas')!;
        window.scrollTo(0, 0);
        if (setup === 'focused' || setup === 'disabled') canvas.focus();
        else canvas.blur();
        if (setup === 'disabled') v.setAttribute('disable-zoom', '');
        else v.removeAttribute('disable-zoom');
      }, setup);
      const radius0 = await page.evaluate(
        () => (document.getElementById('viewer') as unknown as CameraElement).getCameraOrbit().radius,
      );
      await page.mouse.wheel(0, 200);
      // Scrolling lands asynchronously (smooth scrolling, a busy machine): wait for it, for up to 5 s.
      await page.waitForFunction(() => window.scrollY > 0, undefined, { timeout: 5000 }).catch(() => undefined);
      return page.evaluate((radius0) => {
        const v = document.getElementById('viewer') as unknown as CameraElement;
        v.jumpCameraToGoal();
        return { scrolled: window.scrollY, radiusRatio: v.getCameraOrbit().radius / radius0 };
      }, radius0);
    };
    // The cancelled (zooming) case last: Chromium latches a wheel sequence to its first event's outcome.
    const unfocused = await wheel('unfocused');
    const disabled = await wheel('disabled');
    const focused = await wheel('focused');
    console.log(
      `wheel: focused ${JSON.stringify(focused)}, not focused ${JSON.stringify(unfocused)}, disable-zoom ${JSON.stringify(disabled)}`,
    );
    expect(focused.scrolled).toBe(0);
    expect(focused.radiusRatio).toBeGreaterThan(1.05);
    expect(unfocused.scrolled).toBeGreaterThan(0);
    expect(unfocused.radiusRatio).toBe(1);
    expect(disabled.scrolled).toBeGreaterThan(0);
    expect(disabled.radiusRatio).toBe(1);
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);

  it('disable-pan keeps the target under a two-finger drag; without it the target moves', async () => {
    const opened = await productPage({ mode: 'reference' });
    const pan = (disabled: boolean) =>
      opened.page.evaluate((disabled) => {
        const v = document.getElementById('viewer') as unknown as CameraElement;
        if (disabled) v.setAttribute('disable-pan', '');
        else v.removeAttribute('disable-pan');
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
        const t0 = v.getCameraTarget();
        ev('pointerdown', 1, 150, 150);
        ev('pointerdown', 2, 250, 150);
        for (let dy = 0; dy <= 40; dy += 10) {
          ev('pointermove', 1, 150, 150 + dy);
          ev('pointermove', 2, 250, 150 + dy);
        }
        ev('pointerup', 1, 150, 190);
        ev('pointerup', 2, 250, 190);
        const t1 = v.getCameraTarget();
        return Math.hypot(t1.x - t0.x, t1.y - t0.y, t1.z - t0.z);
      }, disabled);
    const moved = await pan(false);
    const held = await pan(true);
    console.log(`two-finger drag of 40 px: the target moves ${moved.toFixed(4)} m, ${held} m under disable-pan`);
    expect(moved).toBeGreaterThan(1e-3);
    expect(held).toBe(0);
    await opened.page.close();
  }, 300_000);

  it("touch-action sets the host's CSS touch-action (pan-y by default)", async () => {
    const opened = await session.open('/index.html', { viewport: { width: 320, height: 240 } });
    const actions = await opened.page.evaluate(() => {
      const v = document.getElementById('viewer')!;
      const read = () => getComputedStyle(v).touchAction;
      const out = [read()];
      for (const value of ['pan-x', 'none', 'pan-y']) {
        v.setAttribute('touch-action', value);
        out.push(read());
      }
      return out;
    });
    expect(actions).toEqual(['pan-y', 'pan-x', 'none', 'pan-y']);
    await opened.page.close();
  }, 300_000);

  it('the accessibility tree: an application named once by alt, described, whose live region names the view after ArrowLeft', async () => {
    const opened = await productPage({ mode: 'reference', 'camera-orbit': '80deg 75deg 105%' });
    const { page } = opened;
    const alt = await page.evaluate(() => document.getElementById('viewer')!.getAttribute('alt')!);
    await page.evaluate(() => document.getElementById('viewer')!.shadowRoot!.querySelector('canvas')!.focus());
    await page.keyboard.press('ArrowLeft');
    await page.waitForTimeout(200);
    const snapshot = await page.locator('#viewer').ariaSnapshot();
    const description = await page.evaluate(() => {
      const canvas = document.getElementById('viewer')!.shadowRoot!.querySelector('canvas')!;
      const id = canvas.getAttribute('aria-describedby');
      return id
        ? canvas.getRootNode() instanceof ShadowRoot &&
            (canvas.getRootNode() as ShadowRoot).getElementById(id)?.textContent
        : null;
    });
    console.log(`aria snapshot:\n${snapshot}`);
    expect(snapshot).not.toMatch(/\bimg\b/);
    expect(snapshot).toContain(`application "${alt}"`);
    expect(snapshot.split(alt).length - 1).toBe(1);
    // ArrowLeft turns the camera 10° to 90°: the object's right side.
    expect(snapshot).toContain('right side');
    expect(description).toBe('Use the arrow keys to turn the product; + and - to zoom.');
    // Without camera-controls the canvas is an image again.
    await page.evaluate(() => document.getElementById('viewer')!.removeAttribute('camera-controls'));
    expect(await page.locator('#viewer').ariaSnapshot()).toContain(`img "${alt}"`);
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);

  it('the interaction prompt shows after its threshold in the interaction-prompt slot, and hides on the first interaction', async () => {
    const opened = await productPage({
      mode: 'reference',
      'interaction-prompt': 'auto',
      'interaction-prompt-style': 'basic',
      'interaction-prompt-threshold': '200',
    });
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer')!;
      const slot = v.shadowRoot!.querySelector('slot[name="interaction-prompt"]') as HTMLSlotElement;
      const deadline = performance.now() + 20_000;
      while (slot.hidden && performance.now() < deadline) await new Promise((res) => setTimeout(res, 50));
      const shown = !slot.hidden;
      const label = slot.textContent;
      const canvas = v.shadowRoot!.querySelector('canvas')!;
      canvas.dispatchEvent(
        new PointerEvent('pointerdown', { pointerId: 1, pointerType: 'mouse', button: 0, bubbles: true }),
      );
      canvas.dispatchEvent(
        new PointerEvent('pointerup', { pointerId: 1, pointerType: 'mouse', button: 0, bubbles: true }),
      );
      const hiddenAfter = slot.hidden;
      // interaction-prompt="none" never shows it (a fresh arm after the first interaction stays hidden too).
      v.setAttribute('interaction-prompt', 'none');
      await new Promise((res) => setTimeout(res, 600));
      return { shown, label, hiddenAfter, hiddenLater: slot.hidden };
    });
    expect(r.shown).toBe(true);
    expect(r.label).toContain('Drag to turn');
    expect(r.hiddenAfter).toBe(true);
    expect(r.hiddenLater).toBe(true);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);
});
