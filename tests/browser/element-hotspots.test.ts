// <relight-viewer>'s slots and hotspots in headless Chromium (SwiftShader): hotspots placed at their projected
// data-position, hidden where the rendered splats cover them (the G-buffer's depth, read back) or their normal faces
// away, picking from the G-buffer (positionAndNormalFromPoint), the default / poster / progress-bar slots, reveal
// and dismissPoster, and clicks on hotspots reaching the page without turning the camera.
//
// The scene is chrome-sphere.ply: one sphere of radius 1 at the origin, Y up (scripts/scenes/spheres.ts), viewed
// from +Z (θ 0, φ 90°) or −Z (θ 180°) about camera-target 0 0 0, so every expected number follows from the orbit.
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

/** The sphere page (sphere-hotspot-page.ts) in this file's browser session. */
const viewerPage = (attributes: Record<string, string>, children: string): Promise<OpenedPage> =>
  openSpherePage(session, attributes, children);

type Page = OpenedPage['page'];

/** Sets the orbit and draws; then waits until every hotspot's data-visible is as `want` says (the read lags a frame). */
async function orbitAndSettle(
  page: Page,
  orbit: string,
  want: Record<string, boolean>,
): Promise<Record<string, boolean>> {
  return page.evaluate(
    async ({ orbit, want }) => {
      const v = document.getElementById('viewer') as HTMLElement & { renderFrame(): Promise<void> };
      v.setAttribute('camera-orbit', orbit);
      await v.renderFrame();
      const state = () =>
        Object.fromEntries(
          Object.keys(want).map((id) => [id, document.getElementById(id)!.hasAttribute('data-visible')]),
        );
      const t0 = performance.now();
      while (performance.now() - t0 < 10_000) {
        const now = state();
        if (Object.keys(want).every((id) => now[id] === want[id])) return now;
        await new Promise((r) => requestAnimationFrame(r));
      }
      return state();
    },
    { orbit, want },
  );
}

/** The camera of orbit "θ 90deg r" about the origin, as the element frames it: the eye and the focal length, CSS px. */
async function orbitCamera(page: Page): Promise<{ radius: number; theta: number }> {
  return page.evaluate(() => {
    const v = document.getElementById('viewer') as unknown as { getCameraOrbit(): { theta: number; radius: number } };
    const o = v.getCameraOrbit();
    return { radius: o.radius, theta: o.theta };
  });
}

/** Where a scene point lands in the element (CSS px), for an eye on the XZ circle at (r sin θ, 0, r cos θ) looking at the origin, fovy 30°. */
function expectedPixel(p: readonly number[], radius: number, theta: number): { x: number; y: number } {
  // Camera axes: back = eye / r, right = up × back with up = +Y, up' = back × right.
  const back = [Math.sin(theta), 0, Math.cos(theta)];
  const right = [back[2], 0, -back[0]];
  const eye = back.map((b) => b * radius);
  const d = p.map((x, k) => x - eye[k]);
  const depth = -(d[0] * back[0] + d[1] * back[1] + d[2] * back[2]);
  const f = SIZE.height / 2 / Math.tan(Math.PI / 12);
  const xr = d[0] * right[0] + d[2] * right[2];
  return { x: SIZE.width / 2 + (f * xr) / depth, y: SIZE.height / 2 - (f * d[1]) / depth };
}

const HOTSPOTS = `
  <button class="hotspot" id="front" slot="hotspot-front" data-position="${S30}m 0m ${C30}m" data-normal="${S30}m 0m ${C30}m" data-visibility-attribute="visible"></button>
  <button class="hotspot" id="through" slot="hotspot-through" data-position="${S30}m 0m ${C30}m" data-normal="0m 0m -1m" data-visibility-attribute="visible"></button>
  <button class="hotspot" id="beside" slot="hotspot-beside" data-position="1.5m 0m ${C30}m" data-normal="0m 0m -1m" data-visibility-attribute="visible"></button>
`;

describe('<relight-viewer> hotspots', () => {
  it('places a surface hotspot facing the camera where the projection puts it, visible; hides it from behind by the rendered depth', async () => {
    const opened = await viewerPage({ 'camera-controls': '' }, HOTSPOTS);
    const { page } = opened;
    // From the front: `front` sits on the sphere facing the eye; `through` and `beside` face away (normal −Z).
    const fromFront = await orbitAndSettle(page, '0deg 90deg 105%', { front: true, through: false, beside: false });
    expect(fromFront).toEqual({ front: true, through: false, beside: false });
    const { radius, theta } = await orbitCamera(page);
    const placed = await page.evaluate(() => {
      const v = document.getElementById('viewer')!.getBoundingClientRect();
      const b = document.getElementById('front')!.getBoundingClientRect();
      return { x: b.x + b.width / 2 - v.x, y: b.y + b.height / 2 - v.y };
    });
    const want = expectedPixel([S30, 0, C30], radius, theta);
    console.log(
      `front hotspot at (${placed.x.toFixed(2)}, ${placed.y.toFixed(2)}) px, projection (${want.x.toFixed(2)}, ${want.y.toFixed(2)})`,
    );
    expect(Math.abs(placed.x - want.x)).toBeLessThan(2);
    expect(Math.abs(placed.y - want.y)).toBeLessThan(2);
    expect(placed.x - SIZE.width / 2).toBeGreaterThan(10); // off-centre: the test sees the projection, not the centre

    // From θ + 180°: the same point is behind the sphere. `through` faces this camera, so only the depth read back
    // from the G-buffer can hide it; `beside` (same depth, outside the silhouette) stays visible.
    const fromBehind = await orbitAndSettle(page, '180deg 90deg 105%', { front: false, through: false, beside: true });
    expect(fromBehind).toEqual({ front: false, through: false, beside: true });
    const dimmed = await page.evaluate(() => ({
      through: getComputedStyle(document.getElementById('through')!).opacity,
      beside: getComputedStyle(document.getElementById('beside')!).opacity,
    }));
    expect(Number(dimmed.beside)).toBeGreaterThan(0.9);
    await page.waitForFunction(() => Number(getComputedStyle(document.getElementById('through')!).opacity) < 0.5);
    // And back to the front: `front` shows again.
    expect(await orbitAndSettle(page, '0deg 90deg 105%', { front: true, through: false, beside: false })).toEqual({
      front: true,
      through: false,
      beside: false,
    });
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);

  it('positionAndNormalFromPoint: the sphere point and normal under the centre; null on the background', async () => {
    const opened = await viewerPage({}, '');
    const r = await opened.page.evaluate(async () => {
      type Hit = {
        position: { x: number; y: number; z: number; toString(): string };
        normal: { x: number; y: number; z: number };
      };
      const v = document.getElementById('viewer') as unknown as {
        positionAndNormalFromPoint(x: number, y: number): Promise<Hit | null>;
      };
      const centre = await v.positionAndNormalFromPoint(160, 120);
      const offCentre = await v.positionAndNormalFromPoint(190, 100);
      const corner = await v.positionAndNormalFromPoint(4, 4);
      return {
        centre: centre && {
          position: { ...centre.position },
          normal: { ...centre.normal },
          text: centre.position.toString(),
        },
        offCentre: offCentre && { position: { ...offCentre.position }, normal: { ...offCentre.normal } },
        corner,
      };
    });
    console.log(`centre pick: ${JSON.stringify(r.centre)}`);
    expect(r.centre).not.toBeNull();
    // The ray along −Z meets the unit sphere at (0, 0, 1), whose normal is +Z; 0.03 is a splat's thickness plus
    // the 10-bit depth step (far / 1023).
    const c = r.centre!;
    expect(Math.abs(c.position.x)).toBeLessThan(0.03);
    expect(Math.abs(c.position.y)).toBeLessThan(0.03);
    expect(Math.abs(c.position.z - 1)).toBeLessThan(0.03);
    expect(c.normal.z).toBeGreaterThan(0.99);
    expect(c.text).toMatch(/^-?[\d.e-]+m -?[\d.e-]+m -?[\d.e-]+m$/);
    // Off centre the point is still on the sphere (|p| ≈ 1), and its normal is p itself.
    const o = r.offCentre!;
    const p = [o.position.x, o.position.y, o.position.z];
    expect(Math.abs(Math.hypot(...p) - 1)).toBeLessThan(0.03);
    expect(p[0]).toBeGreaterThan(0.05);
    expect(p[1]).toBeGreaterThan(0.05);
    const n = [o.normal.x, o.normal.y, o.normal.z];
    expect(n.reduce((s, x, k) => s + (x * p[k]) / Math.hypot(...p), 0)).toBeGreaterThan(0.98);
    expect(r.corner).toBeNull();
    // gbuffer="compact" keeps no depth: picking says so with its code instead of guessing.
    const compact = await opened.page.evaluate(async () => {
      const v = document.getElementById('viewer') as unknown as HTMLElement & {
        positionAndNormalFromPoint(x: number, y: number): Promise<unknown>;
      };
      v.setAttribute('gbuffer', 'compact');
      return v.positionAndNormalFromPoint(160, 120).then(
        () => 'resolved',
        (e: { code?: string }) => e.code,
      );
    });
    expect(compact).toBe('render-unsupported');
    expect(opened.errors).toEqual([]);
    await opened.page.close();
  }, 300_000);
});

describe('<relight-viewer> slots', () => {
  it('renders default, poster and progress-bar content; reveal="manual" keeps the poster up until dismissPoster()', async () => {
    const opened = await viewerPage(
      { reveal: 'manual', poster: 'data:image/gif;base64,R0lGODlhAQABAAAAACw=' },
      `<div id="overlay" style="position:absolute; left:10px; top:10px; width:50px; height:20px; background:#c00">Note</div>
       <div id="poster" slot="poster" style="position:absolute; inset:0; background:#0c0">Loading…</div>
       <div id="bar" slot="progress-bar" style="position:absolute; left:0; bottom:0; width:100%; height:4px; background:#00c"></div>`,
    );
    const { page } = opened;
    const seen = () =>
      page.evaluate(() => {
        const v = document.getElementById('viewer')!;
        const rect = (id: string) => document.getElementById(id)!.getBoundingClientRect();
        const onTop = (id: string) => {
          const r = rect(id);
          return document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2)?.id === id;
        };
        const builtInImg = v.shadowRoot!.querySelector('img.poster')!.getBoundingClientRect();
        return {
          overlay: rect('overlay').width > 0 && onTop('overlay'),
          poster: rect('poster').width > 0,
          bar: rect('bar').width > 0,
          builtInPoster: builtInImg.width > 0,
          builtInBar: (v.shadowRoot!.querySelector('.progress') as HTMLElement).getBoundingClientRect().height > 0,
        };
      });
    // Drawn, but reveal="manual": the slotted poster stays up (and replaces the built-in img).
    expect(await seen()).toEqual({ overlay: true, poster: true, bar: true, builtInPoster: false, builtInBar: false });
    await page.evaluate(() =>
      (document.getElementById('viewer') as unknown as { dismissPoster(): void }).dismissPoster(),
    );
    expect((await seen()).poster).toBe(false);
    // A hotspot whose data-position does not parse is reported as a bad attribute, not thrown at the page.
    const code = await page.evaluate(
      () =>
        new Promise<string>((resolve) => {
          const v = document.getElementById('viewer')!;
          v.addEventListener('error', (e) => resolve((e as unknown as CustomEvent<{ code: string }>).detail.code), {
            once: true,
          });
          const h = document.createElement('div');
          h.slot = 'hotspot-bad';
          h.dataset.position = '1m two 3m';
          v.append(h);
        }),
    );
    expect(code).toBe('bad-attribute');
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);

  it('a click or drag on a hotspot reaches the page and does not move the camera; a drag on the canvas does', async () => {
    const opened = await viewerPage({ 'camera-controls': '' }, HOTSPOTS);
    const { page } = opened;
    await orbitAndSettle(page, '0deg 90deg 105%', { front: true });
    await page.evaluate(() => {
      const w = window as unknown as { __clicks: number };
      w.__clicks = 0;
      document.getElementById('front')!.addEventListener('click', () => w.__clicks++);
    });
    const orbit = () =>
      page.evaluate(() =>
        (document.getElementById('viewer') as unknown as { getCameraOrbit(): { toString(): string } })
          .getCameraOrbit()
          .toString(),
      );
    const before = await orbit();
    const box = (await page.locator('#front').boundingBox())!;
    const drag = async (x: number, y: number) => {
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x + 40, y + 10, { steps: 4 });
      await page.mouse.up();
    };
    await page.locator('#front').click();
    await drag(box.x + box.width / 2, box.y + box.height / 2);
    expect(await page.evaluate(() => (window as unknown as { __clicks: number }).__clicks)).toBeGreaterThanOrEqual(1);
    expect(await orbit()).toBe(before);
    const viewer = (await page.locator('#viewer').boundingBox())!;
    await drag(viewer.x + 40, viewer.y + 200);
    expect(await orbit()).not.toBe(before);
    expect(opened.errors).toEqual([]);
    await page.close();
  }, 300_000);
});
