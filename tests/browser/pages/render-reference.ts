// Page script for tests/browser/render-goldens.test.ts: renders a generated scene in reference mode into the WebGPU
// canvas with the same core code as `relight render` (src/render), on a Safari-like device. Exposes
// window.renderReference; the test screenshots the canvas.
import { uploadSortedScene } from '../../../src/render/scene-upload.ts';
import { SCENES, encodePly } from '../../../scripts/scenes/index.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { RelitRenderer } from '../../../src/render/relit-renderer.ts';
import type { Background, DebugView } from '../../../src/render/shade-pass.ts';
import type { PinholeCamera } from '../../../src/render/camera.ts';
import { decodeRgbe } from '../../../src/ibl/rgbe-decoder.ts';
import { buildEnvironmentMaps } from '../../../src/ibl/environment.ts';
import type { UpAxis } from '../../../src/loader/up-axis.ts';
import { safariLikeDeviceDescriptor } from '../../../src/gpu/safari-like.ts';

export interface RenderRequest {
  scene: string;
  hdr: string;
  view: DebugView;
  up: UpAxis;
  yawDeg: number;
  background: Background;
  camera: Omit<PinholeCamera, 'width' | 'height'>;
}

export interface RenderReferenceApi {
  render(request: RenderRequest): Promise<{ visible: number; format: GPUTextureFormat }>;
}

declare global {
  interface Window {
    renderReference?: RenderReferenceApi;
  }
}

let devicePromise: Promise<GPUDevice> | null = null;
/** Environment maps per (HDR, sky): one build per map for the whole test file. */
const mapsCache = new Map<string, ReturnType<typeof buildEnvironmentMaps>>();
async function device(): Promise<GPUDevice> {
  devicePromise ??= (async () => {
    const adapter = await navigator.gpu.requestAdapter();
    if (!adapter) throw new Error('no WebGPU adapter');
    return adapter.requestDevice(safariLikeDeviceDescriptor('render-reference page'));
  })();
  return devicePromise;
}

window.renderReference = {
  async render(request) {
    const gpu = await device();
    const canvas = document.getElementById('c') as HTMLCanvasElement;
    const context = canvas.getContext('webgpu')!;
    const format = navigator.gpu.getPreferredCanvasFormat();
    context.configure({ device: gpu, format, alphaMode: 'opaque' });
    const entry = SCENES.find((s) => s.name === request.scene);
    if (!entry) throw new Error(`unknown scene ${request.scene}`);
    const { cloud } = parsePly(encodePly(entry.build()));
    const camera: PinholeCamera = { ...request.camera, width: canvas.width, height: canvas.height };
    const { splats, visible } = uploadSortedScene(gpu, cloud, camera);
    const key = `${request.hdr}/${request.background === 'environment'}`;
    let maps = mapsCache.get(key);
    if (!maps) {
      const bytes = new Uint8Array(await (await fetch(`/hdri/${request.hdr}.hdr`)).arrayBuffer());
      maps = buildEnvironmentMaps(gpu, decodeRgbe(bytes), 'reference', { sky: request.background === 'environment' });
      mapsCache.set(key, maps);
    }
    if (maps.mode !== 'reference') throw new Error('reference maps expected');
    const renderer = new RelitRenderer(gpu, splats, maps, format);
    renderer.render({
      camera,
      orientation: { up: request.up, yaw: (request.yawDeg * Math.PI) / 180 },
      settings: { view: request.view, background: request.background, depthFar: 12 },
      orderVersion: 1,
      output: context.getCurrentTexture(),
    });
    await gpu.queue.onSubmittedWorkDone();
    renderer.destroy();
    splats.destroy();
    return { visible, format };
  },
};
