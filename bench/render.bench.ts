// Frame cost per path: GPU time per pass (timestamp queries where the adapter has them, else wall time per pass)
// and GPU bytes per splat and per pixel at 1920×1080: the relit path (surfel G-buffer, reference and studio shading)
// on 100k and 1M Ref-Gaussian surfels, the colour path (EWA G-buffer + composite) on the same shell as 3D Gaussians,
// and the real capture tests/fixtures/scenes/guitar.ply.
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createSafariLikeDevice, describeGpu } from '../src/node/dawn-node.ts';
import { decodeRgbe } from '../src/ibl/rgbe/rgbe-decoder.ts';
import { buildEnvironmentMaps, destroyEnvironmentMaps } from '../src/ibl/environment.ts';
import { environmentRotation } from '../src/ibl/environment-rotation.ts';
import { packSplats } from '../src/loader/splat-packing.ts';
import { DepthSorter } from '../src/loader/depth-sort.ts';
import { bytesPerSplat } from '../src/format/splat-layout.ts';
import { SplatBuffers } from '../src/render/splat-buffers.ts';
import {
  GBUFFER_FORMATS,
  GBUFFER_LAYOUT_FORMATS,
  GBUFFER_LAYOUTS,
  GBufferPass,
  MATERIAL_TARGETS,
  SURFEL_NEAR,
  type GBufferLayout,
} from '../src/render/gbuffer-pass.ts';
import { ReferenceShadePass } from '../src/render/shade-pass.ts';
import { StudioShadePass } from '../src/render/studio-shade-pass.ts';
import { CompositePass } from '../src/render/composite-pass.ts';
import { parsePly } from '../src/loader/ply-parser.ts';
import type { SplatCloud } from '../src/loader/splat-cloud.ts';
import { cameraMatrices, type PinholeCamera } from '../src/render/camera.ts';
import { timeStages } from '../src/gpu/stage-timer.ts';
import { syntheticGaussianCloud, syntheticSurfelCloud } from './lib/synthetic-cloud.ts';
import { fmt, table } from './lib/stats.ts';

export interface RenderBenchOptions {
  readonly root: string;
  readonly counts: readonly number[];
  readonly width: number;
  readonly height: number;
  readonly repeats: number;
}

interface Row {
  scene: string;
  path: string;
  splats: number;
  width: number;
  height: number;
  visible: number;
  gbufferMs: number;
  shadeMs: number;
  /** The studio shading pass on the same G-buffer (relit rows). */
  studioShadeMs: number | null;
  bytesPerSplat: number;
  bytesPerPixel: number;
}

/** Uploads a sorted cloud for `camera`. */
function upload(device: GPUDevice, cloud: SplatCloud, view: Float32Array) {
  const packed = packSplats(cloud);
  const splats = new SplatBuffers(device, {
    kind: packed.kind,
    count: packed.count,
    shDegree: packed.shDegree,
    quantization: packed.quantization,
    records: packed.streams.records.data,
    shRest: packed.streams.shRest?.data ?? null,
  });
  const order = new Uint32Array(packed.count);
  const { visible } = new DepthSorter(packed.streams.centers.data).sort(view, 'precise', order, SURFEL_NEAR);
  splats.setOrder(order, visible);
  // Record + SH stream + the order index.
  const bytes = bytesPerSplat(packed.kind, packed.shDegree) + 4;
  return { splats, visible, bytes };
}

export async function runRenderBench(
  o: RenderBenchOptions,
): Promise<{ markdown: string; json: { adapter: string; timing: string; rows: Row[] } }> {
  const { device } = await createSafariLikeDevice('bench render', { timestamps: true });
  const adapter = await describeGpu();
  const rows: Row[] = [];
  let timing = '';
  try {
    const image = decodeRgbe(new Uint8Array(readFileSync(join(o.root, 'public/hdri/park.hdr'))));
    const maps = buildEnvironmentMaps(device, image, 'reference');
    const studio = buildEnvironmentMaps(device, image, 'studio', { studio: { baseSize: 128 } });
    if (maps.mode !== 'reference' || studio.mode !== 'studio') throw new Error('maps of both modes expected');
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING;
    // Per G-buffer layout: its four targets and both shading passes reading them.
    const targetsOf = (layout: GBufferLayout) =>
      MATERIAL_TARGETS.map((t) =>
        device.createTexture({
          label: `bench.gbuffer.${layout}.${t}`,
          size: [o.width, o.height],
          format: GBUFFER_LAYOUT_FORMATS[layout][t],
          usage,
        }),
      );
    const layouts = new Map(
      GBUFFER_LAYOUTS.map((layout) => {
        const textures = targetsOf(layout);
        return [
          layout,
          {
            textures,
            views: textures.map((t) => t.createView()),
            shade: new ReferenceShadePass(device, 'rgba8unorm', layout),
            studioShade: new StudioShadePass(device, 'rgba8unorm', layout),
          },
        ];
      }),
    );
    const colourTarget = device.createTexture({
      label: 'bench.colour',
      size: [o.width, o.height],
      format: GBUFFER_FORMATS.base,
      usage,
    });
    const output = device.createTexture({
      label: 'bench.output',
      size: [o.width, o.height],
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT,
    });
    const composite = new CompositePass(device, 'rgba8unorm');
    const colourView = colourTarget.createView();
    const shellCamera: PinholeCamera = {
      eye: [0.4, 0.5, 2.6],
      target: [0, 0, 0],
      up: [0, 1, 0],
      fovyDeg: 45,
      width: o.width,
      height: o.height,
    };
    const guitarCamera: PinholeCamera = {
      eye: [1.5, -2.4, 5.5],
      target: [0.08, -2.0, 0.2],
      up: [0, -1, 0],
      fovyDeg: 45,
      width: o.width,
      height: o.height,
    };
    const head = (camera: PinholeCamera, m: ReturnType<typeof cameraMatrices>) => ({
      view: m.view,
      cameraPosition: camera.eye,
      focal: m.focal,
      width: o.width,
      height: o.height,
      environmentRotation: environmentRotation({ up: 'y', yaw: 0 }),
    });
    const frameOf = (camera: PinholeCamera, m: ReturnType<typeof cameraMatrices>) => ({
      viewProjection: m.viewProjection,
      view: m.view,
      cameraPosition: camera.eye,
      width: o.width,
      height: o.height,
      depthFar: 10,
      focal: m.focal,
    });

    const relit = async (scene: string, cloud: SplatCloud, camera: PinholeCamera, layout: GBufferLayout) => {
      const m = cameraMatrices(camera, 0.01, 1e4);
      const { splats, visible, bytes } = upload(device, cloud, m.view);
      const pass = new GBufferPass(device, splats, layout);
      const { views, shade, studioShade } = layouts.get(layout)!;
      const times = await timeStages(
        device,
        [
          { name: 'gbuffer', encode: (e, tw) => pass.encode(e, views, frameOf(camera, m), tw) },
          {
            name: 'shade',
            encode: (e, tw) =>
              shade.encode(
                e,
                output.createView(),
                { gbuffer: views, environment: maps.environment.atlas.view, brdfLut: maps.brdfLut },
                { ...head(camera, m), background: [1, 1, 1] },
                'shaded',
                tw,
              ),
          },
          {
            name: 'studio shade',
            encode: (e, tw) =>
              studioShade.encode(
                e,
                output.createView(),
                { gbuffer: views, environment: studio.environment, brdfLut: studio.brdfLut },
                {
                  ...head(camera, m),
                  background: [1, 1, 1],
                  exposureEv: 0,
                  intensity: 1,
                  toneMap: 'neutral',
                },
                'shaded',
                tw,
              ),
          },
        ],
        o.repeats,
      );
      timing = times.method;
      // The four G-buffer targets (gbuffer-pass.ts: 2 × 8 + 2 × 4 B precise, 4 × 4 B compact) + the 8-bit output.
      const bytesPerPixel = MATERIAL_TARGETS.reduce(
        (sum, t) => sum + (GBUFFER_LAYOUT_FORMATS[layout][t] === 'rgba16float' ? 8 : 4),
        4,
      );
      rows.push({
        scene,
        path: `relit (${layout})`,
        splats: cloud.count,
        width: o.width,
        height: o.height,
        visible,
        gbufferMs: times.ms[0],
        shadeMs: times.ms[1],
        studioShadeMs: times.ms[2],
        bytesPerSplat: bytes,
        bytesPerPixel,
      });
      pass.destroy();
      splats.destroy();
    };
    const colour = async (scene: string, cloud: SplatCloud, camera: PinholeCamera) => {
      const m = cameraMatrices(camera, 0.01, 1e4);
      const { splats, visible, bytes } = upload(device, cloud, m.view);
      const pass = new GBufferPass(device, splats);
      const times = await timeStages(
        device,
        [
          { name: 'gbuffer', encode: (e, tw) => pass.encode(e, [colourView], frameOf(camera, m), tw) },
          {
            name: 'composite',
            encode: (e, tw) =>
              composite.encode(
                e,
                output.createView(),
                { color: colourView },
                { ...head(camera, m), background: [1, 1, 1] },
                'shaded',
                tw,
              ),
          },
        ],
        o.repeats,
      );
      timing = times.method;
      // One rgba16float colour target + the 8-bit output.
      rows.push({
        scene,
        path: `colour (${cloud.kind})`,
        splats: cloud.count,
        width: o.width,
        height: o.height,
        visible,
        gbufferMs: times.ms[0],
        shadeMs: times.ms[1],
        studioShadeMs: null,
        bytesPerSplat: bytes,
        bytesPerPixel: 8 + 4,
      });
      pass.destroy();
      splats.destroy();
    };

    for (const n of o.counts) {
      const surfels = syntheticSurfelCloud(n);
      for (const layout of GBUFFER_LAYOUTS) await relit('shell (Ref-Gaussian)', surfels, shellCamera, layout);
      await colour('shell (3DGS)', syntheticGaussianCloud(n), shellCamera);
    }
    const guitarPath = join(o.root, 'tests', 'fixtures', 'scenes', 'guitar.ply');
    if (existsSync(guitarPath))
      await colour('guitar.ply', parsePly(new Uint8Array(readFileSync(guitarPath))).cloud, guitarCamera);
    for (const l of layouts.values()) {
      l.shade.destroy();
      l.studioShade.destroy();
      l.textures.forEach((t) => t.destroy());
    }
    composite.destroy();
    colourTarget.destroy();
    output.destroy();
    destroyEnvironmentMaps(maps);
    destroyEnvironmentMaps(studio);
  } finally {
    device.destroy();
  }
  const markdown =
    `Adapter ${adapter}; GPU times by ${timing} (median of ${o.repeats}). "shade" is the reference shading (relit) or the colour composite; "frame" = G-buffer + shade.\n\n` +
    table(
      [
        'scene',
        'path',
        'splats',
        'visible',
        'size',
        'G-buffer ms',
        'shade + sky ms',
        'studio shade ms',
        'frame ms',
        'GPU B/splat',
        'GPU B/pixel',
      ],
      rows.map((r) => [
        r.scene,
        r.path,
        r.splats.toLocaleString('en'),
        r.visible.toLocaleString('en'),
        `${r.width}×${r.height}`,
        fmt(r.gbufferMs),
        fmt(r.shadeMs),
        r.studioShadeMs === null ? '–' : fmt(r.studioShadeMs),
        fmt(r.gbufferMs + r.shadeMs),
        r.bytesPerSplat,
        r.bytesPerPixel,
      ]),
    );
  return { markdown, json: { adapter, timing, rows } };
}
