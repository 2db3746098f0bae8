// Regenerates docs/screenshot.png (the README's picture of the demo): `node --import tsx scripts/screenshot-demo.ts`.
// Opens the product page in headless Chromium on WebGPU, waits for the viewer's first frame, and saves the page.
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession } from '../tests/browser/harness.ts';

const session = await startBrowserSession();
try {
  const opened = await session.open('/index.html', { viewport: { width: 1280, height: 720 }, echo: false });
  await opened.page.evaluate(async () => {
    const v = document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> };
    await v.renderFrame();
    // Let the environment thumbnails finish drawing.
    await new Promise((r) => setTimeout(r, 3000));
  });
  await opened.page.screenshot({ path: join(REPO_ROOT, 'docs/screenshot.png') });
  process.stdout.write('docs/screenshot.png written\n');
} finally {
  await session.close();
}
