import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Viewer, type ViewerErrorDetail } from '../../src/viewer/viewer.ts';
import { DEFAULT_OPTIONS, type ViewerOptions } from '../../src/viewer/options.ts';
import { createGpuProvider, type SharedGpu } from '../../src/viewer/shared-gpu.ts';
import { DeviceLossStreak } from '../../src/viewer/device-loss.ts';
import { SplatLoader } from '../../src/loader/splat-loader.ts';
import type { ToWorker } from '../../src/loader/messages.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { generateScenes } from '../../scripts/generate-scenes.ts';
import { InProcessWorker } from '../helpers/in-process-worker.ts';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { installGpuMemoryTracker, type GpuMemoryTracker } from '../support/gpu-memory-tracker.ts';
import { trackDeviceOwnership, type DeviceOwnership } from '../support/device-reach.ts';

/**
 * The Viewer's state machine over a lost GPU device, at every stage of a load, on Dawn (SwiftShader here), with
 * `device.destroy()` as the loss (issue 18 §2). After one loss the viewer is back by itself on a new device, with
 * the same frame as a fresh viewer's (pixels compared), the same live GPU bytes (tests/support/gpu-memory-tracker.ts),
 * nothing reachable from it made by the old device (tests/support/device-reach.ts), and one non-fatal 'device-lost'.
 * A second loss in a row (src/viewer/device-loss.ts) is one fatal 'device-lost'; a new load then tries again. Every
 * promise pending across a loss settles. The element's side is tests/browser/element-device-loss.test.ts.
 */

const ROOT = join(import.meta.dirname, '../..');
const SCENE_PATH = join(ROOT, 'public/scenes/chrome-sphere.ply');
const STUDIO = new Uint8Array(readFileSync(join(ROOT, 'public/hdri/studio.hdr')));
const PARK = new Uint8Array(readFileSync(join(ROOT, 'public/hdri/park.hdr')));
const SIZE = 48;
const REFERENCE: Partial<ViewerOptions> = { mode: 'reference', background: [1, 1, 1] };
const STUDIO_MODE: Partial<ViewerOptions> = { mode: 'studio', background: [1, 1, 1] };

let scene: Uint8Array;
let tracker: GpuMemoryTracker;
let ownership: DeviceOwnership;

/** Every `step`-th splat of a binary PLY, as a PLY of its own: the chrome sphere, thinned, so each load is quick. */
function thinnedPly(bytes: Uint8Array, step: number): Uint8Array {
  const text = new TextDecoder('latin1').decode(bytes.subarray(0, 65536));
  const headerEnd = text.indexOf('end_header\n') + 'end_header\n'.length;
  const count = Number(/element vertex (\d+)/.exec(text)![1]);
  const row = (bytes.length - headerEnd) / count;
  const kept = Math.ceil(count / step);
  const header = new TextEncoder().encode(
    text.slice(0, headerEnd).replace(/element vertex \d+/, `element vertex ${kept}`),
  );
  const out = new Uint8Array(header.length + kept * row);
  out.set(header);
  for (let i = 0; i < kept; i++)
    out.set(bytes.subarray(headerEnd + i * step * row, headerEnd + (i * step + 1) * row), header.length + i * row);
  return out;
}

const meanDiff = (a: Uint8Array, b: Uint8Array) => {
  let sum = 0;
  for (let i = 0; i < a.length; i++) if (i % 4 !== 3) sum += Math.abs(a[i] - b[i]);
  return sum / ((a.length / 4) * 3);
};

/** A loader worker in this thread that tells `onLoad` when a load command reaches it (the worker then decodes). */
class WatchedWorker extends InProcessWorker {
  constructor(private readonly onLoad: (count: number) => void) {
    super();
  }
  private loads = 0;
  override postMessage(message: ToWorker, transfer: Transferable[]): void {
    super.postMessage(message, transfer);
    if (message.command === 'load') this.onLoad(++this.loads);
  }
}

interface Harness {
  viewer: Viewer;
  /** Every device the viewer's provider opened, in order. */
  devices: GPUDevice[];
  errors: ViewerErrorDetail[];
  recoveries: number;
  /** Called with the load count each time the worker starts decoding. */
  onWorkerLoad: (count: number) => void;
  dispose(): void;
}

function harness(
  options: Partial<ViewerOptions>,
  windowMs?: number,
  handOver: (gpu: SharedGpu) => Promise<SharedGpu> = async (gpu) => gpu,
): Harness {
  const devices: GPUDevice[] = [];
  const provider = createGpuProvider(async () => {
    const { device } = await createSafariLikeDevice('device loss test');
    devices.push(device);
    return { device, format: 'rgba8unorm' };
  });
  const h: Harness = {
    viewer: null as unknown as Viewer,
    devices,
    errors: [],
    recoveries: 0,
    onWorkerLoad: () => undefined,
    dispose() {
      h.viewer.dispose();
      for (const d of devices) d.destroy();
    },
  };
  h.viewer = new Viewer({
    gpu: async () => handOver(await provider.shared()),
    onGpuLost: (listener) => provider.onLost(listener),
    loader: () => new SplatLoader(new WatchedWorker((n) => h.onWorkerLoad(n))),
    streamingPreview: false,
    ...(windowMs === undefined ? {} : { deviceLossWindowMs: windowMs }),
  });
  h.viewer.on('error', (e) => h.errors.push(e));
  h.viewer.on('recovering', () => h.recoveries++);
  h.viewer.setOptions(options);
  return h;
}

/** Destroys `device` at its first `method` call that `when` accepts (before the call goes through). */
function destroyAt<K extends 'createBuffer' | 'createTexture'>(
  device: GPUDevice,
  method: K,
  when: (descriptor: Parameters<GPUDevice[K]>[0]) => boolean,
): void {
  const own = device as unknown as Record<string, unknown>;
  const original = device[method].bind(device) as (d: unknown) => unknown;
  own[method] = (descriptor: Parameters<GPUDevice[K]>[0]) => {
    if (when(descriptor)) {
      delete own[method];
      device.destroy();
    }
    return original(descriptor);
  };
}

/** Destroys `device` right after its next queue.submit (the work is on its way, not yet done). */
function destroyAfterNextSubmit(device: GPUDevice): void {
  const queue = device.queue as unknown as Record<string, unknown>;
  const original = device.queue.submit.bind(device.queue);
  queue.submit = (buffers: Iterable<GPUCommandBuffer>) => {
    delete queue.submit;
    original(buffers);
    device.destroy();
  };
}

/** A frame drawn now into a texture of the viewer's device (as the element's animation frame does), or null. */
async function frameNow(v: Viewer, time = performance.now()): Promise<Uint8Array | null> {
  const device = v.device!.device;
  const texture = device.createTexture({
    size: [SIZE, SIZE],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  try {
    v.setViewSize(SIZE, SIZE);
    v.tick(time, true);
    return v.render(texture) ? await readRgba8Texture(device, texture) : null;
  } finally {
    texture.destroy();
  }
}

interface Baseline {
  pixels: Uint8Array;
  bytes: number;
}

/** A fresh viewer's frame and live GPU bytes with the scene and the studio.hdr environment, in `options`. */
async function fresh(options: Partial<ViewerOptions>): Promise<Baseline> {
  const h = harness(options);
  try {
    await h.viewer.load(scene);
    await h.viewer.setEnvironment(STUDIO);
    const { data } = await h.viewer.snapshot(SIZE, SIZE);
    return { pixels: data, bytes: tracker.snapshot(h.devices[0]).bytes };
  } finally {
    h.dispose();
  }
}

/** What every recovery must end with: the same frame and bytes as a fresh viewer, nothing of the old device kept. */
async function expectRecovered(h: Harness, baseline: Baseline): Promise<void> {
  await h.viewer.ready;
  await h.viewer.settled();
  const { data } = await h.viewer.snapshot(SIZE, SIZE);
  const now = h.viewer.device!.device;
  const diff = meanDiff(data, baseline.pixels);
  expect(diff).toBeLessThan(0.5);
  expect(tracker.snapshot(now).bytes).toBe(baseline.bytes);
  for (const old of h.devices.filter((d) => d !== now)) expect(ownership.reachable(h.viewer, old)).toEqual([]);
  expect(h.viewer.state).toBe('ready');
}

const lostOnce = [{ code: 'device-lost', message: expect.any(String), fatal: false }];

describe('DeviceLossStreak: which loss is the second in a row', () => {
  it('recovers from a first loss, stops on one during the recovery or inside the window, recovers after it', () => {
    const streak = new DeviceLossStreak(1000);
    expect(streak.lost(0)).toBe('recover');
    expect(streak.lost(10)).toBe('fatal'); // during the recovery
    streak.reset();
    expect(streak.lost(100)).toBe('recover');
    streak.recovered(200);
    expect(streak.lost(1199)).toBe('fatal'); // 999 ms after coming back
    streak.reset();
    expect(streak.lost(2000)).toBe('recover');
    streak.recovered(2100);
    expect(streak.lost(3100)).toBe('recover'); // a whole window later: a new incident
    expect(() => new DeviceLossStreak(-1)).toThrow(RangeError);
  });
});

describe('the Viewer over a lost device, at every stage', () => {
  let reference: Baseline;
  let studio: Baseline;

  beforeAll(async () => {
    if (!existsSync(SCENE_PATH)) await generateScenes();
    scene = thinnedPly(new Uint8Array(readFileSync(SCENE_PATH)), 4);
    const probe = await createSafariLikeDevice('prototype probe');
    const proto = Object.getPrototypeOf(probe.device) as object;
    probe.device.destroy();
    tracker = installGpuMemoryTracker(proto);
    ownership = trackDeviceOwnership(proto);
    reference = await fresh(REFERENCE);
    studio = await fresh(STUDIO_MODE);
  }, 600_000);

  afterAll(() => {
    ownership?.uninstall();
    tracker?.uninstall();
  });

  it('during parse (the worker still decoding): the load promise follows the reload and resolves', async () => {
    const h = harness(REFERENCE);
    try {
      h.onWorkerLoad = (n) => n === 1 && h.devices[0].destroy();
      const environment = h.viewer.setEnvironment(STUDIO);
      await h.viewer.load(scene);
      await environment;
      expect(h.errors).toEqual(lostOnce);
      expect(h.recoveries).toBe(1);
      expect(h.devices.length).toBe(2);
      await expectRecovered(h, reference);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it('during upload (the splat buffers being made): recovers, the load and setEnvironment settle', async () => {
    const h = harness(REFERENCE);
    try {
      await h.viewer.setEnvironment(STUDIO);
      h.onWorkerLoad = (n) => {
        if (n === 1) destroyAt(h.devices[0], 'createBuffer', (d) => d.label === 'SplatBuffers.records');
      };
      await h.viewer.load(scene);
      expect(h.errors).toEqual(lostOnce);
      await expectRecovered(h, reference);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it.each(['preview', 'final'] as const)(
    'during the studio environment build (%s maps): the environment comes back with the scene',
    async (stage) => {
      const h = harness(STUDIO_MODE);
      try {
        const device = () => h.devices[0];
        h.viewer.on('load', () => {
          if (stage === 'preview' && h.devices.length === 1) destroyAfterNextSubmit(device());
        });
        h.viewer.on('environment-change', ({ quality }) => {
          if (stage === 'final' && quality === 'preview' && h.devices.length === 1) destroyAfterNextSubmit(device());
        });
        const loaded = h.viewer.load(scene);
        const environment = h.viewer.setEnvironment(STUDIO);
        await loaded;
        await environment;
        await h.viewer.ready;
        expect(h.errors).toEqual(lostOnce);
        expect(h.devices.length).toBe(2);
        await expectRecovered(h, studio);
      } finally {
        h.dispose();
      }
    },
    600_000,
  );

  it('mid-frame (between submit and the next frame), with a camera motion running: the camera goes on', async () => {
    const h = harness(REFERENCE);
    try {
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      await h.viewer.ready;
      let t = 1000;
      await frameNow(h.viewer, t);
      h.viewer.setOptions({ cameraOrbit: '60deg 60deg 130%' }); // a smooth approach (interpolation-decay)
      for (let i = 0; i < 3; i++) await frameNow(h.viewer, (t += 16));
      expect(h.viewer.cameraMoving).toBe(true);
      const before = h.viewer.getCameraOrbit().toString();
      const goal = h.viewer.cameraGoal;
      destroyAfterNextSubmit(h.devices[0]);
      await frameNow(h.viewer, (t += 16)).catch(() => null); // its read-back dies with the device
      // The next frame, before the loss is told: drawing on the dead device throws nothing.
      expect(() => h.viewer.tick((t += 16), true)).not.toThrow();
      const atLoss = h.viewer.getCameraOrbit().toString();
      expect(atLoss).not.toBe(before);
      await h.viewer.ready;
      expect(h.devices.length).toBe(2);
      expect(h.errors).toEqual(lostOnce);
      // The reload kept the camera where the motion had it, still headed for its goal (not framed afresh).
      expect(h.viewer.getCameraOrbit().toString()).toBe(atLoss);
      expect(h.viewer.cameraGoal).toEqual(goal);
      expect(h.viewer.cameraMoving).toBe(true);
      h.viewer.setOptions({ cameraOrbit: DEFAULT_OPTIONS.cameraOrbit });
      h.viewer.jumpCameraToGoal();
      // The fresh viewer's frame is drawn in the order sorted for this camera: wait for the re-sort.
      const sorted = new Promise<void>((resolve) => {
        const off = h.viewer.on('invalidate', () => (off(), resolve()));
      });
      h.viewer.tick((t += 16));
      await sorted;
      await expectRecovered(h, reference);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it('during a snapshot (between its submit and its read): the snapshot is of the recovered view', async () => {
    const h = harness(REFERENCE);
    try {
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      await h.viewer.ready;
      await h.viewer.settled();
      destroyAfterNextSubmit(h.devices[0]);
      const { data } = await h.viewer.snapshot(SIZE, SIZE);
      expect(h.devices.length).toBe(2);
      expect(h.errors).toEqual(lostOnce);
      expect(meanDiff(data, reference.pixels)).toBeLessThan(0.5);
      await expectRecovered(h, reference);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it('during a pick (a G-buffer read back): rejects with device-lost, and the same pick works after', async () => {
    const h = harness({ ...REFERENCE, gbuffer: 'precise' });
    try {
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      await h.viewer.ready;
      h.viewer.setDepthNeeded(true);
      await frameNow(h.viewer);
      const hit = await h.viewer.positionAndNormalFromPoint(SIZE / 2, SIZE / 2);
      expect(hit).not.toBeNull();
      const pick = h.viewer.positionAndNormalFromPoint(SIZE / 2, SIZE / 2);
      h.devices[0].destroy();
      await expect(pick).rejects.toMatchObject({ code: 'device-lost' });
      await h.viewer.ready;
      await frameNow(h.viewer);
      const again = await h.viewer.positionAndNormalFromPoint(SIZE / 2, SIZE / 2);
      expect(again).toEqual(hit);
      expect(h.errors).toEqual(lostOnce);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it('twice in a row (the second during the reload): one fatal device-lost, every promise settles; a load retries', async () => {
    const h = harness(REFERENCE);
    try {
      const states: string[] = [];
      h.viewer.on('state', ({ state }) => states.push(state));
      // The first loss while the worker decodes, the second while it decodes again for the reload.
      h.onWorkerLoad = (n) => h.devices[n - 1]?.destroy();
      const loaded = h.viewer.load(scene);
      await expect(loaded).rejects.toMatchObject({ code: 'device-lost' });
      await expect(h.viewer.ready).rejects.toMatchObject({ code: 'device-lost' });
      expect(h.errors.map((e) => [e.code, e.fatal])).toEqual([
        ['device-lost', false],
        ['device-lost', true],
      ]);
      expect(h.recoveries).toBe(1);
      expect(h.viewer.state).toBe('failed');
      expect(states.at(-1)).toBe('failed');

      // The page's "try again": a new load opens a third device and comes back.
      h.onWorkerLoad = () => undefined;
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      expect(h.devices.length).toBe(3);
      await expectRecovered(h, reference);

      // That load started the count over: a loss now (while a new environment builds) is a first one again; a
      // second during its reload rejects the setEnvironment() still waiting for its build.
      h.onWorkerLoad = (n) => n === 4 && h.devices[3].destroy();
      const environment = h.viewer.setEnvironment(PARK);
      h.devices[2].destroy();
      await expect(environment).rejects.toMatchObject({ code: 'device-lost' });
      await expect(h.viewer.ready).rejects.toMatchObject({ code: 'device-lost' });
      expect(h.errors.map((e) => e.fatal)).toEqual([false, true, false, true]);
      expect(h.devices.length).toBe(4);
    } finally {
      h.dispose();
    }
  }, 600_000);

  it('a device lost while it is handed over is not drawn on: the viewer asks again and loads on a new one', async () => {
    let first = true;
    const h = harness(REFERENCE, undefined, async (gpu) => {
      if (first) {
        first = false;
        gpu.device.destroy();
        await gpu.device.lost;
      }
      return gpu;
    });
    try {
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      expect(h.devices.length).toBe(2);
      expect(h.viewer.device?.device).toBe(h.devices[1]);
      expect(h.errors).toEqual([]); // nothing was drawn on it: nothing to report
      await h.viewer.ready;
      const { data } = await h.viewer.snapshot(SIZE, SIZE);
      expect(meanDiff(data, reference.pixels)).toBeLessThan(0.5);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it('a loss with nothing loaded tells nothing; the next load opens a new device', async () => {
    const h = harness(REFERENCE);
    try {
      await h.viewer.load(scene);
      await h.viewer.load(null);
      h.devices[0].destroy();
      await h.devices[0].lost;
      expect(h.errors).toEqual([]);
      expect(h.recoveries).toBe(0);
      expect(h.viewer.state).toBe('idle');
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      expect(h.devices.length).toBe(2);
      await expectRecovered(h, reference);
    } finally {
      h.dispose();
    }
  }, 300_000);

  it('a second loss after the window is a new incident: recovered from again', async () => {
    const h = harness(REFERENCE, 0);
    try {
      await h.viewer.load(scene);
      await h.viewer.setEnvironment(STUDIO);
      await h.viewer.ready;
      for (const n of [0, 1]) {
        const back = new Promise((resolve) => h.viewer.on('load', resolve));
        h.devices[n].destroy();
        await back;
        await expectRecovered(h, reference);
      }
      expect(h.errors).toEqual([...lostOnce, ...lostOnce]);
      expect(h.devices.length).toBe(3);
    } finally {
      h.dispose();
    }
  }, 600_000);
});
