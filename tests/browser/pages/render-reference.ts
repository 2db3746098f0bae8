// Page script for tests/browser/render-goldens.test.ts: renders a generated scene (relit, in reference or studio
// mode) or the real 3DGS capture guitar.ply (its captured colour) into the WebGPU canvas with the same core code as
// `relight render` (src/render), on a Safari-like device. Exposes window.renderReference; the test screenshots
// the canvas.
import { uploadSortedScene } from '../../../src/render/scene-upload.ts';
import { SCENES, encodePly } from '../../../scripts/scenes/index.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { RelitRenderer } from '../../../src/render/relit-renderer.ts';
import { ColorRenderer } from '../../../src/render/color-renderer.ts';
import type { SplatRenderer } from '../../../src/render/splat-renderer.ts';
import type { MaterialOverride } from '../../../src/render/shade-uniform.ts';
import type { ToneMap } from '../../../src/render/tonemap.ts';
import { createEquirectTexture } from '../../../src/ibl/equirect-texture.ts';
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import type { Background, DebugView } from '../../../src/render/shade-pass.ts';
import type { PinholeCamera } from '../../../src/render/camera.ts';
import { decodeRgbe } from '../../../src/ibl/rgbe/rgbe-decoder.ts';
import { buildEnvironmentMaps } from '../../../src/ibl/environment.ts';
import type { UpAxis } from '../../../src/format/up-axis.ts';
import { safariLikeDeviceDescriptor } from '../../../src/gpu/safari-like.ts';

export interface RenderRequest {
  /** A generated scene's name, or 'guitar' (tests/fixtures/scenes/guitar.ply, 3DGS). */
  scene: string;
  hdr: string;
  /** Relit scenes only (default reference). */
  mode?: 'reference' | 'studio';
  exposureEv?: number;
  toneMap?: ToneMap;
  materialOverride?: MaterialOverride;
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
    let cloud: SplatCloud;
    if (request.scene === 'guitar') {
      cloud = parsePly(new Uint8Array(await (await fetch('/tests/fixtures/scenes/guitar.ply')).arrayBuffer())).cloud;
    } else {
      const entry = SCENES.find((s) => s.name === request.scene);
      if (!entry) throw new Error(`unknown scene ${request.scene}`);
      cloud = parsePly(encodePly(entry.build())).cloud;
    }
    const camera: PinholeCamera = { ...request.camera, width: canvas.width, height: canvas.height };
    const { splats, visible } = uploadSortedScene(gpu, cloud, camera);
    const sky = request.background === 'environment';
    const hdr = async () => decodeRgbe(new Uint8Array(await (await fetch(`/hdri/${request.hdr}.hdr`)).arrayBuffer()));
    let renderer: SplatRenderer;
    let skyTexture: GPUTexture | null = null;
    if (cloud.kind === 'ref-gaussian') {
      const mode = request.mode ?? 'reference';
      const key = `${request.hdr}/${mode}/${sky}`;
      let maps = mapsCache.get(key);
      if (!maps) {
        maps = buildEnvironmentMaps(gpu, await hdr(), mode, { sky, studio: { baseSize: 64 } });
        mapsCache.set(key, maps);
      }
      renderer = new RelitRenderer(gpu, splats, maps, format);
    } else {
      if (sky) skyTexture = createEquirectTexture(gpu, await hdr());
      renderer = new ColorRenderer(gpu, splats, format, { sky: skyTexture });
    }
    renderer.render({
      camera,
      orientation: { up: request.up, yaw: (request.yawDeg * Math.PI) / 180 },
      settings: {
        view: request.view,
        background: request.background,
        depthFar: 12,
        ...(request.exposureEv !== undefined ? { exposureEv: request.exposureEv } : {}),
        ...(request.toneMap ? { toneMap: request.toneMap } : {}),
        materialOverride: request.materialOverride ?? null,
      },
      orderVersion: 1,
      output: context.getCurrentTexture(),
    });
    await gpu.queue.onSubmittedWorkDone();
    renderer.destroy();
    splats.destroy();
    skyTexture?.destroy();
    return { visible, format };
  },
};
