// Page script for bench/draw.bench.ts: guitar.ply drawn in one headless Chromium by our colour path, our relit path
// (the same splats as surfels, see bench/lib/surfels-from-3dgs.ts) and PlayCanvas's WebGPU gsplat renderer, at the
// same size and view. Each frame is timed from its first command to `onSubmittedWorkDone` of its device; the
// bench alternates renderers frame by frame, so they share the machine's state. Exposes window.drawBench.
import * as pc from 'playcanvas';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { ColorRenderer } from '../../src/render/color-renderer.ts';
import { RelitRenderer } from '../../src/render/relit-renderer.ts';
import type { SplatRenderer } from '../../src/render/splat-renderer.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { buildEnvironmentMaps } from '../../src/ibl/environment.ts';
import type { ShadingMode } from '../../src/ibl/environment.ts';
import { safariLikeDeviceDescriptor } from '../../src/gpu/safari-like.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { surfelsFrom3dgs } from '../lib/surfels-from-3dgs.ts';
import { rgba8Psnr } from '../lib/rgba8-psnr.ts';
import { installGpuByteCounter, liveGpuBytes, unknownGpuFormats } from './gpu-bytes.ts';

installGpuByteCounter();

export type DrawRenderer =
  | 'ours colour'
  | 'ours relit studio'
  | 'ours relit reference'
  | 'ours relit studio, compact'
  | 'ours relit reference, compact'
  | 'playcanvas';

export interface DrawSetup {
  readonly scene: string;
  readonly width: number;
  readonly height: number;
  readonly camera: Omit<PinholeCamera, 'width' | 'height'>;
}

export interface DrawSetupResult {
  readonly splats: number;
  readonly visible: number;
  readonly adapter: string;
  readonly playcanvas: { version: string; unified: boolean; deviceType: string };
  /**
   * GPU bytes the scene added on each device (buffers + textures created and not destroyed): ours, the uploaded
   * splats (records, SH, order); PlayCanvas, everything loading and drawing the splats added after an empty frame
   * (its splat textures, sort and work buffers), so neither counts the canvas or frame targets.
   */
  readonly sceneGpuBytes: { oursColour: number; oursRelit: number; playcanvas: number };
  readonly unknownFormats: string[];
}

export interface DrawBenchApi {
  setup(s: DrawSetup): Promise<DrawSetupResult>;
  /** Draws one full frame of `which` (every pass, nothing kept from the last frame) and returns its wall time in ms. */
  frame(which: DrawRenderer): Promise<number>;
  /**
   * PSNR (dB, over the 8-bit RGB of every pixel) of `which`'s frame against `reference`'s, both drawn into a
   * texture of the canvas's size and format: what a cheaper variant of a path costs in the picture.
   */
  psnr(which: DrawRenderer, reference: DrawRenderer): Promise<number>;
  /** Shows only `which`'s canvas (for a screenshot). */
  show(which: 'ours' | 'playcanvas'): void;
}

declare global {
  interface Window {
    drawBench?: DrawBenchApi;
  }
}

let ours: {
  device: GPUDevice;
  context: GPUCanvasContext;
  format: GPUTextureFormat;
  renderers: Map<DrawRenderer, SplatRenderer>;
  camera: PinholeCamera;
} | null = null;
let playcanvas: { app: pc.AppBase; device: GPUDevice } | null = null;
let orderVersion = 0;

async function ourDevice(): Promise<{ device: GPUDevice; adapter: string }> {
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new Error('no WebGPU adapter');
  const info = adapter.info;
  return {
    device: await adapter.requestDevice(safariLikeDeviceDescriptor('draw bench')),
    adapter: `${info.vendor} ${info.architecture} ${info.device} ${info.description}`.trim(),
  };
}

async function setupPlayCanvas(
  s: DrawSetup,
  canvas: HTMLCanvasElement,
): Promise<{ unified: boolean; deviceType: string; sceneBytes: number }> {
  canvas.width = s.width;
  canvas.height = s.height;
  canvas.style.width = `${s.width}px`;
  canvas.style.height = `${s.height}px`;
  const graphicsDevice = await pc.createGraphicsDevice(canvas, {
    deviceTypes: ['webgpu'],
    antialias: false,
    alpha: false,
  });
  const app = new pc.Application(canvas, { graphicsDevice });
  app.setCanvasFillMode(pc.FILLMODE_NONE, s.width, s.height);
  app.setCanvasResolution(pc.RESOLUTION_FIXED, s.width, s.height);
  const camera = new pc.Entity('camera');
  camera.addComponent('camera', {
    clearColor: new pc.Color(1, 1, 1, 1),
    fov: s.camera.fovyDeg,
    nearClip: 0.01,
    farClip: 1000,
  });
  camera.setPosition(...(s.camera.eye as [number, number, number]));
  camera.lookAt(
    new pc.Vec3(...(s.camera.target as [number, number, number])),
    new pc.Vec3(...(s.camera.up as [number, number, number])),
  );
  app.root.addChild(camera);
  const device = (graphicsDevice as unknown as { wgpu: GPUDevice }).wgpu;
  // An empty frame first: what it allocates (frame targets, default resources) is not the scene's.
  app.update(0);
  app.render();
  await device.queue.onSubmittedWorkDone();
  const emptyBytes = liveGpuBytes(device);
  const asset = new pc.Asset('scene', 'gsplat', { url: s.scene });
  app.assets.add(asset);
  await new Promise<void>((resolve, reject) => {
    asset.once('load', () => resolve());
    asset.once('error', (e: unknown) => reject(new Error(`PlayCanvas could not load ${s.scene}: ${String(e)}`)));
    app.assets.load(asset);
  });
  const entity = new pc.Entity('splats');
  entity.addComponent('gsplat', { asset });
  app.root.addChild(entity);
  // Not app.start(): frames are driven one by one below. The release build reports no sort event, so draw until the
  // picture is not blank and has stayed the same for three frames (its sort worker has answered and nothing moves).
  const probe = new OffscreenCanvas(s.width, s.height).getContext('2d', { willReadFrequently: true })!;
  let last = '',
    same = 0;
  for (let i = 0; i < 400 && same < 3; i++) {
    app.update(0);
    app.render();
    await device.queue.onSubmittedWorkDone();
    await new Promise((r) => setTimeout(r, 100));
    probe.drawImage(canvas, 0, 0);
    const pixels = probe.getImageData(0, 0, s.width, s.height).data;
    let sum = 0,
      blank = true;
    for (let p = 0; p < pixels.length; p += 4) {
      sum = (sum * 31 + pixels[p] + 7 * pixels[p + 1] + 13 * pixels[p + 2]) % 1_000_000_007;
      if (pixels[p] < 250 || pixels[p + 1] < 250 || pixels[p + 2] < 250) blank = false;
    }
    const key = blank ? '' : String(sum);
    same = key && key === last ? same + 1 : 0;
    last = key;
  }
  if (same < 3) throw new Error('PlayCanvas never drew a settled, non-blank frame');
  playcanvas = { app, device };
  return {
    unified: (entity.gsplat as unknown as { unified: boolean }).unified,
    deviceType: graphicsDevice.deviceType,
    sceneBytes: liveGpuBytes(device) - emptyBytes,
  };
}

async function environment(device: GPUDevice, mode: ShadingMode) {
  const image = decodeRgbe(new Uint8Array(await (await fetch('/hdri/park.hdr')).arrayBuffer()));
  // The studio maps at 128² like bench render: the shading pass's cost does not depend on their size.
  return buildEnvironmentMaps(device, image, mode, { studio: { baseSize: 128 } });
}

window.drawBench = {
  async setup(s) {
    const { device, adapter } = await ourDevice();
    const canvas = document.getElementById('ours') as HTMLCanvasElement;
    canvas.width = s.width;
    canvas.height = s.height;
    canvas.style.width = `${s.width}px`;
    canvas.style.height = `${s.height}px`;
    const context = canvas.getContext('webgpu')!;
    const format = navigator.gpu.getPreferredCanvasFormat();
    context.configure({ device, format, alphaMode: 'opaque' });
    const cloud: SplatCloud = parsePly(new Uint8Array(await (await fetch(s.scene)).arrayBuffer())).cloud;
    const camera: PinholeCamera = { ...s.camera, width: s.width, height: s.height };
    const bytes0 = liveGpuBytes(device);
    const colour = uploadSortedScene(device, cloud, camera);
    const bytes1 = liveGpuBytes(device);
    const surfels = uploadSortedScene(device, surfelsFrom3dgs(cloud, { reflectance: 0.3, roughness: 0.4 }), camera);
    const bytes2 = liveGpuBytes(device);
    const studio = await environment(device, 'studio'),
      reference = await environment(device, 'reference');
    const renderers = new Map<DrawRenderer, SplatRenderer>([
      ['ours colour', new ColorRenderer(device, colour.splats, format, { sky: null })],
      ['ours relit studio', new RelitRenderer(device, surfels.splats, studio, format)],
      ['ours relit reference', new RelitRenderer(device, surfels.splats, reference, format)],
      ['ours relit studio, compact', new RelitRenderer(device, surfels.splats, studio, format, { gbuffer: 'compact' })],
      [
        'ours relit reference, compact',
        new RelitRenderer(device, surfels.splats, reference, format, { gbuffer: 'compact' }),
      ],
    ]);
    await device.queue.onSubmittedWorkDone();
    ours = { device, context, format, renderers, camera };
    const { sceneBytes, ...pcInfo } = await setupPlayCanvas(
      s,
      document.getElementById('playcanvas') as HTMLCanvasElement,
    );
    return {
      splats: cloud.count,
      visible: colour.visible,
      adapter,
      playcanvas: { version: pc.version, ...pcInfo },
      sceneGpuBytes: { oursColour: bytes1 - bytes0, oursRelit: bytes2 - bytes1, playcanvas: sceneBytes },
      unknownFormats: unknownGpuFormats(),
    };
  },

  async frame(which) {
    if (which === 'playcanvas') {
      if (!playcanvas) throw new Error('setup() first');
      const t0 = performance.now();
      playcanvas.app.update(0);
      playcanvas.app.render();
      await playcanvas.device.queue.onSubmittedWorkDone();
      return performance.now() - t0;
    }
    if (!ours) throw new Error('setup() first');
    const renderer = ours.renderers.get(which);
    if (!renderer) throw new Error(`unknown renderer ${which}`);
    const t0 = performance.now();
    // A new order version re-runs the G-buffer as a camera move would (the order itself is the one uploaded).
    const submitted = renderer.render({
      camera: ours.camera,
      orientation: { up: '-y', yaw: 0 },
      orderVersion: ++orderVersion,
      output: ours.context.getCurrentTexture(),
      settings: { view: 'shaded', background: [1, 1, 1], depthFar: 20 },
    });
    if (!submitted || renderer.plan.kept.length > 0) throw new Error(`${which} did not draw a full frame`);
    await ours.device.queue.onSubmittedWorkDone();
    return performance.now() - t0;
  },

  async psnr(which, reference) {
    if (!ours) throw new Error('setup() first');
    const { device, camera } = ours;
    const pictures: Uint8Array[] = [];
    for (const r of [which, reference]) {
      const renderer = ours.renderers.get(r);
      if (!renderer) throw new Error(`unknown renderer ${r}`);
      const output = device.createTexture({
        size: [camera.width, camera.height],
        format: ours.format,
        usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
      });
      renderer.render({
        camera,
        orientation: { up: '-y', yaw: 0 },
        orderVersion: ++orderVersion,
        output,
        settings: { view: 'shaded', background: [1, 1, 1], depthFar: 20 },
      });
      pictures.push(await readRgba8Texture(device, output));
      output.destroy();
    }
    return rgba8Psnr(pictures[0], pictures[1]);
  },

  show(which) {
    for (const id of ['ours', 'playcanvas'])
      (document.getElementById(id) as HTMLCanvasElement).style.display = id === which ? 'block' : 'none';
  },
};
