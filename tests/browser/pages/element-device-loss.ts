// The page of tests/browser/element-device-loss.test.ts. Before the element makes its device, it installs the GPU
// memory tracker (tests/support/gpu-memory-tracker.ts) and the device-ownership walk (tests/support/device-reach.ts)
// on GPUDevice.prototype, and records every device the page opens. `window.loss` is the test's hook: it reaches the
// shared device (the last one opened) and destroys it at a chosen stage, and reports what the element holds.
import { installGpuMemoryTracker, type GpuMemorySnapshot } from '../../support/gpu-memory-tracker.ts';
import { trackDeviceOwnership } from '../../support/device-reach.ts';

const tracker = installGpuMemoryTracker(GPUDevice.prototype);
const ownership = trackDeviceOwnership(GPUDevice.prototype);
const devices: GPUDevice[] = [];
const requestDevice = GPUAdapter.prototype.requestDevice;
GPUAdapter.prototype.requestDevice = async function (this: GPUAdapter, descriptor?: GPUDeviceDescriptor) {
  const device = await requestDevice.call(this, descriptor);
  devices.push(device);
  onDevice?.(device, devices.length);
  return device;
};
let onDevice: ((device: GPUDevice, count: number) => void) | null = null;
/** When each device was destroyed (performance.now()): the recovery time runs from there to the next load event. */
const destroyedAt: number[] = [];
const destroy = GPUDevice.prototype.destroy;
GPUDevice.prototype.destroy = function (this: GPUDevice) {
  destroyedAt.push(performance.now());
  destroy.call(this);
};

/** One-shot traps on the prototypes: the first call that `when` accepts destroys that device. */
const submit = GPUQueue.prototype.submit;
let submitTrap: ((queue: GPUQueue) => GPUDevice | null) | null = null;
GPUQueue.prototype.submit = function (this: GPUQueue, buffers: Iterable<GPUCommandBuffer>) {
  submit.call(this, buffers);
  const device = submitTrap?.(this) ?? null;
  if (device) {
    submitTrap = null;
    device.destroy();
  }
};
const createBuffer = GPUDevice.prototype.createBuffer;
let bufferTrap: string | null = null;
GPUDevice.prototype.createBuffer = function (this: GPUDevice, descriptor: GPUBufferDescriptor) {
  if (bufferTrap !== null && descriptor.label === bufferTrap) {
    bufferTrap = null;
    this.destroy();
  }
  return createBuffer.call(this, descriptor);
};

type Viewer = HTMLElement & {
  ready: Promise<void>;
  renderFrame(): Promise<void>;
  reload(): Promise<void>;
  toBlob(options?: { mimeType?: string }): Promise<Blob>;
  positionAndNormalFromPoint(x: number, y: number): Promise<{ position: { x: number; y: number; z: number } } | null>;
  jumpCameraToGoal(): void;
  getCameraOrbit(): { theta: number; phi: number; radius: number };
};

interface ErrorEventDetail {
  type: string;
  code: string;
  message: string;
}

const errors: ErrorEventDetail[] = [];
/** The message and poster a task after each error event. */
const whileLost: { message: string | null; poster: boolean }[] = [];
const loads: number[] = [];
let viewer: Viewer | null = null;

const current = (): GPUDevice => devices[devices.length - 1]!;

const loss = {
  /** Adds the viewer with these attributes (and streamingPreview off: the scene arrives whole). */
  async open(attributes: Record<string, string>): Promise<void> {
    const { RelightViewerElement } = await import('../../../src/ui/index.ts');
    RelightViewerElement.streamingPreview = false;
    const v = document.createElement('relight-viewer') as unknown as Viewer;
    v.id = 'viewer';
    v.addEventListener('error', (e) => {
      errors.push({ ...(e as unknown as CustomEvent<ErrorEventDetail>).detail });
      // What the shopper sees while the view comes back (read a task later, once the element has shown it).
      setTimeout(() => {
        const root = v.shadowRoot!;
        const message = root.querySelector('.message') as HTMLElement;
        whileLost.push({
          message: message.hidden ? null : message.textContent,
          poster: !(root.querySelector('.slot.poster') as HTMLElement).hidden,
        });
      });
    });
    v.addEventListener('load', () => loads.push(performance.now()));
    for (const [k, value] of Object.entries({ 'interaction-prompt': 'none', loading: 'eager', ...attributes }))
      v.setAttribute(k, value);
    document.body.append(v);
    viewer = v;
  },
  get viewer(): Viewer {
    return viewer!;
  },
  /** Destroys the shared device now. */
  destroyNow(): void {
    current().destroy();
  },
  /** Destroys the device right after its next queue.submit (work on its way, not yet done). */
  destroyAfterNextSubmit(): void {
    const device = current();
    submitTrap = (queue) => (queue === device.queue ? device : null);
  },
  /** Destroys the device that makes the next buffer labelled `label` (the splat upload: 'SplatBuffers.records'). */
  destroyAtBuffer(label: string): void {
    bufferTrap = label;
  },
  /** Destroys the device right after the first submit that follows the element's next `type` event. */
  destroyAfterSubmitFollowing(type: string): void {
    viewer!.addEventListener(type, () => loss.destroyAfterNextSubmit(), { once: true });
  },
  /** Destroys the device at the element's next `type` event. */
  destroyAtEvent(type: string): void {
    viewer!.addEventListener(type, () => current().destroy(), { once: true });
  },
  /** Destroys the `n`-th device the page opens right after its first submit. */
  destroyDeviceWhenOpened(n: number): void {
    onDevice = (device, count) => {
      if (count !== n) return;
      onDevice = null;
      submitTrap = (queue) => (queue === device.queue ? device : null);
    };
  },
  /** Resolves at the element's next `load` event. */
  nextLoad(): Promise<number> {
    return new Promise((resolve) => viewer!.addEventListener('load', () => resolve(performance.now()), { once: true }));
  },
  /** ms from the last device destroyed to the load event after it (null before both). */
  recoveryMs(): number | null {
    const lost = destroyedAt.at(-1);
    // The last: a loss during upload can be told after the dead device's scene sent its load event.
    const back = loads.filter((t) => lost !== undefined && t > lost).at(-1);
    return lost === undefined || back === undefined ? null : back - lost;
  },
  state(): {
    devices: number;
    errors: ErrorEventDetail[];
    loads: number;
    message: string | null;
    /** The poster layer is up (over an empty canvas). */
    poster: boolean;
    memory: GpuMemorySnapshot;
    /** Paths from the element to objects made by a device other than the current one. */
    oldReached: string[];
    whileLost: { message: string | null; poster: boolean }[];
  } {
    const root = viewer!.shadowRoot!;
    const message = root.querySelector('.message') as HTMLElement;
    const now = current();
    return {
      devices: devices.length,
      errors: [...errors],
      loads: loads.length,
      message: message.hidden ? null : message.textContent,
      poster: !(root.querySelector('.slot.poster') as HTMLElement).hidden,
      memory: tracker.snapshot(now),
      oldReached: devices.filter((d) => d !== now).flatMap((d) => ownership.reachable(viewer!, d)),
      whileLost: [...whileLost],
    };
  },
  now: () => performance.now(),
};

declare global {
  interface Window {
    loss: typeof loss;
  }
}
window.loss = loss;
