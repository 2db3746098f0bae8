// The page of tests/browser/element-gpu-faults.test.ts. Before the element asks for its device, the test says how
// the device differs from SwiftShader's: the `limits` it reports (smaller, as Safari's or a phone's, to test the
// budget; or larger than the real ones, so that the viewer's own checks pass and the real device rejects the work),
// and buffers whose size is raised past the real maxBufferSize (a genuine WebGPU validation error, through the
// viewer's own upload path). The device stays the real GPUDevice: only its instance's `limits` and `createBuffer`
// are shadowed, so the canvas and every WebGPU call still take it.
import { writeRgbe, type Quad } from '../../helpers/rgbe-writer.ts';
import type { RelightViewerElement } from '../../../src/ui/index.ts';

export interface DeviceChanges {
  /** Limits the device reports in place of its own. */
  readonly limits?: Readonly<Record<string, number>>;
  /** Labels of buffers created with a size past the real maxBufferSize. */
  readonly oversize?: readonly string[];
}

export interface RecordedEvent {
  readonly type: string;
  readonly detail: unknown;
}

declare global {
  interface Window {
    gpuFaults: {
      /** Sets how the next device differs; then loads the element module. */
      setup(changes: DeviceChanges): Promise<void>;
      /** A viewer with these attributes; its load, error, environment-change and render-suspect events are recorded in order. */
      make(attributes: Record<string, string>): RelightViewerElement;
      events: RecordedEvent[];
      /** Resolves with the first event of `type` recorded from now (or already recorded, with `past`). */
      next(type: string, past?: boolean): Promise<RecordedEvent>;
      /** The device the element asked for (after its first load began). */
      device: GPUDevice | null;
      /** An object URL of an .hdr of `width` × `height` grey pixels. */
      hdrUrl(width: number, height: number): string;
      /** The element's message over the view. */
      message(el: RelightViewerElement): { hidden: boolean; text: string };
    };
  }
}

let changes: DeviceChanges = {};

const requestDevice = GPUAdapter.prototype.requestDevice;
GPUAdapter.prototype.requestDevice = async function (this: GPUAdapter, descriptor?: GPUDeviceDescriptor) {
  const device = await requestDevice.call(this, descriptor);
  const realMaxBufferSize = device.limits.maxBufferSize;
  if (changes.limits) {
    const limits: Record<string, number> = {};
    for (const key in device.limits) limits[key] = (device.limits as unknown as Record<string, number>)[key];
    Object.defineProperty(device, 'limits', { value: Object.freeze({ ...limits, ...changes.limits }) });
  }
  const oversize = changes.oversize ?? [];
  if (oversize.length > 0) {
    const create = device.createBuffer.bind(device);
    device.createBuffer = (d: GPUBufferDescriptor) =>
      create(oversize.includes(d.label ?? '') && !d.mappedAtCreation ? { ...d, size: realMaxBufferSize * 4 } : d);
  }
  window.gpuFaults.device = device;
  return device;
};

const RECORDED = ['load', 'error', 'environment-change', 'render-suspect'] as const;

window.gpuFaults = {
  async setup(next) {
    changes = next;
    await import('../../../src/ui/index.ts');
  },
  events: [],
  make(attributes) {
    const el = document.createElement('relight-viewer');
    for (const type of RECORDED)
      el.addEventListener(type, (e) => window.gpuFaults.events.push({ type, detail: (e as CustomEvent).detail }));
    for (const [name, value] of Object.entries(attributes)) el.setAttribute(name, value);
    document.body.append(el);
    return el;
  },
  next(type, past = false) {
    const from = past ? 0 : window.gpuFaults.events.length;
    return new Promise((resolve) => {
      const poll = () => {
        const hit = window.gpuFaults.events.slice(from).find((e) => e.type === type);
        if (hit) resolve(hit);
        else setTimeout(poll, 20);
      };
      poll();
    });
  },
  device: null,
  hdrUrl(width, height) {
    const grey: Quad = [128, 128, 128, 128];
    const row = Array.from({ length: width }, () => grey);
    const bytes = writeRgbe({
      resolution: `-Y ${height} +X ${width}`,
      scanlines: Array.from({ length: height }, () => row),
      encoding: 'flat',
    });
    return URL.createObjectURL(new Blob([new Uint8Array(bytes)]));
  },
  message(el) {
    const m = el.shadowRoot!.querySelector('[part=message]') as HTMLElement;
    return { hidden: m.hidden === true, text: m.textContent ?? '' };
  },
};
