// The compact relightable glTF (src/loader/formats/compact-writer.ts, docs/COMPACT-FORMAT.md) on product.ply, at SH0
// and an SH3 variant, per quality preset: bytes per splat on the wire, the relit PSNR of the file as the loader reads
// it back against the full PLY, and the time to decode it per splat against today's PLY parse of the same scene.
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { MeshoptDecoder } from 'meshoptimizer/decoder';
import {
  checkCameras,
  compareCheckImages,
  loadCheckEnvironments,
  parseBytes,
  renderCheckImages,
  withCheckDevice,
  type PsnrCell,
} from '../src/cli/convert.ts';
import {
  COMPACT_QUALITIES,
  compactFrameRotation,
  encodeCompactGltf,
  prepareCompactWriter,
  type CompactQuality,
} from '../src/loader/formats/compact-writer.ts';
import { findHeaderEnd } from '../src/loader/ply-header.ts';
import { parsePly } from '../src/loader/ply-parser.ts';
import type { SplatCloud } from '../src/loader/splat-cloud.ts';
import { guessUpAxis } from '../src/loader/up-axis.ts';
import { COLUMN, FLOATS_PER_SPLAT } from '../scripts/scenes/scene.ts';
import { mulberry32 } from '../scripts/scenes/prng.ts';
import { fmt, spread, summarize, table, timeRuns, type Sample } from './lib/stats.ts';

export interface CompactBenchOptions {
  readonly root: string;
  readonly runs: number;
  /** Side of the comparison renders (SwiftShader without a GPU: keep it small); 0 skips them. */
  readonly checkSize: number;
}

interface Row {
  scene: string;
  quality: CompactQuality;
  splats: number;
  plyBytesPerSplat: number;
  bytesPerSplat: number;
  attributeBytesPerSplat: Record<string, number>;
  encodeMs: Sample;
  /** The .glb through the loader's entry point (detection, glTF reader, meshopt, SplatCloudBuilder). */
  decodeMs: Sample;
  /** EXT_meshopt_compression alone: every buffer view through MeshoptDecoder.decodeGltfBuffer. */
  meshoptMs: Sample;
  /** parsePly of the scene's PLY, the same run. */
  plyParseMs: Sample;
  /** Whether the reader returned the scene's kind (the material attributes decoded). */
  materialRead: boolean;
  psnr: PsnrCell[];
}

/**
 * product.ply with view-dependent colour in every SH band (it ships with zero f_rest): per coefficient and channel a
 * smooth spatial wave (wavelength 0.4 m) of amplitude 0.15, 0.08, 0.04 for bands 1, 2, 3, 30 % of it replaced by
 * per-splat noise. Written into the PLY bytes, so the PLY parse and the render reference read the same scene.
 */
export function withSh3(ply: Uint8Array): Uint8Array {
  const out = ply.slice();
  const end = findHeaderEnd(out);
  const view = new DataView(out.buffer, end);
  const n = Math.floor((out.length - end) / (FLOATS_PER_SPLAT * 4));
  const random = mulberry32(7);
  const amplitude = [0, 0.15, 0.08, 0.04];
  const waves = Array.from({ length: 45 }, () => {
    const d = [random() - 0.5, random() - 0.5, random() - 0.5];
    const k = (2 * Math.PI) / 0.4 / Math.hypot(d[0], d[1], d[2]);
    return { k: d.map((v) => v * k), phase: random() * 2 * Math.PI };
  });
  const x = COLUMN.x,
    rest = COLUMN.f_rest_0;
  for (let i = 0; i < n; i++) {
    const row = i * FLOATS_PER_SPLAT * 4;
    const p = [0, 1, 2].map((a) => view.getFloat32(row + (x + a) * 4, true));
    for (let c = 0; c < 3; c++) {
      for (let k = 0; k < 15; k++) {
        const w = waves[c * 15 + k];
        const band = k < 3 ? 1 : k < 8 ? 2 : 3;
        const smooth = Math.sin(w.k[0] * p[0] + w.k[1] * p[1] + w.k[2] * p[2] + w.phase);
        const value = amplitude[band] * (0.7 * smooth + 0.3 * (random() * 2 - 1));
        view.setFloat32(row + (rest + c * 15 + k) * 4, value, true); // f_rest is channel-major: c·15 + k
      }
    }
  }
  return out;
}

/** Every buffer view of a compact .glb through the meshopt decoder: the codec's share of the decode. */
function meshoptOnly(decoder: typeof MeshoptDecoder, glb: Uint8Array): void {
  const view = new DataView(glb.buffer, glb.byteOffset, glb.byteLength);
  const jsonEnd = 20 + view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(glb.subarray(20, jsonEnd)));
  const bin = glb.subarray(jsonEnd + 8);
  for (const bufferView of json.bufferViews) {
    const m = bufferView.extensions.EXT_meshopt_compression;
    const source = bin.subarray(m.byteOffset, m.byteOffset + m.byteLength);
    decoder.decodeGltfBuffer(new Uint8Array(bufferView.byteLength), m.count, m.byteStride, source, m.mode, m.filter);
  }
}

/**
 * The PLY parse and the .glb decode timed in alternation, run by run, so that load from other processes on the
 * machine falls on both alike (their ratio is the figure the goal reads).
 */
async function timeAlternating(
  ply: () => unknown,
  glb: () => Promise<unknown>,
  runs: number,
): Promise<{ ply: Sample; glb: Sample }> {
  ply();
  await glb();
  const a: number[] = [],
    b: number[] = [];
  for (let i = 0; i < runs; i++) {
    let t0 = performance.now();
    ply();
    a.push(performance.now() - t0);
    t0 = performance.now();
    await glb();
    b.push(performance.now() - t0);
  }
  return { ply: summarize(a), glb: summarize(b) };
}

export async function runCompactBench(options: CompactBenchOptions) {
  const path = join(options.root, 'public/scenes/product.ply');
  if (!existsSync(path)) throw new Error(`compact bench: ${path} is missing; run \`npm run scenes\` first`);
  await Promise.all([prepareCompactWriter(), MeshoptDecoder.ready]);
  const product = new Uint8Array(readFileSync(path));
  const scenes = [
    { name: 'product.ply SH0', ply: product, maxShDegree: 0 },
    { name: 'product.ply SH3 variant', ply: withSh3(product), maxShDegree: 3 },
  ];
  const environments = options.checkSize > 0 ? await loadCheckEnvironments() : [];
  const rows: Row[] = [];
  for (const scene of scenes) {
    const full: SplatCloud = parsePly(scene.ply).cloud;
    const cloud: SplatCloud = scene.maxShDegree === 0 ? { ...full, shDegree: 0, shRest: null } : full;
    const up = guessUpAxis(cloud).axis;
    const files = COMPACT_QUALITIES.map((quality) => ({
      quality,
      encoding: encodeCompactGltf(cloud, { quality, upAxis: up }),
    }));
    const decoded: { quality: CompactQuality; cloud: SplatCloud; upAxis: 'y' | '-y' | 'z' }[] = [];
    for (const { quality, encoding } of files) {
      const encodeMs = timeRuns(
        () => {
          encodeCompactGltf(cloud, { quality, upAxis: up });
        },
        Math.min(options.runs, 3),
      );
      const timed = await timeAlternating(
        () => parsePly(scene.ply),
        () => parseBytes(encoding.bytes),
        options.runs,
      );
      const decodeMs = timed.glb,
        plyParseMs = timed.ply;
      const meshoptMs = timeRuns(() => meshoptOnly(MeshoptDecoder, encoding.bytes), options.runs);
      const readBack = await parseBytes(encoding.bytes);
      const materialRead = readBack.cloud.kind === cloud.kind;
      if (materialRead) decoded.push({ quality, cloud: readBack.cloud, upAxis: readBack.upAxis ?? 'y' });
      rows.push({
        scene: scene.name,
        quality,
        splats: cloud.count,
        plyBytesPerSplat: scene.ply.length / cloud.count,
        bytesPerSplat: encoding.bytes.length / cloud.count,
        attributeBytesPerSplat: Object.fromEntries(
          Object.entries(encoding.attributeBytes).map(([k, v]) => [k, v / cloud.count]),
        ),
        encodeMs,
        decodeMs,
        meshoptMs,
        plyParseMs,
        materialRead,
        psnr: [],
      });
    }
    if (options.checkSize > 0 && decoded.length > 0) {
      const views = checkCameras(cloud, up, options.checkSize);
      await withCheckDevice(async (device) => {
        const reference = await renderCheckImages(device, cloud, up, views, environments, null);
        for (const d of decoded) {
          const frame = compactFrameRotation(up);
          const images = await renderCheckImages(device, d.cloud, d.upAxis, views, environments, frame);
          const row = rows.find((r) => r.scene === scene.name && r.quality === d.quality)!;
          row.psnr = compareCheckImages(reference, images);
        }
      });
    }
  }

  const worst = (r: Row) => (r.psnr.length ? Math.min(...r.psnr.map((c) => c.psnr)) : NaN);
  const mean = (r: Row) => (r.psnr.length ? r.psnr.reduce((s, c) => s + c.psnr, 0) / r.psnr.length : NaN);
  const perSplatUs = (s: Sample, n: number) => fmt((s.median * 1000) / n, 2);
  const short = (k: string) =>
    k.replace(/^.*:/, '').replace('SH_DEGREE_0_COEF_0', 'SH0').replace('SH_REST', 'SH1–3').toLowerCase();
  const psnrCell = (r: Row) => {
    if (r.psnr.length) return `${fmt(worst(r), 1)} / ${fmt(mean(r), 1)}`;
    return r.materialRead ? 'skipped' : '— (the reader dropped the material)';
  };
  const size = `${options.checkSize}×${options.checkSize}`;
  const markdown = [
    `### Bytes per splat on the wire and relit PSNR against the full PLY (${size}, 3 views × ` +
      `${environments.map((e) => e.name).join(' and ')}, reference mode, RGBA over the pixels either image covers)`,
    '',
    table(
      ['scene', 'quality', 'splats', 'PLY B/splat', '.glb B/splat', 'per attribute B/splat', 'relit PSNR worst / mean'],
      rows.map((r) => [
        r.scene,
        r.quality,
        r.splats,
        fmt(r.plyBytesPerSplat, 0),
        fmt(r.bytesPerSplat, 2),
        Object.entries(r.attributeBytesPerSplat)
          .map(([k, v]) => `${short(k)} ${fmt(v, 2)}`)
          .join(', '),
        psnrCell(r),
      ]),
    ),
    '',
    `### Decode against the PLY parse (${options.runs} runs each after one warm-up, alternating; median (min–max) ms, µs per splat)`,
    '',
    table(
      [
        'scene',
        'quality',
        'encode ms',
        '.glb decode ms',
        '.glb µs/splat',
        'of which meshopt µs/splat',
        'parsePly ms',
        'parsePly µs/splat',
        'PLY time ÷ .glb time',
      ],
      rows.map((r) => [
        r.scene,
        r.quality,
        spread(r.encodeMs, 0),
        spread(r.decodeMs, 1),
        perSplatUs(r.decodeMs, r.splats),
        perSplatUs(r.meshoptMs, r.splats),
        spread(r.plyParseMs, 1),
        perSplatUs(r.plyParseMs, r.splats),
        fmt(r.plyParseMs.median / r.decodeMs.median, 2),
      ]),
    ),
    '',
    'Decode is the loader entry point (parseSource: detection, the glTF reader, EXT_meshopt_compression through the ' +
      'meshoptimizer WebAssembly decoder, SplatCloudBuilder); the PLY side is parsePly into the same builder.',
  ].join('\n');
  return { markdown, json: { options, rows } };
}
