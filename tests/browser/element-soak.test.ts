// Soak: one <relight-viewer> through many `src` changes and `environment-image` switches (issue 18 §3), in headless
// Chromium on SwiftShader. Protects:
// - a src change while a file streams in cancels the old load in the loader WORKER too: the worker's last word on the
//   cancelled request is an 'aborted' error, with nothing after it and no 'loaded', so it stopped reading and parsing
//   (a page that only dropped the result would still see 'loaded');
// - environment switches, some while the previous one is still building, end on the last one asked for;
// - the run ends on the last requested scene and environment, by the element's events, the environment cache and
//   its pixels against a page that loaded that pair at once;
// - live GPU bytes (tests/support/gpu-memory-tracker.ts) end at that fresh page's bytes plus at most the idle
//   environments the cache may keep (ENVIRONMENT_CACHE_SIZE − 1 more, each measured), and never grow past that
//   on the way; the page's JS heap after a forced GC stays within a fixed margin of its level after warm-up.
// `npm test` runs a deterministic slice; `npm run soak` the full 200 + 200 (RELIGHT_SOAK=full), which also writes
// test-results/soak/memory.md, the table in docs/RELIABILITY.md (RELIGHT_SOAK_TRACE=1 prints each step's time).
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { decode } from 'fast-png';
import { REPO_ROOT, startBrowserSession, type BrowserSession, type OpenedPage } from './harness.ts';
import { writeSoakFixtures, type SoakEnvironment, type SoakScene } from '../support/soak-fixtures.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { ENVIRONMENT_CACHE_SIZE } from '../../src/viewer/shared-gpu.ts';
import type { GpuMemorySnapshot } from '../support/gpu-memory-tracker.ts';
import type { LoaderMessage, SoakEvent } from './pages/element-soak.ts';

const PAGE = '/tests/browser/pages/element-soak.html';
const FULL = process.env.RELIGHT_SOAK === 'full';
const SRC_CHANGES = FULL ? 200 : 16;
const ENV_CHANGES = FULL ? 200 : 16;
/** Memory is sampled at the first settled step after every this many steps. */
const SAMPLE_EVERY = FULL ? 25 : 8;
/** A throttled file streams for seconds: long enough to be replaced while the worker still reads it. */
const THROTTLE_BYTES_PER_SECOND = 120_000;
/** The heap after a forced GC may end at most this far above its level after the warm-up step. */
const HEAP_MARGIN_BYTES = 8 * 1024 * 1024;
const ATTRIBUTES: Record<string, string> = {
  mode: 'reference',
  background: 'environment',
  'camera-orbit': '0deg 75deg 105%',
  'interaction-prompt': 'none',
};

let session: BrowserSession;
let scenes: SoakScene[];
let environments: SoakEnvironment[];

beforeAll(async () => {
  ({ scenes, environments } = writeSoakFixtures(REPO_ROOT));
  session = await startBrowserSession();
}, 120_000);
afterAll(async () => {
  await session?.close();
});

interface Soak {
  tracker: { snapshot(): GpuMemorySnapshot };
  loaderLog: LoaderMessage[];
  events: SoakEvent[];
  drain(): { loaderLog: LoaderMessage[]; events: SoakEvent[] };
  environmentCache(): Promise<{ keys: string[]; built: string[] }>;
}

type Step =
  | { readonly kind: 'src'; readonly scene: SoakScene; readonly replacedMidLoad: boolean }
  | { readonly kind: 'env'; readonly environment: SoakEnvironment; readonly replacedMidBuild: boolean };

/**
 * The run's steps, the same on every run: src and environment changes in turn, a third of them in pairs whose first
 * is replaced while it loads (a throttled relit file) or builds; the last src and environment change are settled.
 */
function plan(srcChanges: number, envChanges: number): Step[] {
  const random = mulberry32(0x50a4);
  const pick = <T>(list: readonly T[], not: T | null): T => {
    const choices = list.filter((x) => x !== not);
    return choices[Math.floor(random() * choices.length)];
  };
  const relit = scenes.filter((s) => s.relit);
  const steps: Step[] = [];
  let src = 0;
  let env = 0;
  let scene: SoakScene | null = null;
  let environment: SoakEnvironment | null = null;
  while (src < srcChanges || env < envChanges) {
    if (src < srcChanges) {
      const pair = src + 2 < srcChanges && random() < 1 / 3;
      if (pair) {
        scene = pick(relit, scene);
        steps.push({ kind: 'src', scene, replacedMidLoad: true });
        src++;
      }
      scene = src === srcChanges - 1 ? pick(relit, scene) : pick(scenes, scene);
      steps.push({ kind: 'src', scene, replacedMidLoad: false });
      src++;
    }
    if (env < envChanges) {
      const pair = env + 2 < envChanges && random() < 1 / 3;
      if (pair) {
        environment = pick(environments, environment);
        steps.push({ kind: 'env', environment, replacedMidBuild: true });
        env++;
      }
      environment = pick(environments, environment);
      steps.push({ kind: 'env', environment, replacedMidBuild: false });
      env++;
    }
  }
  return steps;
}

async function openSoakPage(): Promise<OpenedPage> {
  const opened = await session.open(PAGE, { viewport: { width: 160, height: 120 }, echo: false });
  await opened.page.waitForFunction(() => (window as unknown as { __defined?: boolean }).__defined === true);
  await opened.page.evaluate((attrs) => {
    const v = document.getElementById('viewer')!;
    for (const [k, val] of Object.entries(attrs)) v.setAttribute(k, val);
  }, ATTRIBUTES);
  return opened;
}

/** Sets attributes and resolves once the element is ready again (scene sorted, environment built). */
async function settle(opened: OpenedPage, attrs: Record<string, string>): Promise<void> {
  await opened.page.evaluate(async (a) => {
    const v = document.getElementById('viewer')! as unknown as HTMLElement & { ready: Promise<void> };
    const soak = (window as unknown as { __soak: Soak }).__soak;
    const before = soak.events.length;
    for (const [k, val] of Object.entries(a)) v.setAttribute(k, val);
    if ('src' in a) {
      const url = new URL(a.src, location.href).href;
      while (!soak.events.slice(before).some((e) => e.type === 'load' && (e.detail as { url: string }).url === url))
        await new Promise((r) => setTimeout(r, 10));
    }
    await v.ready;
  }, attrs);
}

/** Sets src to a throttled file and resolves once the worker has reported progress on it; its request id. */
async function startLoad(opened: OpenedPage, src: string): Promise<number> {
  return opened.page.evaluate(async (s) => {
    const soak = (window as unknown as { __soak: Soak }).__soak;
    const before = soak.loaderLog.length;
    document.getElementById('viewer')!.setAttribute('src', s);
    for (;;) {
      const log = soak.loaderLog.slice(before);
      const load = log.find((m) => m.dir === 'to' && m.kind === 'load');
      if (load && log.some((m) => m.dir === 'from' && m.kind === 'progress' && m.requestId === load.requestId))
        return load.requestId;
      await new Promise((r) => setTimeout(r, 5));
    }
  }, src);
}

/**
 * Sets environment-image and resolves once its build is under way (in the shared cache, not built yet), or at once
 * where the cache already holds it; whether it was caught building.
 */
async function startEnvironment(opened: OpenedPage, path: string): Promise<boolean> {
  return opened.page.evaluate(async (p) => {
    const soak = (window as unknown as { __soak: Soak }).__soak;
    // The element names environments by their URL resolved against the document (its <base href>).
    const prefix = `url:${new URL(p, document.baseURI).href}|`;
    document.getElementById('viewer')!.setAttribute('environment-image', p);
    for (let i = 0; i < 2000; i++) {
      const { keys, built } = await soak.environmentCache();
      const key = keys.find((k) => k.startsWith(prefix));
      if (key && built.includes(key)) return false;
      if (key) return true;
      await new Promise((r) => setTimeout(r, 5));
    }
    return false;
  }, path);
}

interface Sample {
  step: number;
  srcChanges: number;
  envChanges: number;
  gpu: GpuMemorySnapshot;
  heapUsed: number;
  cacheEntries: number;
}

/** What the page's logs held, moved here at each sample so that they do not grow the heap being measured. */
const drained: { loaderLog: LoaderMessage[]; events: SoakEvent[] } = { loaderLog: [], events: [] };

async function drainLogs(opened: OpenedPage): Promise<void> {
  const { loaderLog, events } = await opened.page.evaluate(() =>
    (window as unknown as { __soak: Soak }).__soak.drain(),
  );
  drained.loaderLog.push(...loaderLog);
  drained.events.push(...events);
}

async function sample(opened: OpenedPage, step: number, srcChanges: number, envChanges: number): Promise<Sample> {
  await drainLogs(opened);
  const cdp = await opened.page.context().newCDPSession(opened.page);
  await cdp.send('HeapProfiler.collectGarbage');
  const heap = (await cdp.send('Runtime.getHeapUsage')) as { usedSize: number };
  await cdp.detach();
  const { gpu, cacheEntries } = await opened.page.evaluate(async () => {
    const soak = (window as unknown as { __soak: Soak }).__soak;
    return { gpu: soak.tracker.snapshot(), cacheEntries: (await soak.environmentCache()).keys.length };
  });
  return { step, srcChanges, envChanges, gpu, heapUsed: heap.usedSize, cacheEntries };
}

async function shot(
  opened: OpenedPage,
): Promise<{ width: number; height: number; channels: number; data: Uint8Array }> {
  await opened.page.evaluate(() =>
    (document.getElementById('viewer') as unknown as { renderFrame(): Promise<void> }).renderFrame(),
  );
  const png = decode(await opened.page.locator('#viewer').screenshot({ type: 'png' }));
  return { width: png.width, height: png.height, channels: png.channels, data: png.data as Uint8Array };
}

function meanDiff(a: { data: Uint8Array; channels: number }, b: { data: Uint8Array; channels: number }, n: number) {
  let sum = 0;
  for (let i = 0; i < n; i++)
    for (let k = 0; k < 3; k++) sum += Math.abs(a.data[i * a.channels + k] - b.data[i * b.channels + k]);
  return sum / (3 * n);
}

const MiB = (bytes: number) => (bytes / 1048576).toFixed(2);

function table(samples: readonly Sample[]): string {
  const rows = samples.map(
    (s) =>
      `| ${s.step} | ${s.srcChanges} | ${s.envChanges} | ${s.gpu.buffers} | ${s.gpu.textures} | ${MiB(s.gpu.bytes)} | ${s.cacheEntries} | ${MiB(s.heapUsed)} |`,
  );
  return [
    '| step | src changes | environment changes | GPU buffers | GPU textures | GPU MiB | cached environments | JS heap MiB |',
    '| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
    ...rows,
  ].join('\n');
}

describe('soak: scene and environment switches', () => {
  it(
    `${SRC_CHANGES} src changes and ${ENV_CHANGES} environment switches end on the last ones, memory back to the bound`,
    async () => {
      const steps = plan(SRC_CHANGES, ENV_CHANGES);
      const last = {
        scene: [...steps].reverse().find((s) => s.kind === 'src')!.scene,
        environment: [...steps].reverse().find((s) => s.kind === 'env')!.environment,
      } as { scene: SoakScene; environment: SoakEnvironment };

      // The reference: a fresh page that loads the last pair at once, then one more environment (its bytes are what
      // each environment the cache keeps idle costs).
      const fresh = await openSoakPage();
      await settle(fresh, { 'environment-image': last.environment.path, src: last.scene.path });
      const freshShot = await shot(fresh);
      const freshBytes = (await sample(fresh, 0, 0, 0)).gpu.bytes;
      const other = environments.find((e) => e !== last.environment)!;
      await settle(fresh, { 'environment-image': other.path });
      const environmentBytes = (await sample(fresh, 0, 0, 0)).gpu.bytes - freshBytes;
      await fresh.page.close();
      drained.loaderLog.length = 0;
      drained.events.length = 0;
      expect(environmentBytes).toBeGreaterThan(0);
      const gpuBound = freshBytes + (ENVIRONMENT_CACHE_SIZE - 1) * environmentBytes;

      const opened = await openSoakPage();
      const cancelled: number[] = [];
      let caughtBuilding = 0;
      let srcChanges = 0;
      let envChanges = 0;
      const samples: Sample[] = [];
      let nextSample = 0;
      for (let i = 0; i < steps.length; i++) {
        const step = steps[i];
        const t0 = Date.now();
        if (step.kind === 'src') {
          srcChanges++;
          if (step.replacedMidLoad)
            cancelled.push(await startLoad(opened, `/throttled/${THROTTLE_BYTES_PER_SECOND}${step.scene.path}`));
          else await settle(opened, { src: step.scene.path });
        } else {
          envChanges++;
          if (step.replacedMidBuild) caughtBuilding += (await startEnvironment(opened, step.environment.path)) ? 1 : 0;
          else await settle(opened, { 'environment-image': step.environment.path });
        }
        const settled = step.kind === 'src' ? !step.replacedMidLoad : !step.replacedMidBuild;
        if (process.env.RELIGHT_SOAK_TRACE)
          console.log(`step ${i} ${step.kind} settled=${settled} ${Date.now() - t0} ms`);
        if (settled && (i >= nextSample || i === steps.length - 1)) {
          samples.push(await sample(opened, i + 1, srcChanges, envChanges));
          nextSample = i + SAMPLE_EVERY;
          // The long run keeps its table on disk as it goes.
          if (FULL) writeFileSync(join(REPO_ROOT, 'test-results/soak/memory-so-far.md'), `${table(samples)}\n`);
        }
      }
      expect(srcChanges).toBe(SRC_CHANGES);
      expect(envChanges).toBe(ENV_CHANGES);
      await drainLogs(opened);
      const soak = {
        ...drained,
        cache: await opened.page.evaluate(() => (window as unknown as { __soak: Soak }).__soak.environmentCache()),
      };

      // Every load replaced mid-stream stopped in the worker: its last message is an 'aborted' error, after which the
      // worker sent nothing more for it, and it never sent 'loaded'.
      expect(cancelled.length).toBeGreaterThan(0);
      for (const id of cancelled) {
        const from = soak.loaderLog.filter((m) => m.dir === 'from' && m.requestId === id);
        expect(
          from.some((m) => m.kind === 'loaded'),
          `request ${id} was loaded`,
        ).toBe(false);
        expect(from.at(-1), `request ${id}`).toEqual({ dir: 'from', kind: 'error', requestId: id, code: 'aborted' });
        expect(soak.loaderLog.some((m) => m.dir === 'to' && m.kind === 'cancel' && m.requestId === id)).toBe(true);
      }
      expect(caughtBuilding).toBeGreaterThan(0);

      // The last scene and environment are the ones on screen.
      const loads = soak.events
        .filter((e) => e.type === 'load')
        .map((e) => e.detail as { url: string; splats: number });
      expect(loads.at(-1)).toMatchObject({ url: session.server.url(last.scene.path), splats: last.scene.splats });
      const changes = soak.events
        .filter((e) => e.type === 'environment-change')
        .map((e) => e.detail as { key: string; quality: string });
      expect(changes.at(-1)!.key.startsWith(`url:${session.server.url(last.environment.path)}|reference`)).toBe(true);
      expect(changes.at(-1)!.quality).toBe('final');
      expect(soak.events.filter((e) => e.type === 'error')).toEqual([]);
      const finalShot = await shot(opened);
      expect(meanDiff(finalShot, freshShot, finalShot.width * finalShot.height)).toBeLessThan(1.5);

      // Memory: no more cache entries than the cache's bound, GPU bytes within the bound at every sample, the heap
      // within its margin of the first sample's.
      expect(soak.cache.keys.length).toBeLessThanOrEqual(ENVIRONMENT_CACHE_SIZE);
      expect(soak.cache.built).toEqual(soak.cache.keys);
      const end = samples.at(-1)!;
      const text = [
        `${SRC_CHANGES} src changes (${cancelled.length} replaced mid-load), ${ENV_CHANGES} environment switches (${caughtBuilding} replaced mid-build).`,
        `Fresh page with the last scene and environment: ${MiB(freshBytes)} MiB; one more environment: ${MiB(environmentBytes)} MiB; bound: ${MiB(gpuBound)} MiB.`,
        '',
        table(samples),
      ].join('\n');
      console.log(text);
      if (FULL) writeFileSync(join(REPO_ROOT, 'test-results/soak/memory.md'), `${text}\n`);
      for (const s of samples) expect(s.gpu.bytes, `GPU bytes at step ${s.step}`).toBeLessThanOrEqual(gpuBound);
      expect(end.gpu.collectedUndestroyed).toBe(0);
      expect(end.heapUsed - samples[0].heapUsed).toBeLessThan(HEAP_MARGIN_BYTES);
      await opened.page.close();
    },
    FULL ? 3_600_000 : 600_000,
  );
});
