// Time to the first frame and to the whole scene's frame for a PLY streamed over a slow network, with the element's
// streaming preview (src/loader/preview-schedule.ts) and without it (what the viewer did before: nothing drawn until
// the file was parsed and sorted). A generated 3DGS file of `megabytes` MB is served by the test harness at
// `megabitsPerSecond` (tests/browser/harness.ts's /throttled/ route) to one <relight-viewer> in headless Chromium
// (bench/pages/stream.ts); the runs alternate preview on and off.
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { startBrowserSession } from '../tests/browser/harness.ts';
import { mulberry32 } from '../scripts/scenes/prng.ts';
import type { StreamBenchApi, StreamRun } from './pages/stream.ts';
import { fmt, spread, summarize, table, type Sample } from './lib/stats.ts';
import { propertyNames } from './lib/synthetic-ply.ts';

export interface StreamBenchOptions {
  readonly root: string;
  readonly megabytes: number;
  readonly megabitsPerSecond: number;
  readonly runs: number;
}

/** A binary 3DGS PLY (INRIA property order, SH0) of about `bytes`: a seeded blob of splats around a vase's shape. */
function generatedPly(bytes: number): { data: Uint8Array; splats: number } {
  const names = propertyNames('3dgs').filter((n) => !n.startsWith('f_rest_')); // INRIA's order, SH0
  const header = `ply\nformat binary_little_endian 1.0\nelement vertex COUNT\n${names.map((n) => `property float ${n}`).join('\n')}\nend_header\n`;
  const splats = Math.floor(bytes / (names.length * 4));
  const head = new TextEncoder().encode(header.replace('COUNT', String(splats)));
  const values = new Float32Array(splats * names.length);
  const random = mulberry32(0x57ea);
  for (let i = 0; i < splats; i++) {
    const row = values.subarray(i * names.length, (i + 1) * names.length);
    const h = random();
    const theta = random() * 2 * Math.PI;
    const radius = 0.4 + 0.3 * Math.sin(h * Math.PI);
    row.set([
      radius * Math.cos(theta),
      -h * 2,
      radius * Math.sin(theta),
      0,
      0,
      0,
      (random() - 0.5) * 2,
      (random() - 0.5) * 2,
      (random() - 0.5) * 2,
      1 + random() * 3,
      -4.5 + random(),
      -4.5 + random(),
      -4.5 + random(),
      random(),
      random() - 0.5,
      random() - 0.5,
      random() - 0.5,
    ]);
  }
  const data = new Uint8Array(head.length + values.byteLength);
  data.set(head);
  data.set(new Uint8Array(values.buffer), head.length);
  return { data, splats };
}

export async function runStreamBench(
  o: StreamBenchOptions,
): Promise<{ markdown: string; json: Record<string, unknown> }> {
  const { data, splats } = generatedPly(o.megabytes * 1e6);
  const dir = join(o.root, 'test-results');
  mkdirSync(dir, { recursive: true });
  writeFileSync(join(dir, 'stream-bench.ply'), data);
  const bytesPerSecond = Math.round((o.megabitsPerSecond * 1e6) / 8);
  const url = `/throttled/${bytesPerSecond}/test-results/stream-bench.ply`;
  const session = await startBrowserSession();
  const runs: Record<'preview' | 'whole file', StreamRun[]> = { preview: [], 'whole file': [] };
  try {
    const opened = await session.open('/bench/pages/stream.html', { viewport: { width: 320, height: 240 } });
    const bench = (preview: boolean) =>
      opened.page.evaluate(({ u, p }) => (window as unknown as { streamBench: StreamBenchApi }).streamBench.run(u, p), {
        u: url,
        p: preview,
      });
    for (let r = 0; r < o.runs; r++) {
      runs.preview.push(await bench(true));
      runs['whole file'].push(await bench(false));
    }
    await opened.page.close();
  } finally {
    await session.close();
  }
  const transferMs = (data.length / bytesPerSecond) * 1000;
  const rows = (Object.keys(runs) as (keyof typeof runs)[]).map((mode) => {
    const first: Sample = summarize(runs[mode].map((x) => x.firstFrameMs));
    const full: Sample = summarize(runs[mode].map((x) => x.fullFrameMs));
    return { mode, first, full, firstSplats: runs[mode].map((x) => x.firstFrameSplats) };
  });
  const markdown =
    `A generated 3DGS PLY of ${(data.length / 1e6).toFixed(1)} MB (${splats.toLocaleString('en')} splats) served at ${o.megabitsPerSecond} Mbit/s ` +
    `(the transfer alone takes ${fmt(transferMs, 0)} ms) to one 320×240 <relight-viewer> in headless Chromium (SwiftShader), ${o.runs} runs of each, alternating.\n\n` +
    table(
      ['mode', 'first frame (ms)', 'whole scene drawn (ms)', 'splats in the first frame, per run'],
      rows.map((r) => [r.mode, spread(r.first, 0), spread(r.full, 0), r.firstSplats.join(', ')]),
    );
  return {
    markdown,
    json: { file: { bytes: data.length, splats, megabitsPerSecond: o.megabitsPerSecond, transferMs }, runs },
  };
}
