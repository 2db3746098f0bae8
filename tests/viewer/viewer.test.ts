import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Viewer, type ViewerErrorDetail, type ViewerState } from '../../src/viewer/viewer.ts';
import {
  DEFAULT_OPTIONS,
  OPTION_ATTRIBUTES,
  checkOptions,
  parseOption,
  type TextOption,
} from '../../src/viewer/options.ts';
import { ResourceCache } from '../../src/viewer/resource-cache.ts';
import { destroyEnvironment, type BuiltEnvironment } from '../../src/viewer/environment-source.ts';
import { SplatLoader } from '../../src/loader/splat-loader.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { InProcessWorker } from '../helpers/in-process-worker.ts';
import { expectCode, expectCodeAsync } from '../helpers/expect-code.ts';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';

/**
 * The DOM-free Viewer (src/viewer/viewer.ts) driven as a worker or Node would: a Dawn device (SwiftShader here), an
 * in-process loader, the file's bytes. It must load and draw, apply its options, keep the previous environment when
 * a new one fails, and report failures as typed errors and events.
 */

const ROOT = join(import.meta.dirname, '../..');
const SCENE = join(ROOT, 'public/scenes/chrome-sphere.ply');
const STUDIO = new Uint8Array(readFileSync(join(ROOT, 'public/hdri/studio.hdr')));
const SUNSET = new Uint8Array(readFileSync(join(ROOT, 'public/hdri/sunset.hdr')));
const SIZE = 64;

const mean = (data: Uint8Array) => {
  let sum = 0;
  for (let i = 0; i < data.length; i++) if (i % 4 !== 3) sum += data[i];
  return sum / ((data.length / 4) * 3);
};
const meanDiff = (a: Uint8Array, b: Uint8Array) => {
  let sum = 0;
  for (let i = 0; i < a.length; i++) if (i % 4 !== 3) sum += Math.abs(a[i] - b[i]);
  return sum / ((a.length / 4) * 3);
};

describe('parseOption and checkOptions: one table for the element, the CLI and setOptions', () => {
  it('gives DEFAULT_OPTIONS for an absent attribute, and each option from its attribute text', () => {
    for (const key of Object.keys(OPTION_ATTRIBUTES) as TextOption[])
      expect(parseOption(key, null), key).toEqual(DEFAULT_OPTIONS[key]);
    expect(parseOption('exposure', '2.5')).toBe(2.5);
    expect(parseOption('environmentRotationDeg', '90deg')).toBe(90);
    expect(parseOption('background', '#ff8000')).toEqual([1, 128 / 255, 0]);
    expect(parseOption('background', 'transparent')).toBeNull();
    expect(parseOption('upAxis', '-y')).toBe('-y');
    expect(parseOption('cameraOrbit', '10deg 80deg 2m')).toBe('10deg 80deg 2m');
    expect(parseOption('autoRotate', '')).toBe(true);
  });

  it('refuses a bad value with bad-attribute, naming the attribute or the flag it came from', () => {
    const e = expectCode(() => parseOption('mode', 'fancy'), 'bad-attribute');
    expect(e.message).toBe('mode="fancy": expected studio or reference');
    expect(expectCode(() => parseOption('exposure', '-1', '--exposure'), 'bad-attribute').message).toContain(
      '--exposure="-1"',
    );
    expectCode(() => parseOption('cameraOrbit', '10deg 80deg'), 'bad-attribute');
    expectCode(() => parseOption('fieldOfView', '400deg'), 'bad-attribute');
    expectCode(() => parseOption('debugView', 'x-ray'), 'bad-attribute');
  });

  it('checks values given as values: types, ranges, unknown names', () => {
    checkOptions({ exposure: 2, mode: 'reference', background: [0, 0.5, 1], materialOverride: null, autoRotate: true });
    expectCode(() => checkOptions({ exposure: -1 }), 'bad-option');
    expectCode(() => checkOptions({ exposure: '2' as unknown as number }), 'bad-option');
    expectCode(() => checkOptions({ background: [2, 0, 0] }), 'bad-option');
    expectCode(() => checkOptions({ autoRotate: 'yes' as unknown as boolean }), 'bad-option');
    expectCode(() => checkOptions({ zoom: 2 } as never), 'bad-option');
    expect(() => checkOptions({ materialOverride: { reflectance: 2, roughness: 0 } })).toThrow(RangeError);
  });
});

describe('Viewer on Dawn, without a DOM', () => {
  let gpu: Awaited<ReturnType<typeof createSafariLikeDevice>> | null = null;
  let viewer: Viewer;
  const errors: ViewerErrorDetail[] = [];
  const states: ViewerState[] = [];
  /** Listeners the viewer holds on the device's loss. */
  let subscriptions = 0;

  beforeAll(async () => {
    if (!existsSync(SCENE)) await generateScenes();
    gpu = await createSafariLikeDevice('viewer test');
    const device = gpu.device;
    const environments = new ResourceCache<BuiltEnvironment>(4, destroyEnvironment);
    viewer = new Viewer({
      gpu: async () => ({ device, format: 'rgba8unorm', environments }),
      onGpuLost: () => {
        subscriptions++;
        return () => subscriptions--;
      },
      loader: () => new SplatLoader(new InProcessWorker()),
      streamingPreview: false,
    });
    viewer.on('error', (e) => errors.push(e));
    viewer.on('state', ({ state }) => states.push(state));
  }, 120_000);

  afterAll(() => {
    viewer?.dispose();
    gpu?.device.destroy();
  });

  it('loads bytes, builds the environment it needs and draws a lit frame; options change the frame', async () => {
    viewer.setOptions({ mode: 'reference', background: [1, 1, 1] });
    const loaded = new Promise((resolve) => viewer.on('load', resolve));
    await viewer.load(new Uint8Array(readFileSync(SCENE)));
    expect(await loaded).toMatchObject({ kind: 'ref-gaussian', format: 'ply' });
    await viewer.setEnvironment(STUDIO);
    const lit = await viewer.snapshot(SIZE, SIZE);
    expect([lit.width, lit.height, lit.data.length]).toEqual([SIZE, SIZE, SIZE * SIZE * 4]);
    // The chrome sphere is in view (not all background white), and the corner is the background.
    expect(mean(lit.data)).toBeLessThan(250);
    expect(Array.from(lit.data.subarray(0, 3))).toEqual([255, 255, 255]);
    expect(states).toEqual(['loading', 'ready']);

    viewer.setOptions({ environmentRotationDeg: 120 });
    const turned = await viewer.snapshot(SIZE, SIZE);
    expect(meanDiff(lit.data, turned.data)).toBeGreaterThan(1); // the reflection turns with the environment
    viewer.setOptions({ environmentRotationDeg: 0 });
    expect(meanDiff(lit.data, (await viewer.snapshot(SIZE, SIZE)).data)).toBe(0);

    viewer.setOptions({ debugView: 'normal' });
    expect(meanDiff(lit.data, (await viewer.snapshot(SIZE, SIZE)).data)).toBeGreaterThan(5);
    viewer.setOptions({ debugView: 'shaded' });
  }, 600_000);

  it('refuses bad options without changing anything', async () => {
    const before = viewer.options;
    expectCode(() => viewer.setOptions({ exposure: 2, mode: 'night' as never }), 'bad-option');
    expect(viewer.options).toBe(before);
  });

  it('keeps the environment on screen when a new one fails, rejecting with its code and a non-fatal error', async () => {
    const before = await viewer.snapshot(SIZE, SIZE);
    errors.length = 0;
    const rejected = await expectCodeAsync(
      () => viewer.setEnvironment(new Uint8Array([1, 2, 3, 4])),
      'environment-failed',
    );
    expect(rejected.message).toContain('image-unknown');
    expect(errors).toEqual([expect.objectContaining({ code: 'environment-failed', fatal: false })]);
    expect(viewer.state).toBe('ready');
    expect(meanDiff(before.data, (await viewer.snapshot(SIZE, SIZE)).data)).toBe(0);
    // A good one then replaces it, and resolves once it is on screen.
    const changes: string[] = [];
    const off = viewer.on('environment-change', ({ key }) => changes.push(key));
    await viewer.setEnvironment(SUNSET);
    off();
    expect(changes).toHaveLength(1);
    expect(meanDiff(before.data, (await viewer.snapshot(SIZE, SIZE)).data)).toBeGreaterThan(1);
  }, 600_000);

  it('fails a load of bytes in no format with its typed error, state failed and a fatal error event', async () => {
    errors.length = 0;
    const loading = viewer.load(new TextEncoder().encode('not a splat file at all'));
    const ready = viewer.ready; // asked while loading: settles with the load
    await expectCodeAsync(() => loading, 'format-unknown');
    await expectCodeAsync(() => ready, 'format-unknown');
    expect(viewer.state).toBe('failed');
    expect(errors).toEqual([expect.objectContaining({ code: 'format-unknown', fatal: true })]);
  }, 120_000);

  it('stays failed until the next load: ready rejects at once with what stopped it', async () => {
    expect(viewer.state).toBe('failed');
    await expectCodeAsync(() => viewer.ready, 'format-unknown');
  });

  it("keeps the caller's ArrayBuffer whole, and listens for device loss again after dispose()", async () => {
    const file = readFileSync(SCENE);
    const buffer = file.buffer.slice(file.byteOffset, file.byteOffset + file.byteLength);
    await viewer.load(buffer);
    expect(buffer.byteLength).toBe(file.byteLength); // not transferred to the worker
    expect(subscriptions).toBe(1);
    viewer.dispose();
    expect([viewer.state, subscriptions]).toEqual(['idle', 0]);
    await viewer.load(buffer);
    expect([viewer.state, subscriptions]).toEqual(['ready', 1]);
  }, 600_000);

  it('goes on when a listener throws: the error is reported, the environment still switches', async () => {
    const reported: unknown[] = [];
    const original = console.error;
    console.error = (e: unknown) => reported.push(e);
    const off = viewer.on('environment-change', () => {
      throw new Error('a page listener that throws');
    });
    try {
      await viewer.setEnvironment(STUDIO);
      await viewer.setEnvironment(SUNSET);
    } finally {
      off();
      console.error = original;
    }
    expect(reported.length).toBeGreaterThanOrEqual(1);
    expect(viewer.state).toBe('ready');
  }, 600_000);

  it('rejects a load that a newer one replaced with aborted', async () => {
    const bytes = new Uint8Array(readFileSync(SCENE));
    const first = viewer.load(bytes);
    const second = viewer.load(bytes);
    await expectCodeAsync(() => first, 'aborted');
    await second;
    expect(viewer.state).toBe('ready');
  }, 600_000);
});
