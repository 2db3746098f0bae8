// The element's camera API beyond the attributes, in headless Chromium (SwiftShader), measured in numbers:
// zoom-, pan- and orbit-sensitivity scale the zoom (in log terms), the pan and the turn, zoom(n) is n key presses,
// updateFraming() re-frames for a new size, getMinimum/MaximumFieldOfView are the bounds a zoom really reaches,
// interact() turns and pinches the camera as a visitor's fingers would (and a visitor's own input stops it), and interaction-prompt-style wiggle turns the object
// with the hand while basic holds it still; resetInteractionPrompt() brings the prompt back.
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
interface Path {
  initialValue: number;
  keyframes: { frames: number; value: number; ease?: (t: number) => number }[];
}

/** The element's camera API, as a page sees it. */
type CameraElement = HTMLElement & {
  renderFrame(): Promise<void>;
  getCameraOrbit(): Orbit;
  getCameraTarget(): { x: number; y: number; z: number };
  getFieldOfView(): number;
  getMinimumFieldOfView(): number;
  getMaximumFieldOfView(): number;
  jumpCameraToGoal(): void;
  zoom(keyPresses: number): void;
  interact(duration: number, finger0: { x: Path; y: Path }, finger1?: { x: Path; y: Path }): void;
  resetInteractionPrompt(): void;
};

/** The demo product page (camera-controls on), set up by `attributes` (the prompt off unless asked), drawn once. */
async function productPage(
  attributes: Record<string, string>,
  viewport = { width: 480, height: 320 },
): Promise<OpenedPage> {
  const opened = await session.open('/index.html', { viewport });
  await opened.page.emulateMedia({ reducedMotion: 'no-preference' });
  await opened.page.evaluate(async (attrs) => {
    const v = document.getElementById('viewer') as unknown as CameraElement;
    for (const [k, val] of Object.entries({ 'interaction-prompt': 'none', ...attrs })) v.setAttribute(k, val);
    await v.renderFrame();
    v.jumpCameraToGoal();
  }, attributes);
  return opened;
}

describe('<relight-viewer> camera API', () => {
  it('zoom(n) is n zoom-key presses, scaled by zoom-sensitivity in log terms; none under disable-zoom or without camera-controls', async () => {
    const opened = await productPage({ mode: 'reference', 'interpolation-decay': '0' });
    const r = await opened.page.evaluate(() => {
      const v = document.getElementById('viewer') as unknown as CameraElement;
      /** The distance ratio `keyPresses` leave, under `attrs`. */
      const ratio = (keyPresses: number, attrs: Record<string, string | null>) => {
        for (const [k, val] of Object.entries(attrs)) {
          if (val === null) v.removeAttribute(k);
          else v.setAttribute(k, val);
        }
        v.jumpCameraToGoal();
        const before = v.getCameraOrbit().radius;
        v.zoom(keyPresses);
        v.jumpCameraToGoal();
        return v.getCameraOrbit().radius / before;
      };
      return {
        in2: ratio(2, {}),
        out1: ratio(-1, {}),
        sensitive: ratio(1, { 'zoom-sensitivity': '2' }),
        still: ratio(1, { 'zoom-sensitivity': '0' }),
        disabled: ratio(3, { 'zoom-sensitivity': null, 'disable-zoom': '' }),
        noControls: ratio(3, { 'disable-zoom': null, 'camera-controls': null }),
      };
    });
    console.log(`zoom(n) distance ratios: ${JSON.stringify(r)}`);
    expect(r.in2).toBeCloseTo(1.1 ** -2, 12);
    expect(r.out1).toBeCloseTo(1.1, 12);
    expect(r.sensitive).toBeCloseTo(1.1 ** -2, 12);
    expect(r.still).toBe(1);
    expect(r.disabled).toBe(1);
    expect(r.noControls).toBe(1);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('pan-sensitivity scales the target move of a two-finger drag; 0 holds it', async () => {
    const opened = await productPage({ mode: 'reference' });
    const moved = (sensitivity: string) =>
      opened.page.evaluate((sensitivity) => {
        const v = document.getElementById('viewer') as unknown as CameraElement;
        v.setAttribute('pan-sensitivity', sensitivity);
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
        for (let d = 0; d <= 40; d += 10) {
          ev('pointermove', 1, 150 + d / 2, 150 + d);
          ev('pointermove', 2, 250 + d / 2, 150 + d);
        }
        ev('pointerup', 1, 170, 190);
        ev('pointerup', 2, 270, 190);
        const t1 = v.getCameraTarget();
        return Math.hypot(t1.x - t0.x, t1.y - t0.y, t1.z - t0.z);
      }, sensitivity);
    const one = await moved('1');
    const three = await moved('3');
    const none = await moved('0');
    console.log(
      `two-finger drag (20, 40) px: the target moves ${one} m at pan-sensitivity 1, ${three} m at 3, ${none} at 0`,
    );
    expect(one).toBeGreaterThan(1e-3);
    expect(three / one).toBeCloseTo(3, 9);
    expect(none).toBe(0);
    await opened.page.close();
  }, 300_000);

  it('orbit-sensitivity scales the turn of a drag and of an arrow key', async () => {
    const opened = await productPage({ mode: 'reference', 'interpolation-decay': '0' });
    const r = await opened.page.evaluate(() => {
      const v = document.getElementById('viewer') as unknown as CameraElement;
      const canvas = v.shadowRoot!.querySelector('canvas')!;
      const rect = canvas.getBoundingClientRect();
      const ev = (type: string, x: number) =>
        canvas.dispatchEvent(
          new PointerEvent(type, {
            pointerId: 1,
            pointerType: 'touch',
            clientX: rect.left + x,
            clientY: rect.top + 100,
            bubbles: true,
          }),
        );
      /** Δθ of a 60 px drag to the left and of one ArrowLeft, at `sensitivity`. */
      const turns = (sensitivity: string) => {
        v.setAttribute('orbit-sensitivity', sensitivity);
        const t0 = v.getCameraOrbit().theta;
        ev('pointerdown', 200);
        for (let x = 190; x >= 140; x -= 10) ev('pointermove', x);
        ev('pointerup', 140);
        const t1 = v.getCameraOrbit().theta;
        canvas.dispatchEvent(new KeyboardEvent('keydown', { key: 'ArrowLeft', bubbles: true }));
        v.jumpCameraToGoal();
        return { drag: t1 - t0, key: v.getCameraOrbit().theta - t1 };
      };
      return { one: turns('1'), half: turns('0.5'), height: canvas.clientHeight };
    });
    console.log(`orbit-sensitivity: ${JSON.stringify(r)}`);
    // A drag turns π per view height (src/ui/orbit-controls.ts); a key 10°.
    expect(r.one.drag).toBeCloseTo((60 * Math.PI) / r.height, 9);
    expect(r.one.key).toBeCloseTo((10 * Math.PI) / 180, 9);
    expect(r.half.drag).toBeCloseTo(r.one.drag / 2, 9);
    expect(r.half.key).toBeCloseTo(r.one.key / 2, 9);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('updateFraming() re-frames for a new size after the visitor moved the camera (a resize alone keeps their view)', async () => {
    const opened = await productPage({ mode: 'reference', 'interpolation-decay': '0' });
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as CameraElement & { updateFraming(): void };
      const size = async (w: number, h: number) => {
        v.style.width = `${w}px`;
        v.style.height = `${h}px`;
        await v.renderFrame();
        return v.getCameraOrbit().radius;
      };
      const landscape = await size(300, 200);
      v.zoom(3);
      v.jumpCameraToGoal();
      const zoomed = v.getCameraOrbit().radius;
      const resized = await size(100, 200);
      v.updateFraming();
      return { landscape, zoomed, resized, framed: v.getCameraOrbit().radius };
    });
    console.log(`updateFraming: ${JSON.stringify(r)}`);
    // 105 % of the distance that fits the bounding sphere: the vertical 30° at 3:2, the horizontal angle at 1:2.
    const half = (15 * Math.PI) / 180;
    const portraitOverLandscape = Math.sin(half) / Math.sin(Math.atan(Math.tan(half) * 0.5));
    expect(r.zoomed / r.landscape).toBeCloseTo(1.1 ** -3, 9);
    expect(r.resized).toBe(r.zoomed);
    expect(r.framed / r.landscape).toBeCloseTo(portraitOverLandscape, 6);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('getMinimum/MaximumFieldOfView are the field of view a zoom bottoms out at and widens back to', async () => {
    const opened = await productPage({ mode: 'reference', 'interpolation-decay': '0' });
    const r = await opened.page.evaluate(() => {
      const v = document.getElementById('viewer') as unknown as CameraElement;
      const bounds = () => ({ min: v.getMinimumFieldOfView(), max: v.getMaximumFieldOfView() });
      const defaults = bounds();
      // Far past the nearest distance, the field of view narrows to its minimum; far out it widens back.
      v.zoom(80);
      v.jumpCameraToGoal();
      const zoomedIn = v.getFieldOfView();
      v.zoom(-160);
      v.jumpCameraToGoal();
      const zoomedOut = v.getFieldOfView();
      v.setAttribute('field-of-view', '40deg');
      v.setAttribute('min-field-of-view', '10deg');
      const set = bounds();
      v.zoom(120);
      v.jumpCameraToGoal();
      const zoomedInSet = v.getFieldOfView();
      v.setAttribute('max-field-of-view', '35deg');
      const capped = bounds();
      return { defaults, zoomedIn, zoomedOut, set, zoomedInSet, capped };
    });
    console.log(`field-of-view bounds: ${JSON.stringify(r)}`);
    expect(r.defaults).toEqual({ min: 25, max: 30 });
    expect(r.zoomedIn).toBeCloseTo(r.defaults.min, 9);
    expect(r.zoomedOut).toBeCloseTo(r.defaults.max, 9);
    expect(r.set.min).toBeCloseTo(10, 9);
    expect(r.set.max).toBeCloseTo(40, 9);
    expect(r.zoomedInSet).toBeCloseTo(10, 9);
    expect(r.capped.max).toBeCloseTo(35, 9);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('interact(): one finger turns the orbit by its path as a drag would, two pinch; a visitor stops it; bad paths throw', async () => {
    const opened = await productPage({ mode: 'reference' });
    const r = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as CameraElement;
      const canvas = v.shadowRoot!.querySelector('canvas')!;
      const still = (value: number): Path => ({ initialValue: value, keyframes: [{ frames: 1, value }] });
      const move = (from: number, to: number): Path => ({ initialValue: from, keyframes: [{ frames: 1, value: to }] });
      const stopped = () =>
        new Promise<string>((resolve) =>
          v.addEventListener('interact-stopped', (e) => resolve((e as CustomEvent<{ source: string }>).detail.source), {
            once: true,
          }),
        );
      // One finger from 30 % to 70 % of the width at mid-height.
      const orbit0 = v.getCameraOrbit();
      let end = stopped();
      v.interact(600, { x: move(0.3, 0.7), y: still(0.5) });
      const dots = v.shadowRoot!.querySelectorAll('.finger').length;
      const oneSource = await end;
      v.jumpCameraToGoal();
      const orbit1 = v.getCameraOrbit();
      // Two fingers 20 % apart spreading to 40 %: the distance halves.
      end = stopped();
      v.interact(600, { x: move(0.4, 0.3), y: still(0.5) }, { x: move(0.6, 0.7), y: still(0.5) });
      const twoSource = await end;
      v.jumpCameraToGoal();
      const orbit2 = v.getCameraOrbit();
      // A long one, stopped by a visitor's pointer.
      end = stopped();
      v.interact(60_000, { x: move(0.5, 0.9), y: still(0.5) });
      await new Promise((res) => requestAnimationFrame(res));
      canvas.dispatchEvent(
        new PointerEvent('pointerdown', { pointerId: 1, pointerType: 'mouse', button: 0, bubbles: true }),
      );
      canvas.dispatchEvent(
        new PointerEvent('pointerup', { pointerId: 1, pointerType: 'mouse', button: 0, bubbles: true }),
      );
      const cancelSource = await end;
      const dotsAfter = v.shadowRoot!.querySelectorAll('.finger').length;
      let code = '';
      try {
        v.interact(-5, { x: still(0.5), y: still(0.5) });
      } catch (e) {
        code = (e as { code: string }).code;
      }
      return {
        orbit0,
        orbit1,
        orbit2,
        dots,
        oneSource,
        twoSource,
        cancelSource,
        dotsAfter,
        code,
        width: canvas.clientWidth,
        height: canvas.clientHeight,
      };
    });
    // A drag turns θ by −dx·π/height (src/ui/orbit-controls.ts), orbit-sensitivity 1.
    const expectedTurn = (-0.4 * r.width * Math.PI) / r.height;
    console.log(
      `interact: θ ${r.orbit0.theta.toFixed(4)} → ${r.orbit1.theta.toFixed(4)} (want Δ ${expectedTurn.toFixed(4)}), pinch radius ×${(r.orbit2.radius / r.orbit1.radius).toFixed(6)}`,
    );
    expect(r.dots).toBe(1);
    expect(r.oneSource).toBe('automatic');
    expect(r.orbit1.theta - r.orbit0.theta).toBeCloseTo(expectedTurn, 9);
    expect(r.orbit1.phi).toBeCloseTo(r.orbit0.phi, 12);
    expect(r.twoSource).toBe('automatic');
    expect(r.orbit2.radius / r.orbit1.radius).toBeCloseTo(0.5, 9);
    expect(r.cancelSource).toBe('user-interaction');
    expect(r.dotsAfter).toBe(0);
    expect(r.code).toBe('bad-option');
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);

  it('interaction-prompt-style: wiggle sways the hand and turns the object within ±π/16 (not off screen, not under reduced motion); basic holds both still; reset brings it back', async () => {
    const opened = await productPage({
      mode: 'reference',
      'interaction-prompt': 'auto',
      'interaction-prompt-threshold': '0',
    });
    /** θ and the hand's transform over `ms` once the prompt shows. */
    const watch = (style: string, ms: number) =>
      opened.page.evaluate(
        async ({ style, ms }) => {
          const v = document.getElementById('viewer') as unknown as CameraElement;
          const slot = v.shadowRoot!.querySelector('slot[name="interaction-prompt"]') as HTMLSlotElement;
          const hand = slot.querySelector('svg')!;
          v.setAttribute('interaction-prompt-style', style);
          v.resetInteractionPrompt();
          const deadline = performance.now() + 20_000;
          while (slot.hidden && performance.now() < deadline) await new Promise((res) => setTimeout(res, 20));
          const shown = !slot.hidden;
          const theta0 = v.getCameraOrbit().theta;
          const thetas: number[] = [];
          const transforms = new Set<string>();
          const until = performance.now() + ms;
          while (performance.now() < until) {
            await new Promise((res) => requestAnimationFrame(res));
            thetas.push(v.getCameraOrbit().theta - theta0);
            transforms.add(hand.style.transform);
          }
          return { shown, thetas, transforms: [...transforms] };
        },
        { style, ms },
      );
    // One sway takes 20/38 of the 5 s cycle: 4 s sees it whole, even at a SwiftShader frame a second.
    const wiggle = await watch('wiggle', 4000);
    const basic = await watch('basic', 1500);
    // Off screen, the wiggle waits: nothing turns.
    const offScreen = await opened.page.evaluate(async () => {
      document.body.style.minHeight = '20000px';
      window.scrollTo(0, 19000);
      await new Promise((res) => setTimeout(res, 500)); // the IntersectionObserver reports
      const v = document.getElementById('viewer') as unknown as CameraElement;
      v.setAttribute('interaction-prompt-style', 'wiggle');
      v.resetInteractionPrompt();
      const theta = v.getCameraOrbit().theta;
      await new Promise((res) => setTimeout(res, 1500));
      const drift = v.getCameraOrbit().theta - theta;
      window.scrollTo(0, 0);
      document.body.style.minHeight = '';
      await new Promise((res) => setTimeout(res, 500));
      return drift;
    });
    // Under prefers-reduced-motion neither the hand nor the object moves.
    await opened.page.emulateMedia({ reducedMotion: 'reduce' });
    const reduced = await watch('wiggle', 1500);
    await opened.page.emulateMedia({ reducedMotion: 'no-preference' });
    // A visitor's pointer ends the wiggle where it stands.
    const after = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as CameraElement;
      v.setAttribute('interaction-prompt-style', 'wiggle');
      v.resetInteractionPrompt();
      const slot = v.shadowRoot!.querySelector('slot[name="interaction-prompt"]') as HTMLSlotElement;
      while (slot.hidden) await new Promise((res) => setTimeout(res, 20));
      await new Promise((res) => setTimeout(res, 400));
      const canvas = v.shadowRoot!.querySelector('canvas')!;
      canvas.dispatchEvent(
        new PointerEvent('pointerdown', { pointerId: 1, pointerType: 'mouse', button: 0, bubbles: true }),
      );
      canvas.dispatchEvent(
        new PointerEvent('pointerup', { pointerId: 1, pointerType: 'mouse', button: 0, bubbles: true }),
      );
      const theta = v.getCameraOrbit().theta;
      await new Promise((res) => setTimeout(res, 800));
      return { hidden: slot.hidden, drift: v.getCameraOrbit().theta - theta };
    });
    const swing = (t: number[]) => [Math.min(...t), Math.max(...t)];
    console.log(
      `prompt: wiggle θ swing ${swing(wiggle.thetas).map((x) => x.toFixed(4))} rad over ${wiggle.thetas.length} frames, ${wiggle.transforms.length} hand places; basic ${swing(basic.thetas)}`,
    );
    expect(wiggle.shown).toBe(true);
    const [lo, hi] = swing(wiggle.thetas);
    expect(hi).toBeGreaterThan(0.05);
    expect(lo).toBeLessThan(-0.05);
    expect(hi).toBeLessThanOrEqual(Math.PI / 16 + 1e-9);
    expect(lo).toBeGreaterThanOrEqual(-Math.PI / 16 - 1e-9);
    expect(wiggle.transforms.length).toBeGreaterThan(2);
    expect(basic.shown).toBe(true);
    expect(swing(basic.thetas)).toEqual([0, 0]);
    expect(basic.transforms).toEqual(['']);
    expect(offScreen).toBe(0);
    expect(reduced.shown).toBe(true);
    expect(swing(reduced.thetas)).toEqual([0, 0]);
    expect(reduced.transforms).toEqual(['']);
    expect(after.hidden).toBe(true);
    expect(after.drift).toBe(0);
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);
});
