// Reference-mode frame cost: GPU time per pass (timestamp queries where the adapter has them, else wall time per
// pass) and GPU bytes per splat and per pixel, for 100k and 1M Ref-Gaussian surfels at 1920×1080.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createSafariLikeDevice, describeGpu } from '../src/gpu/dawn-node.ts';
import { decodeRgbe } from '../src/ibl/rgbe-decoder.ts';
import { buildEnvironmentMaps, destroyEnvironmentMaps } from '../src/ibl/environment.ts';
import { environmentRotation } from '../src/ibl/environment-rotation.ts';
import { packSplats } from '../src/loader/splat-packing.ts';
import { DepthSorter } from '../src/loader/depth-sort.ts';
import { bytesPerSplat } from '../src/loader/splat-layout.ts';
import { SplatBuffers } from '../src/render/splat-buffers.ts';
import { GBUFFER_FORMAT, GBufferPass, SURFEL_NEAR } from '../src/render/gbuffer-pass.ts';
import { ReferenceShadePass } from '../src/render/shade-pass.ts';
import { cameraMatrices, type PinholeCamera } from '../src/render/camera.ts';
import { timeStages } from '../src/gpu/stage-timer.ts';
import { syntheticSurfelCloud } from './lib/synthetic-cloud.ts';
import { fmt, table } from './lib/stats.ts';

export interface RenderBenchOptions {
  readonly root: string;
  readonly counts: readonly number[];
  readonly width: number;
  readonly height: number;
  readonly repeats: number;
}

interface Row {
  splats: number;
  width: number;
  height: number;
  visible: number;
  gbufferMs: number;
  shadeMs: number;
  bytesPerSplat: number;
  bytesPerPixel: number;
}

export async function runRenderBench(o: RenderBenchOptions): Promise<{ markdown: string; json: { adapter: string; timing: string; rows: Row[] } }> {
  const { device } = await createSafariLikeDevice('bench render', { timestamps: true });
  const adapter = await describeGpu();
  const rows: Row[] = [];
  let timing = '';
  try {
    const image = decodeRgbe(new Uint8Array(readFileSync(join(o.root, 'public/hdri/park.hdr'))));
    const maps = buildEnvironmentMaps(device, image, 'reference');
    if (maps.mode !== 'reference') throw new Error('reference maps expected');
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING;
    const gbuffer = Array.from({ length: 4 }, (_, i) => device.createTexture({ label: `bench.gbuffer${i}`, size: [o.width, o.height], format: GBUFFER_FORMAT, usage }));
    const output = device.createTexture({ label: 'bench.output', size: [o.width, o.height], format: 'rgba8unorm', usage: GPUTextureUsage.RENDER_ATTACHMENT });
    const views = gbuffer.map((t) => t.createView());
    const shade = new ReferenceShadePass(device, 'rgba8unorm');
    const camera: PinholeCamera = { eye: [0.4, 0.5, 2.6], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 45, width: o.width, height: o.height };
    const m = cameraMatrices(camera, 0.01, 1e4);
    for (const n of o.counts) {
      const cloud = syntheticSurfelCloud(n);
      const packed = packSplats(cloud);
      const splats = new SplatBuffers(device, {
        kind: packed.kind, count: packed.count, shDegree: packed.shDegree, quantization: packed.quantization,
        records: packed.streams.records.data, shRest: null,
      });
      const order = new Uint32Array(n);
      const { visible } = new DepthSorter(packed.streams.centers.data).sort(m.view, 'precise', order, SURFEL_NEAR);
      splats.setOrder(order, visible);
      const pass = new GBufferPass(device, splats);
      const frame = { viewProjection: m.viewProjection, view: m.view, cameraPosition: camera.eye as [number, number, number], width: o.width, height: o.height, depthFar: 10, focal: m.focal };
      const times = await timeStages(device, [
        { name: 'gbuffer', encode: (e, tw) => pass.encode(e, views, frame, tw) },
        {
          name: 'shade',
          encode: (e, tw) => shade.encode(e, output.createView(), { gbuffer: views, environment: maps.environment.view, brdfLut: maps.brdfLut }, {
            view: m.view, cameraPosition: camera.eye as [number, number, number], focal: m.focal, width: o.width, height: o.height,
            environmentRotation: environmentRotation({ up: 'y', yaw: 0 }), background: [1, 1, 1],
          }, 'shaded', tw),
        },
      ], o.repeats);
      timing = times.method;
      rows.push({
        splats: n, width: o.width, height: o.height, visible, gbufferMs: times.ms[0], shadeMs: times.ms[1],
        // Record + the order index; no SH stream at degree 0.
        bytesPerSplat: bytesPerSplat(packed.kind, packed.shDegree) + 4,
        // Four rgba16float G-buffer targets + the 8-bit output.
        bytesPerPixel: 4 * 8 + 4,
      });
      pass.destroy();
      splats.destroy();
    }
    shade.destroy();
    gbuffer.forEach((t) => t.destroy());
    output.destroy();
    destroyEnvironmentMaps(maps);
  } finally {
    device.destroy();
  }
  const markdown = `Adapter ${adapter}; GPU times by ${timing} (median of ${o.repeats}).\n\n` + table(
    ['splats', 'visible', 'size', 'G-buffer ms', 'shade + sky ms', 'frame ms', 'GPU B/splat', 'GPU B/pixel'],
    rows.map((r) => [r.splats.toLocaleString('en'), r.visible.toLocaleString('en'), `${r.width}×${r.height}`, fmt(r.gbufferMs), fmt(r.shadeMs), fmt(r.gbufferMs + r.shadeMs), r.bytesPerSplat, r.bytesPerPixel]),
  );
  return { markdown, json: { adapter, timing, rows } };
}
