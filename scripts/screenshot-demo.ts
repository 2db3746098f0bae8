// Regenerates docs/screenshot.png (the README's picture of the demo): `node --import tsx scripts/screenshot-demo.ts`.
// Opens the product page in headless Chromium on WebGPU at a desktop size, waits for the viewer's first lit frame
// and the environment thumbnails, and saves the page.
import { join } from 'node:path';
import { REPO_ROOT, startBrowserSession } from '../tests/browser/harness.ts';

const session = await startBrowserSession();
try {
  const opened = await session.open('/index.html', { viewport: { width: 1280, height: 800 }, echo: false });
  await opened.page.evaluate(async () => {
    const v = document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> };
    await v.renderFrame();
    await Promise.all([...document.querySelectorAll('img')].map((img) => img.decode().catch(() => undefined)));
  });
  await opened.page.screenshot({ path: join(REPO_ROOT, 'docs/screenshot.png') });
  process.stdout.write('docs/screenshot.png written\n');
} finally {
  await session.close();
}
