import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Viewer, type ViewerErrorDetail, type ViewerEventMap } from '../../src/viewer/viewer.ts';
import { ResourceCache } from '../../src/viewer/resource-cache.ts';
import { destroyEnvironment, type BuiltEnvironment } from '../../src/viewer/environment-source.ts';
import { SplatLoader } from '../../src/loader/splat-loader.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { InProcessWorker } from '../helpers/in-process-worker.ts';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';

/**
 * The environment's life in the DOM-free Viewer, on Dawn (SwiftShader here), frame by frame where the browser test
 * (tests/browser/element-environment.test.ts) can only see the settled result:
 * - a sky chosen after the scene is lit: the frames drawn while it builds keep the solid background (issue 17,
 *   defect 1: they failed with render-unsupported), and the sky follows;
 * - a studio-mode scene is lit first by the quick build of its maps ('preview'), then by the full one ('final'),
 *   under the same camera; `ready` waits for the final maps (defect 7).
 */

const ROOT = join(import.meta.dirname, '../..');
const SCENE = join(ROOT, 'public/scenes/chrome-sphere.ply');
const STUDIO = new Uint8Array(readFileSync(join(ROOT, 'public/hdri/studio.hdr')));
const SIZE = 48;
const SOLID: [number, number, number] = [0, 0, 1];

const meanDiff = (a: Uint8Array, b: Uint8Array) => {
  let sum = 0;
  for (let i = 0; i < a.length; i++) if (i % 4 !== 3) sum += Math.abs(a[i] - b[i]);
  return sum / ((a.length / 4) * 3);
};

describe('the Viewer while an environment builds', () => {
  let gpu: Awaited<ReturnType<typeof createSafariLikeDevice>> | null = null;
  const errors: ViewerErrorDetail[] = [];

  beforeAll(async () => {
    if (!existsSync(SCENE)) await generateScenes();
    gpu = await createSafariLikeDevice('environment life test');
  }, 120_000);

  afterAll(() => gpu?.device.destroy());

  /** A viewer with a cache of its own, so nothing a test builds is already there for the next. */
  function viewer(): Viewer {
    const device = gpu!.device;
    const environments = new ResourceCache<BuiltEnvironment>(4, destroyEnvironment);
    const v = new Viewer({
      gpu: async () => ({ device, format: 'rgba8unorm', environments }),
      onGpuLost: () => () => undefined,
      loader: () => new SplatLoader(new InProcessWorker()),
      streamingPreview: false,
    });
    v.on('error', (e) => errors.push(e));
    return v;
  }

  /** Draws the frame now, whatever is on screen (snapshot() would wait for the builds), or null where it cannot. */
  async function frameNow(v: Viewer): Promise<Uint8Array | null> {
    const device = gpu!.device;
    const texture = device.createTexture({
      size: [SIZE, SIZE],
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    try {
      v.tick(performance.now(), true);
      return v.render(texture) ? await readRgba8Texture(device, texture) : null;
    } finally {
      texture.destroy();
    }
  }

  it('a sky chosen after the scene is lit: the solid background stays until the sky is built, then the sky', async () => {
    const v = viewer();
    errors.length = 0;
    try {
      v.setOptions({ mode: 'reference', background: SOLID });
      await v.setEnvironment(STUDIO);
      await v.load(new Uint8Array(readFileSync(SCENE)));
      await v.ready;
      const solid = (await frameNow(v))!;
      expect(Array.from(solid.subarray(0, 3))).toEqual([0, 0, 255]);

      v.setOptions({ background: 'environment' });
      const building = await frameNow(v);
      expect(building).not.toBeNull();
      expect(meanDiff(building!, solid)).toBe(0); // the old background, the object as before
      await v.ready;
      const sky = (await frameNow(v))!;
      expect(meanDiff(sky.subarray(0, 4), solid.subarray(0, 4))).toBeGreaterThan(20); // the corner shows the sky
      expect(errors).toEqual([]);
      expect(v.state).toBe('ready');
    } finally {
      v.dispose();
    }
  }, 600_000);

  it('studio: the quick build lights the first frame, the full build refines it under the same camera', async () => {
    const v = viewer();
    errors.length = 0;
    const changes: ViewerEventMap['environment-change'][] = [];
    const frames: Promise<Uint8Array | null>[] = [];
    const orbits: string[] = [];
    let readyAfter = -1;
    v.on('environment-change', (change) => {
      changes.push(change);
      orbits.push(v.getCameraOrbit().toString());
      frames.push(frameNow(v));
    });
    try {
      v.setOptions({ mode: 'studio', background: SOLID });
      await v.setEnvironment(STUDIO);
      await v.load(new Uint8Array(readFileSync(SCENE)));
      await v.ready.then(() => (readyAfter = changes.length));
      const [preview, final] = await Promise.all(frames);
      expect(changes.map((c) => c.quality)).toEqual(['preview', 'final']);
      expect(changes[0].key).toBe(`${changes[1].key}|preview`);
      expect(readyAfter).toBe(2); // ready waited for the final maps
      expect(orbits[0]).toBe(orbits[1]);
      // Both frames are lit (not only the background), and they differ only in the lighting's detail.
      expect(preview).not.toBeNull();
      expect(Array.from(preview!.subarray(0, 3))).toEqual([0, 0, 255]);
      expect(Array.from(final!.subarray(0, 3))).toEqual([0, 0, 255]);
      const diff = meanDiff(preview!, final!);
      expect(diff).toBeGreaterThan(0);
      expect(diff).toBeLessThan(3);
      expect(errors).toEqual([]);
    } finally {
      v.dispose();
    }
  }, 600_000);
});
