// Time to the first lit frame of a studio-mode scene: the Viewer on Dawn (SwiftShader here, a real GPU where there is
// one) with its environment preview off (the first frame waits for the full studio build) and on (the quick build
// STUDIO_ENV_FAST_OPTIONS first, then the full one). Each run has a cache of its own, so every build is timed.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createSafariLikeDevice, describeGpu } from '../src/node/dawn-node.ts';
import { Viewer } from '../src/viewer/viewer.ts';
import { ResourceCache } from '../src/viewer/resource-cache.ts';
import { destroyEnvironment, type BuiltEnvironment } from '../src/viewer/environment-source.ts';
import { SplatLoader } from '../src/loader/splat-loader.ts';
import { InProcessWorker } from '../tests/helpers/in-process-worker.ts';

export interface FirstLitBenchOptions {
  readonly root: string;
  readonly runs: number;
  /** The frame's size (the shading pass's cost scales with it; the build's does not). */
  readonly size: number;
}

interface Timing {
  /** ms from load() to its `load` event (the scene on the GPU). */
  readonly load: number;
  /** ms from the `load` event to the first frame drawn lit, finished on the GPU. */
  readonly firstLit: number;
  /** ms from the `load` event to `ready` (the full maps on screen). */
  readonly final: number;
}

async function timeOnce(
  device: GPUDevice,
  scene: Uint8Array,
  hdr: Uint8Array,
  preview: boolean,
  size: number,
): Promise<Timing> {
  const environments = new ResourceCache<BuiltEnvironment>(4, destroyEnvironment);
  const viewer = new Viewer({
    gpu: async () => ({ device, format: 'rgba8unorm', environments }),
    onGpuLost: () => () => undefined,
    loader: () => new SplatLoader(new InProcessWorker()),
    streamingPreview: false,
    environmentPreview: preview,
  });
  const target = device.createTexture({
    size: [size, size],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT,
  });
  try {
    viewer.setOptions({ mode: 'studio', background: [1, 1, 1] });
    await viewer.setEnvironment(hdr);
    const t0 = performance.now();
    let loaded = 0;
    let lit: Promise<number> | null = null;
    // A host draws at the next frame after each invalidate; the first frame that draws is the first lit one.
    const off = viewer.on('invalidate', () => {
      if (lit || !loaded) return;
      viewer.tick(performance.now(), true);
      if (viewer.render(target)) lit = device.queue.onSubmittedWorkDone().then(() => performance.now());
    });
    viewer.on('load', () => (loaded = performance.now()));
    await viewer.load(scene);
    await viewer.ready;
    const finalAt = performance.now();
    off();
    const litAt = await (lit ?? Promise.resolve(finalAt));
    return { load: loaded - t0, firstLit: litAt - loaded, final: finalAt - loaded };
  } finally {
    target.destroy();
    viewer.dispose();
    environments.clear();
  }
}

const median = (v: number[]) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

export async function runFirstLitBench(
  options: FirstLitBenchOptions,
): Promise<{ markdown: string; json: { adapter: string; runs: Record<string, Timing[]> } }> {
  const { device } = await createSafariLikeDevice('bench first-lit');
  const adapter = await describeGpu();
  const scene = new Uint8Array(readFileSync(join(options.root, 'public/scenes/chrome-sphere.ply')));
  const hdr = new Uint8Array(readFileSync(join(options.root, 'public/hdri/studio.hdr')));
  const runs: Record<string, Timing[]> = { 'preview off': [], 'preview on': [] };
  try {
    // Alternating, so drift hits both alike.
    for (let r = 0; r < options.runs; r++) {
      for (const [name, preview] of [
        ['preview off', false],
        ['preview on', true],
      ] as const) {
        const t = await timeOnce(device, scene, hdr, preview, options.size);
        process.stderr.write(`first-lit ${name}: ${JSON.stringify(t)}\n`);
        runs[name].push(t);
      }
    }
  } finally {
    device.destroy();
  }
  const cell = (ts: Timing[], k: keyof Timing) => {
    const v = ts.map((t) => t[k]);
    return `${(median(v) / 1000).toFixed(2)} s (${(Math.min(...v) / 1000).toFixed(2)}–${(Math.max(...v) / 1000).toFixed(2)})`;
  };
  const rows = Object.entries(runs).map(
    ([name, ts]) => `| ${name} | ${cell(ts, 'load')} | ${cell(ts, 'firstLit')} | ${cell(ts, 'final')} |`,
  );
  const markdown = [
    `chrome-sphere.ply under studio.hdr, mode studio, ${options.size}² frame, ${options.runs} run(s) each; ${adapter}.`,
    '',
    '| environment | load() → load event | load → first lit frame | load → ready (full maps) |',
    '| --- | --- | --- | --- |',
    ...rows,
  ].join('\n');
  return { markdown, json: { adapter, runs } };
}
