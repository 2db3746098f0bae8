// <relight-viewer>'s hotspot and poster methods and tap-to-recentre in headless Chromium (SwiftShader):
// queryHotspot against where the hotspot is placed and the projection, updateHotspot moving one, showPoster /
// dismissPoster toggling the poster layer, and a tap on the object making the point under it the camera's target
// (one off the object restoring camera-target; a drag and disable-tap leaving it).
//
// The scene is chrome-sphere.ply: one sphere of radius 1 at the origin, Y up (scripts/scenes/spheres.ts), viewed
// from +Z (θ 0, φ 90°) about camera-target 0 0 0, so every expected number follows from the orbit and the sphere.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { C30, S30, SIZE, openSpherePage } from './sphere-hotspot-page.ts';

let session: BrowserSession;

beforeAll(async () => {
  if (!existsSync(join(REPO_ROOT, 'public/scenes/chrome-sphere.ply'))) {
    await generateScenes(join(REPO_ROOT, 'public/scenes'));
  }
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

/** The focal length in CSS pixels of a 30° vertical field of view over SIZE.height. */
const FOCAL = SIZE.height / 2 / Math.tan(Math.PI / 12);

type Vector = { x: number; y: number; z: number };
type HotspotData = { position: Vector; normal: Vector; canvasPosition: Vector; facingCamera: boolean };
type Page = OpenedPage['page'];

/** The sphere page (sphere-hotspot-page.ts) in this file's browser session. */
const viewerPage = (attributes: Record<string, string>, children: string): Promise<OpenedPage> =>
  openSpherePage(session, attributes, children);

async function query(page: Page, name: string): Promise<HotspotData | null> {
  return page.evaluate((name) => {
    const v = document.getElementById('viewer') as unknown as { queryHotspot(n: string): HotspotData | null };
    const q = v.queryHotspot(name);
    return q && { ...q, position: { ...q.position }, normal: { ...q.normal }, canvasPosition: { ...q.canvasPosition } };
  }, name);
}

/** The centre of a slotted element, CSS px from the viewer's top left (where the layer placed it). */
async function placedAt(page: Page, id: string): Promise<{ x: number; y: number }> {
  return page.evaluate((id) => {
    const v = document.getElementById('viewer')!.getBoundingClientRect();
    const b = document.getElementById(id)!.getBoundingClientRect();
    return { x: b.x + b.width / 2 - v.x, y: b.y + b.height / 2 - v.y };
  }, id);
}

async function orbitRadius(page: Page): Promise<number> {
  return page.evaluate(
    () =>
      (document.getElementById('viewer') as unknown as { getCameraOrbit(): { radius: number } }).getCameraOrbit()
        .radius,
  );
}

/** Where scene point `p` lands (CSS px) for the eye at (0, 0, r) looking at the origin, and its view depth. */
function projectFromFront(p: readonly number[], radius: number): { x: number; y: number; depth: number } {
  const depth = radius - p[2];
  return { x: SIZE.width / 2 + (FOCAL * p[0]) / depth, y: SIZE.height / 2 - (FOCAL * p[1]) / depth, depth };
}

/** The unit sphere's first point on the ray through CSS pixel (x, y) from the eye at (0, 0, r) looking down −Z. */
function sphereUnder(x: number, y: number, radius: number): [number, number, number] {
  const d = [(x - SIZE.width / 2) / FOCAL, -(y - SIZE.height / 2) / FOCAL, -1];
  const dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  // |e + t d|² = 1 with e = (0, 0, r), e · d = −r.
  const t = (radius - Math.sqrt(radius * radius - dd * (radius * radius - 1))) / dd;
  return [t * d[0], t * d[1], radius + t * d[2]];
}

describe('<relight-viewer> queryHotspot, updateHotspot, showPoster', () => {
  it('queryHotspot is where the hotspot is placed and the projection puts it; updateHotspot moves it; showPoster and dismissPoster toggle the poster', async () => {
    const opened = await viewerPage(
      { poster: 'data:image/gif;base64,R0lGODlhAQABAAAAACw=' },
      `<button class="hotspot" id="front" slot="hotspot-front" data-position="${S30}m 0m ${C30}m" data-normal="${S30}m 0m ${C30}m"></button>
       <button class="hotspot" id="away" slot="hotspot-away" data-position="${S30}m 0m ${C30}m" data-normal="0m 0m -1m"></button>`,
    );
    const { page } = opened;
    const radius = await orbitRadius(page);
    const front = (await query(page, 'hotspot-front'))!;
    const placed = await placedAt(page, 'front');
    const want = projectFromFront([S30, 0, C30], radius);
    console.log(
      `queryHotspot canvasPosition (${front.canvasPosition.x.toFixed(2)}, ${front.canvasPosition.y.toFixed(2)}, ${front.canvasPosition.z.toFixed(3)}), placed (${placed.x.toFixed(2)}, ${placed.y.toFixed(2)}), projection (${want.x.toFixed(2)}, ${want.y.toFixed(2)}, ${want.depth.toFixed(3)})`,
    );
    expect(Math.abs(front.canvasPosition.x - placed.x)).toBeLessThan(1);
    expect(Math.abs(front.canvasPosition.y - placed.y)).toBeLessThan(1);
    expect(Math.abs(front.canvasPosition.x - want.x)).toBeLessThan(1);
    expect(Math.abs(front.canvasPosition.y - want.y)).toBeLessThan(1);
    expect(front.canvasPosition.z).toBeCloseTo(want.depth, 4);
    expect(front.canvasPosition.x - SIZE.width / 2).toBeGreaterThan(10); // off-centre: not the image centre by luck
    expect(front.position).toEqual({ x: S30, y: 0, z: C30 });
    expect(front.normal).toEqual({ x: S30, y: 0, z: C30 });
    expect(front.facingCamera).toBe(true);
    expect((await query(page, 'hotspot-away'))!.facingCamera).toBe(false);
    expect(await query(page, 'hotspot-none')).toBeNull();

    // updateHotspot: the data attributes follow, queryHotspot at once, the placement with the next frame.
    const moved = await page.evaluate(
      async ({ s, c }) => {
        const v = document.getElementById('viewer') as unknown as {
          updateHotspot(config: { name: string; position?: string; normal?: string }): void;
          queryHotspot(n: string): HotspotData | null;
          renderFrame(): Promise<void>;
        };
        v.updateHotspot({ name: 'hotspot-front', position: `${-s}m 0m ${c}m`, normal: `${-s}m 0m ${c}m` });
        const attributes = {
          position: document.getElementById('front')!.getAttribute('data-position'),
          normal: document.getElementById('front')!.getAttribute('data-normal'),
        };
        const at = { ...v.queryHotspot('hotspot-front')!.canvasPosition };
        await v.renderFrame();
        let code = 'none';
        try {
          v.updateHotspot({ name: 'hotspot-front', position: '1m two 3m' });
        } catch (e) {
          code = (e as { code?: string }).code ?? 'untyped';
        }
        return { attributes, at, code, after: document.getElementById('front')!.getAttribute('data-position') };
      },
      { s: S30, c: C30 },
    );
    expect(moved.attributes).toEqual({ position: `${-S30}m 0m ${C30}m`, normal: `${-S30}m 0m ${C30}m` });
    const mirrored = projectFromFront([-S30, 0, C30], radius);
    expect(Math.abs(moved.at.x - mirrored.x)).toBeLessThan(1);
    expect(Math.abs(moved.at.y - mirrored.y)).toBeLessThan(1);
    const placedAfter = await placedAt(page, 'front');
    expect(Math.abs(placedAfter.x - mirrored.x)).toBeLessThan(1);
    expect(Math.abs(placedAfter.y - mirrored.y)).toBeLessThan(1);
    expect(moved.code).toBe('bad-attribute');
    expect(moved.after).toBe(`${-S30}m 0m ${C30}m`); // the bad call changed nothing

    // The poster: down after the first frame (reveal auto), up again with showPoster (through frames), down with dismissPoster.
    const poster = await page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        showPoster(): void;
        dismissPoster(): void;
        renderFrame(): Promise<void>;
      };
      const up = () => {
        const layer = v.shadowRoot!.querySelector('.slot.poster') as HTMLElement;
        return !layer.hidden && v.shadowRoot!.querySelector('img.poster')!.getBoundingClientRect().width > 0;
      };
      const before = up();
      v.showPoster();
      const shown = up();
      await v.renderFrame();
      const afterFrame = up();
      v.dismissPoster();
      return { before, shown, afterFrame, dismissed: up() };
    });
    expect(poster).toEqual({ before: false, shown: true, afterFrame: true, dismissed: false });
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);
});

describe('<relight-viewer> tap-to-recentre', () => {
  it('a tap on the object makes the picked point the target; off the object restores camera-target; a drag and disable-tap do not recentre', async () => {
    // The camera jumps (interpolation-decay 0), so each check reads where a tap put the target, not a glide there.
    const opened = await viewerPage(
      { 'camera-controls': '', 'interpolation-decay': '0' },
      `<div id="origin" slot="hotspot-origin" data-position="0m 0m 0m" data-normal="0m 0m 1m"></div>
       <div id="mark" slot="hotspot-mark" data-position="0m 0m 0m"></div>`,
    );
    const { page } = opened;
    await page.evaluate(() => {
      const w = window as unknown as { __moves: number };
      w.__moves = 0;
      document.getElementById('viewer')!.addEventListener('camera-change', (e) => {
        if ((e as CustomEvent<{ source: string }>).detail.source === 'user-interaction') w.__moves++;
      });
    });
    const moves = () => page.evaluate(() => (window as unknown as { __moves: number }).__moves);
    const viewer = (await page.locator('#viewer').boundingBox())!;
    /** Taps at (x, y) (CSS px in the viewer) and waits until the recentre is told, or (expectMove false) for two picks' time. */
    const tap = async (x: number, y: number, expectMove: boolean) => {
      const before = await moves();
      await page.mouse.click(viewer.x + x, viewer.y + y);
      if (expectMove) await page.waitForFunction((n) => (window as unknown as { __moves: number }).__moves > n, before);
      else await settle();
    };
    /** A tap's pick draws a frame and reads it back: two picks of our own and a pause outlast it. */
    const settle = () =>
      page.evaluate(async () => {
        const v = document.getElementById('viewer') as unknown as {
          positionAndNormalFromPoint(x: number, y: number): Promise<unknown>;
        };
        await v.positionAndNormalFromPoint(160, 120);
        await new Promise((r) => setTimeout(r, 500));
        await v.positionAndNormalFromPoint(160, 120);
      });
    /** The target projects to the image centre, so the origin hotspot's offset from it says where the target is. */
    const originOffset = async () => {
      const q = (await query(page, 'hotspot-origin'))!;
      return Math.hypot(q.canvasPosition.x - SIZE.width / 2, q.canvasPosition.y - SIZE.height / 2);
    };
    const centrePick = () =>
      page.evaluate(async () => {
        const v = document.getElementById('viewer') as unknown as {
          positionAndNormalFromPoint(x: number, y: number): Promise<{ position: Vector } | null>;
        };
        const hit = await v.positionAndNormalFromPoint(160, 120);
        return hit && { ...hit.position };
      });
    const orbit = () =>
      page.evaluate(() =>
        (document.getElementById('viewer') as unknown as { getCameraOrbit(): { toString(): string } })
          .getCameraOrbit()
          .toString(),
      );
    const radius = await orbitRadius(page);
    const orbitBefore = await orbit();
    expect(await originOffset()).toBeLessThan(0.01);

    // A tap on the sphere (about 64 px in radius here) up and to the right of centre: the target moves to the
    // sphere point under it.
    await tap(200, 95, true);
    const want = sphereUnder(200, 95, radius);
    const atCentre = (await centrePick())!;
    console.log(`tap at (200, 95): target ${JSON.stringify(atCentre)}, sphere point ${JSON.stringify(want)}`);
    // 0.03: a splat's thickness plus the depth step, as for picking (element-hotspots.test.ts).
    expect(Math.hypot(atCentre.x - want[0], atCentre.y - want[1], atCentre.z - want[2])).toBeLessThan(0.04);
    await page.evaluate(
      (p) =>
        (
          document.getElementById('viewer') as unknown as { updateHotspot(c: { name: string; position: string }): void }
        ).updateHotspot({ name: 'hotspot-mark', position: `${p[0]}m ${p[1]}m ${p[2]}m` }),
      want,
    );
    const mark = (await query(page, 'hotspot-mark'))!.canvasPosition;
    // 0.04 world units at the eye's distance are about 3 px.
    expect(Math.hypot(mark.x - SIZE.width / 2, mark.y - SIZE.height / 2)).toBeLessThan(4);
    // The eye is now at want + (0, 0, r): the origin lands |want_xy| · f / (want_z + r) from the centre.
    const originWant = (FOCAL * Math.hypot(want[0], want[1])) / (want[2] + radius);
    expect(originWant).toBeGreaterThan(20);
    expect(Math.abs((await originOffset()) - originWant)).toBeLessThan(3);
    expect(await orbit()).toBe(orbitBefore); // only the target moved

    // A tap off the sphere: back to camera-target (the origin); another there changes nothing.
    await tap(8, 8, true);
    expect(await originOffset()).toBeLessThan(0.01);
    await tap(8, 8, false);
    expect(await originOffset()).toBeLessThan(0.01);

    // A drag over the sphere orbits and leaves the target.
    await page.mouse.move(viewer.x + 200, viewer.y + 95);
    await page.mouse.down();
    await page.mouse.move(viewer.x + 240, viewer.y + 105, { steps: 4 });
    await page.mouse.up();
    await settle();
    expect(await orbit()).not.toBe(orbitBefore);
    expect(await originOffset()).toBeLessThan(0.01);

    // disable-tap: a tap on the sphere leaves the target; without it the same tap recentres again.
    await page.evaluate(() => document.getElementById('viewer')!.setAttribute('disable-tap', ''));
    expect(
      await page.evaluate(() => (document.getElementById('viewer') as unknown as { disableTap: boolean }).disableTap),
    ).toBe(true);
    await tap(200, 100, false);
    expect(await originOffset()).toBeLessThan(0.01);
    await page.evaluate(() => {
      (document.getElementById('viewer') as unknown as { disableTap: boolean }).disableTap = false;
    });
    await tap(200, 100, true);
    expect(await originOffset()).toBeGreaterThan(10);
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);
});
