/**
 * Writes the fuzzer's seed corpus (tests/fixtures/fuzz-seeds/<parser>/), small on purpose: mutation fuzzing finds
 * more per second on a few hundred splats or a 48 × 24 picture than on a full capture. The seeds are cut from the
 * repo's corpora (tests/fixtures/formats, tests/fixtures/scenes, tests/fixtures/environments, public/hdri), written
 * by @playcanvas/splat-transform where it writes the format, and by the test writers (tests/helpers) for the rest.
 * The outputs are committed, so a (parser, seed, iteration) triple replays the same input on any machine (a rerun
 * rewrites the zips, gzips and SOGs with new timestamps: commit only the seeds you meant to change):
 *   node --import tsx scripts/fuzz/write-seeds.ts
 */
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { zipSync } from 'fflate';
import { encode as encodePng } from 'fast-png';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { prepareCompactWriter, writeCompactGltf } from '../../src/loader/formats/compact-writer.ts';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../../tests/helpers/ply-writer.ts';
import { writeSplat } from '../../tests/helpers/splat-writer.ts';
import { randomSplats as randomSpzSplats, writeSpz } from '../../tests/helpers/spz-writer.ts';
import { GL, GltfBuilder, meshoptEncoderReady, randomSplats } from '../../tests/helpers/gltf-writer.ts';
import { toRgbe, writeRgbe, type Quad } from '../../tests/helpers/rgbe-writer.ts';
import { writeExr, writeGainMapJpeg, writeWebp } from '../../tests/helpers/environment-writers.ts';
import { FUZZ_SEEDS } from './corpus.ts';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const formats = resolve(root, 'tests/fixtures/formats');
const splatTransform = resolve(root, 'node_modules/.bin/splat-transform');

const put = (parser: string, name: string, bytes: Uint8Array) => {
  mkdirSync(resolve(FUZZ_SEEDS, parser), { recursive: true });
  writeFileSync(resolve(FUZZ_SEEDS, parser, name), bytes);
};

/** Every `stride`-th vertex of a float-only binary little-endian PLY whose vertex element is its only element. */
function subsamplePly(bytes: Uint8Array, keep: number): Uint8Array {
  const text = new TextDecoder('latin1').decode(bytes.subarray(0, 8192));
  const end = text.indexOf('end_header\n') + 'end_header\n'.length;
  const header = text.slice(0, end);
  const count = Number(/element vertex (\d+)/.exec(header)![1]);
  const rowBytes = header.split('\n').filter((l) => l.startsWith('property float ')).length * 4;
  const stride = Math.max(1, Math.floor(count / keep));
  const head = new TextEncoder().encode(header.replace(/element vertex \d+/, `element vertex ${keep}`));
  const out = new Uint8Array(head.length + keep * rowBytes);
  out.set(head);
  for (let k = 0; k < keep; k++) {
    const from = end + k * stride * rowBytes;
    out.set(bytes.subarray(from, from + rowBytes), head.length + k * rowBytes);
  }
  return out;
}

/** A PLY of `n` random rows with the given properties. */
function syntheticPly(
  format: 'ascii' | 'binary_little_endian' | 'binary_big_endian',
  n: number,
  names: string[],
  seed: number,
  options: { crlf?: boolean; comments?: string[]; type?: string } = {},
): Uint8Array {
  const random = rng(seed);
  const rows = Array.from({ length: n }, () => randomRow(names, random).map((v) => Math.round(v * 1000) / 1000));
  return writePly(format, [floatElement(names, rows, options.type ?? 'float')], options);
}

function plySeeds(): { guitar: Uint8Array; sh3: Uint8Array } {
  const guitar = subsamplePly(new Uint8Array(readFileSync(resolve(formats, 'guitar-3k.ply'))), 256);
  const sh3 = subsamplePly(new Uint8Array(readFileSync(resolve(formats, 'sh3-2k.ply'))), 128);
  const scene = subsamplePly(new Uint8Array(readFileSync(resolve(root, 'tests/fixtures/scenes/guitar.ply'))), 192);
  put('ply-binary', 'guitar-256.ply', guitar);
  put('ply-binary', 'sh3-128.ply', sh3);
  put('ply-binary', 'scene-192.ply', scene);
  put(
    'ply-binary',
    'refgaussian-be-64.ply',
    syntheticPly('binary_big_endian', 64, gaussianProperties({ shRest: 9, material: true, scales: 2 }), 11),
  );
  put(
    'ply-binary',
    'surfel-double-48.ply',
    syntheticPly('binary_little_endian', 48, gaussianProperties({ scales: 2 }), 12, { type: 'double' }),
  );
  put('ply-ascii', 'sh1-48.ply', syntheticPly('ascii', 48, gaussianProperties({ shRest: 9 }), 13));
  put(
    'ply-ascii',
    'refgaussian-32.ply',
    syntheticPly('ascii', 32, gaussianProperties({ material: true, scales: 2 }), 14),
  );
  put(
    'ply-ascii',
    'crlf-comments-24.ply',
    syntheticPly('ascii', 24, gaussianProperties(), 15, { crlf: true, comments: ['fuzz seed', 'second comment'] }),
  );
  return { guitar, sh3 };
}

/** splat-transform's writers, from the small PLY seeds: compressed PLY, SPZ 4 and 3, SOG zipped and unzipped, glb. */
function splatTransformSeeds(name: string, ply: Uint8Array): void {
  const dir = mkdtempSync(join(tmpdir(), 'fuzz-seeds-'));
  try {
    const src = join(dir, `${name}.ply`);
    writeFileSync(src, ply);
    const run = (...args: string[]) => execFileSync(splatTransform, ['-q', '-w', '-g', 'cpu', src, ...args]);
    const read = (file: string) => new Uint8Array(readFileSync(join(dir, file)));
    run(join(dir, `${name}.compressed.ply`));
    put('compressed-ply', `${name}.compressed.ply`, read(`${name}.compressed.ply`));
    run(join(dir, `${name}.spz`));
    put('spz', `${name}.v4.spz`, read(`${name}.spz`));
    run('--spz-version', '3', join(dir, `${name}.v3.spz`));
    put('spz', `${name}.v3.spz`, read(`${name}.v3.spz`));
    run(join(dir, `${name}.sog`));
    put('sog', `${name}.sog`, read(`${name}.sog`));
    mkdirSync(join(dir, 'sog'));
    run(join(dir, 'sog/meta.json'));
    const files: Record<string, Uint8Array> = {};
    for (const f of readdirSync(join(dir, 'sog'))) files[f] = read(`sog/${f}`);
    put('sog-meta', `${name}.bundle.zip`, zipSync(files, { level: 0 }));
    run(join(dir, `${name}.glb`));
    put('glb', `${name}.glb`, read(`${name}.glb`));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

async function gltfSeeds(): Promise<void> {
  await meshoptEncoderReady;
  // Quantised accessors, every attribute meshopt-compressed (strides a multiple of 4).
  const meshopt = new GltfBuilder();
  meshopt.useExtension('KHR_mesh_quantization', true); // quantised POSITION
  meshopt.addSplatPrimitive(randomSplats(128, 1, 21), {
    position: { componentType: GL.SHORT, normalized: true, padding: 2, meshopt: true },
    rotation: { componentType: GL.BYTE, normalized: true, meshopt: true },
    scale: { meshopt: true },
    opacity: { componentType: GL.UNSIGNED_BYTE, normalized: true, padding: 3, meshopt: true },
    sh: { meshopt: true },
  });
  put('glb', 'meshopt-128.glb', meshopt.glb());
  // SPZ inside glTF (KHR_gaussian_splatting_compression_spz_2), with a node transform.
  const spz = writeSpz(randomSpzSplats(96, 1, 22), { version: 3 });
  const withSpz = new GltfBuilder();
  const mesh = withSpz.addSpzPrimitive(spz, 96);
  withSpz.scene([withSpz.addNode({ mesh, translation: [1, 2, 3], rotation: [0, Math.SQRT1_2, 0, Math.SQRT1_2] })]);
  put('glb', 'spz-96.glb', withSpz.glb());
  // .gltf: one with a data: URI, one with an external buffer (a bundle of the JSON and its .bin).
  const plain = new GltfBuilder();
  plain.addSplatPrimitive(randomSplats(96, 2, 23), { color0: true });
  const dataUri = plain.gltf('data-uri');
  put('gltf', 'data-uri-96.bundle.zip', zipSync({ 'scene.gltf': dataUri.json }, { level: 0 }));
  const external = plain.gltf('external', 'splats.bin');
  put(
    'gltf',
    'external-96.bundle.zip',
    zipSync({ 'scene.gltf': external.json, 'splats.bin': external.files.get('splats.bin')! }, { level: 0 }),
  );
}

async function compactSeeds(): Promise<void> {
  await prepareCompactWriter();
  const sh1 = syntheticPly(
    'binary_little_endian',
    160,
    gaussianProperties({ shRest: 9, material: true, scales: 2 }),
    31,
  );
  const sh0 = syntheticPly('binary_little_endian', 96, gaussianProperties({ material: true, scales: 2 }), 32);
  put('compact', 'ref-sh1-160-high.glb', writeCompactGltf(parsePly(sh1).cloud, { quality: 'high' }));
  put('compact', 'ref-sh0-96-low.glb', writeCompactGltf(parsePly(sh0).cloud, { quality: 'low', upAxis: 'z' }));
}

function splatSeeds(guitar: Uint8Array): void {
  put('splat', 'guitar-256.splat', writeSplat(parsePly(guitar).cloud));
  put('spz', 'random-96.v2.spz', writeSpz(randomSpzSplats(96, 2, 41), { version: 2 }));
}

/** 48 × 24 crops of each public HDRI, re-encoded: new RLE, flat and old-style RLE scanlines. */
function rgbeSeeds(): void {
  const hdri = resolve(root, 'public/hdri');
  const names = readdirSync(hdri).filter((f) => f.endsWith('.hdr'));
  const encodings = ['rle', 'flat', 'old-rle'] as const;
  names.forEach((file, i) => {
    const image = decodeRgbe(new Uint8Array(readFileSync(resolve(hdri, file))));
    const w = 48,
      h = 24;
    const x0 = Math.floor(image.width / 3),
      y0 = Math.floor(image.height / 3);
    const scanlines: Quad[][] = [];
    for (let y = 0; y < h; y++) {
      const line: Quad[] = [];
      for (let x = 0; x < w; x++) {
        const at = ((y0 + y) * image.width + x0 + x) * 3;
        line.push(toRgbe(image.data[at], image.data[at + 1], image.data[at + 2]));
      }
      scanlines.push(line);
    }
    const encoding = encodings[i % encodings.length];
    const headerLines = i % 2 ? ['FORMAT=32-bit_rle_rgbe', 'EXPOSURE=1.0'] : ['FORMAT=32-bit_rle_rgbe'];
    const resolution = i % 4 === 3 ? `+Y ${h} +X ${w}` : `-Y ${h} +X ${w}`;
    put(
      'rgbe',
      `${file.replace('.hdr', '')}-48x24-${encoding}.hdr`,
      writeRgbe({ resolution, scanlines, encoding, headerLines }),
    );
  });
}

async function environmentSeeds(): Promise<void> {
  const env = resolve(root, 'tests/fixtures/environments');
  const copy = (parser: string, file: string) => put(parser, file, new Uint8Array(readFileSync(resolve(env, file))));
  copy('exr', 'sky.exr');
  copy('gainmap', 'sky-gainmap.jpg');
  copy('ldr', 'sky.png');
  copy('ldr', 'sky.jpg');
  copy('ldr', 'sky.webp');
  const w = 16,
    h = 8;
  const random = rng(51);
  const values = Float32Array.from({ length: w * h }, () => random() * 4);
  const channels = ['B', 'G', 'R'].map((name, c) => ({
    name,
    type: c === 0 ? ('float' as const) : ('half' as const),
    values: values.map((v) => v * (c + 1)),
  }));
  for (const compression of ['none', 'rle', 'zips', 'zip', 'piz'] as const) {
    put('exr', `16x8-${compression}.exr`, writeExr(w, h, channels, compression));
  }
  const hdr = Float32Array.from({ length: w * h * 3 }, () => random() * 6);
  put(
    'gainmap',
    '16x8.jpg',
    writeGainMapJpeg(hdr, w, h, {
      gainMapMin: 0,
      gainMapMax: 2.5,
      gamma: 1,
      offsetSdr: 1 / 64,
      offsetHdr: 1 / 64,
      hdrCapacityMin: 0,
      hdrCapacityMax: 2.5,
    }),
  );
  const rgba = Uint8Array.from({ length: w * h * 4 }, (_, i) => (i % 4 === 3 ? 255 : Math.floor(random() * 256)));
  put('ldr', '16x8-lossless.webp', await writeWebp(w, h, rgba, true));
  put(
    'ldr',
    '16x8-16bit.png',
    encodePng({
      width: w,
      height: h,
      depth: 16,
      channels: 3,
      data: Uint16Array.from({ length: w * h * 3 }, () => Math.floor(random() * 65536)),
    }),
  );
}

rmSync(FUZZ_SEEDS, { recursive: true, force: true });
const { guitar, sh3 } = plySeeds();
splatTransformSeeds('guitar-256', guitar);
splatTransformSeeds('sh3-128', sh3);
splatSeeds(guitar);
await gltfSeeds();
await compactSeeds();
rgbeSeeds();
await environmentSeeds();
