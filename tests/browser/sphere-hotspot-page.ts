// The page both hotspot test files open: one <relight-viewer> on chrome-sphere.ply (a unit sphere at the origin,
// Y up), reference mode, seen from +Z (θ 0, φ 90°) about camera-target 0 0 0, so expected pixels follow from the orbit.
import type { BrowserSession, OpenedPage } from './harness.ts';

/** The viewer's CSS size on the page (tests/browser/pages/element-hotspots.html). */
export const SIZE = { width: 320, height: 240 };
export const S30 = Math.sin(Math.PI / 6),
  C30 = Math.cos(Math.PI / 6);

/** The page with one viewer holding `children` (HTML), its other attributes `attributes`, drawn once. */
export async function openSpherePage(
  session: BrowserSession,
  attributes: Record<string, string>,
  children: string,
): Promise<OpenedPage> {
  const opened = await session.open('/tests/browser/pages/element-hotspots.html', {
    viewport: { width: 400, height: 300 },
  });
  await opened.page.waitForFunction(() => (window as unknown as { __defined?: boolean }).__defined === true);
  await opened.page.evaluate(
    async ({ attrs, html }) => {
      const v = document.createElement('relight-viewer') as HTMLElement & { renderFrame(): Promise<void> };
      v.id = 'viewer';
      for (const [k, val] of Object.entries(attrs)) v.setAttribute(k, val);
      v.innerHTML = html;
      document.body.append(v);
      await v.renderFrame();
    },
    {
      attrs: {
        src: '/scenes/chrome-sphere.ply',
        mode: 'reference',
        'environment-image': 'studio',
        background: 'white',
        loading: 'eager',
        'camera-target': '0m 0m 0m',
        'camera-orbit': '0deg 90deg 105%',
        // The prompt's wiggle would turn the camera these tests place hotspots by.
        'interaction-prompt': 'none',
        ...attributes,
      },
      html: children,
    },
  );
  return opened;
}
