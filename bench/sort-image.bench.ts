// The image difference that sort-order errors cause, on a real capture: guitar.ply drawn by the colour path on the
// GPU with the draw order of each sort (ours in each mode, the peers) against the same frame drawn
// with an exact float64 depth order; PSNR per view (identical frames give ∞).
import { readFileSync, existsSync } from 'node:fs';
import { mat4 } from 'gl-matrix';
import { createSafariLikeDevice, describeGpu } from '../src/node/dawn-node.ts';
import { parsePly } from '../src/loader/ply-parser.ts';
import { packSplats } from '../src/loader/splat-packing.ts';
import { DepthSorter, viewDepth, type SortPrecision } from '../src/loader/depth-sort.ts';
import { SplatBuffers } from '../src/render/splat-buffers.ts';
import { ColorRenderer } from '../src/render/color-renderer.ts';
import { SURFEL_NEAR } from '../src/render/gbuffer-pass.ts';
import { readRgba8Texture } from '../src/gpu/read-rgba8-texture.ts';
import type { PinholeCamera } from '../src/render/camera.ts';
import { fmt, table } from './lib/stats.ts';
import { rgba8Psnr } from './lib/rgba8-psnr.ts';

export interface OrderSource {
  readonly name: string;
  /** Back-to-front indices and how many are drawn. */
  order(
    view: Float32Array,
  ): { indices: Uint32Array; visible: number } | Promise<{ indices: Uint32Array; visible: number }>;
}

export interface SortImageRow {
  readonly sort: string;
  readonly psnrDb: number[];
}

/** `extra` adds peers: each gets the scene's centres and returns an OrderSource (or null when unavailable). */
export async function runSortImageBench(
  guitarPath: string,
  extra: ((centers: Float32Array) => Promise<OrderSource | null>)[],
): Promise<{ markdown: string; json: unknown } | null> {
  if (!existsSync(guitarPath)) return null;
  let device: GPUDevice;
  try {
    ({ device } = await createSafariLikeDevice('bench sort-image'));
  } catch (e) {
    return {
      markdown: `(image difference skipped: no WebGPU adapter: ${e instanceof Error ? e.message.split('\n')[0] : String(e)})`,
      json: { skipped: true },
    };
  }
  try {
    const adapter = await describeGpu();
    const cloud = parsePly(new Uint8Array(readFileSync(guitarPath))).cloud;
    const packed = packSplats(cloud);
    const centers = packed.streams.centers.data;
    const n = packed.count;
    const sorter = new DepthSorter(centers);
    const SIZE = 256;
    const target = [0.08, -2.0, 0.2];
    const cameras: PinholeCamera[] = [
      [1.5, -2.4, 5.5],
      [-4.5, -3.0, 1.0],
      [0.5, -6.5, -3.5],
    ].map((eye) => ({
      eye: eye as [number, number, number],
      target: target as [number, number, number],
      up: [0, -1, 0],
      fovyDeg: 45,
      width: SIZE,
      height: SIZE,
    }));
    const exact: OrderSource = {
      name: 'exact (float64 depth)',
      order: (view) => {
        const depth = new Float64Array(n);
        for (let i = 0; i < n; i++) depth[i] = viewDepth(view, centers[3 * i], centers[3 * i + 1], centers[3 * i + 2]);
        const idx = Array.from({ length: n }, (_, i) => i)
          .filter((i) => depth[i] > SURFEL_NEAR)
          .sort((a, b) => depth[b] - depth[a]);
        return { indices: Uint32Array.from(idx), visible: idx.length };
      },
    };
    const ours = (precision: SortPrecision): OrderSource => ({
      name: `ours ${precision}`,
      order: (view) => {
        const out = new Uint32Array(n);
        const { visible } = sorter.sort(view, precision, out, SURFEL_NEAR);
        return { indices: out, visible };
      },
    });
    const sources = [
      ours('precise'),
      ours('balanced'),
      ours('fast'),
      ...(await Promise.all(extra.map((make) => make(centers)))).filter((s): s is OrderSource => s !== null),
    ];
    const splats = new SplatBuffers(device, {
      kind: packed.kind,
      count: n,
      shDegree: packed.shDegree,
      quantization: packed.quantization,
      records: packed.streams.records.data,
      shRest: packed.streams.shRest?.data ?? null,
    });
    const renderer = new ColorRenderer(device, splats, 'rgba8unorm');
    const output = device.createTexture({
      size: [SIZE, SIZE],
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    let version = 0;
    const draw = async (camera: PinholeCamera, source: OrderSource): Promise<Uint8Array> => {
      const view = mat4.lookAt(new Float32Array(16), camera.eye, camera.target, camera.up) as Float32Array;
      const { indices, visible } = await source.order(view);
      splats.setOrder(indices, visible);
      renderer.render({
        camera,
        orientation: { up: '-y', yaw: 0 },
        settings: { view: 'shaded', background: [1, 1, 1], depthFar: 10 },
        orderVersion: ++version,
        output,
      });
      return readRgba8Texture(device, output);
    };
    const rows: SortImageRow[] = sources.map((s) => ({ sort: s.name, psnrDb: [] as number[] }));
    for (const camera of cameras) {
      const reference = await draw(camera, exact);
      for (let k = 0; k < sources.length; k++)
        rows[k].psnrDb.push(rgba8Psnr(await draw(camera, sources[k]), reference));
    }
    renderer.destroy();
    output.destroy();
    splats.destroy();
    const db = (x: number) => (x === Infinity ? '∞ (identical)' : fmt(x, 1));
    const markdown = [
      `### The image difference order errors cause (guitar.ply, ${n.toLocaleString('en')} splats, ${SIZE}×${SIZE}, colour path on ${adapter})`,
      '',
      'PSNR of the frame drawn with each sort against the same frame drawn with an exact float64 depth order, per view:',
      '',
      table(
        ['sort', ...cameras.map((_, i) => `view ${i + 1} dB`)],
        rows.map((r) => [r.sort, ...r.psnrDb.map(db)]),
      ),
    ].join('\n');
    return {
      markdown,
      json: {
        adapter,
        size: SIZE,
        rows: rows.map((r) => ({ ...r, psnrDb: r.psnrDb.map((x) => (x === Infinity ? null : x)) })),
      },
    };
  } finally {
    device.destroy();
  }
}
