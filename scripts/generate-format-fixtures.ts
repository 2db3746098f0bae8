/**
 * Writes the splat-format test fixtures (tests/fixtures/formats/) from two source scenes, with
 * @playcanvas/splat-transform (a dev dependency) for every format it writes:
 * - guitar-3k.ply: every 30th splat of the real capture guitar.ply (3DGS, SH0, COLMAP axes: −Y up);
 * - sh3-2k.ply: a seeded synthetic 3DGS scene with degree-3 SH (a squat jar, heavy and dark at its bottom, +Y up).
 * Each becomes .compressed.ply, .spz (version 4, the writer's default, and 3), .sog (zipped) and -sog/meta.json
 * (unzipped), and .glb (KHR_gaussian_splatting); the guitar subset also as .splat, which splat-transform reads but
 * does not write (tests/helpers/splat-writer.ts, rounding as antimatter15's converter does). Run once after changing
 * a source:
 *   node --import tsx scripts/generate-format-fixtures.ts [path/to/guitar.ply]
 * The outputs are committed, so tests never run the writer.
 */
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { mulberry32 } from './scenes/prng.ts';
import { parsePly } from '../src/loader/ply-parser.ts';
import { writeSplat } from '../tests/helpers/splat-writer.ts';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const out = resolve(root, 'tests/fixtures/formats');
const writer = resolve(root, 'node_modules/.bin/splat-transform');

/** Every `stride`-th vertex of a binary little-endian PLY whose vertex element is its only element. */
function subsamplePly(bytes: Uint8Array, stride: number): Uint8Array {
  const text = new TextDecoder('latin1').decode(bytes.subarray(0, 4096));
  const end = text.indexOf('end_header\n') + 'end_header\n'.length;
  const header = text.slice(0, end);
  const count = Number(/element vertex (\d+)/.exec(header)![1]);
  const props = header.split('\n').filter((l) => l.startsWith('property float ')).length;
  if (header.split('\n').some((l) => l.startsWith('property') && !l.startsWith('property float '))) {
    throw new Error('subsamplePly expects float properties only');
  }
  const rowBytes = props * 4;
  const kept = Math.ceil(count / stride);
  const newHeader = header.replace(/element vertex \d+/, `element vertex ${kept}`);
  const head = new TextEncoder().encode(newHeader);
  const result = new Uint8Array(head.length + kept * rowBytes);
  result.set(head);
  for (let k = 0; k < kept; k++) {
    const from = end + k * stride * rowBytes;
    result.set(bytes.subarray(from, from + rowBytes), head.length + k * rowBytes);
  }
  return result;
}

/** A squat jar: a wall of splats around +Y with a dense, dark base, degree-3 SH in every band. */
function syntheticSh3Ply(count: number): Uint8Array {
  const random = mulberry32(0x5a3d);
  const names = ['x', 'y', 'z', 'f_dc_0', 'f_dc_1', 'f_dc_2'];
  for (let i = 0; i < 45; i++) names.push(`f_rest_${i}`);
  names.push('opacity', 'scale_0', 'scale_1', 'scale_2', 'rot_0', 'rot_1', 'rot_2', 'rot_3');
  const header = `ply\nformat binary_little_endian 1.0\nelement vertex ${count}\n${names.map((n) => `property float ${n}`).join('\n')}\nend_header\n`;
  const head = new TextEncoder().encode(header);
  const data = new Float32Array(count * names.length);
  for (let i = 0; i < count; i++) {
    const row = data.subarray(i * names.length, (i + 1) * names.length);
    const base = i < count * 0.35;
    const theta = random() * 2 * Math.PI;
    const h = base ? random() * 0.15 : 0.15 + random() * 0.85;
    const radius = base ? Math.sqrt(random()) * 0.9 : 0.9 + 0.1 * Math.sin(h * 4);
    row[0] = radius * Math.cos(theta);
    row[1] = h;
    row[2] = radius * Math.sin(theta);
    const shade = base ? -1.2 : 0.4;
    for (let c = 0; c < 3; c++) row[3 + c] = shade + (random() - 0.5) * 0.8;
    for (let k = 0; k < 45; k++) row[6 + k] = ((random() - 0.5) * 0.6) / (1 + Math.floor((k % 15) / 3));
    row[51] = -1 + random() * 5;
    for (let s = 0; s < 3; s++) row[52 + s] = -4.5 + random() * 1.5;
    for (let q = 0; q < 4; q++) row[55 + q] = random() * 2 - 1;
  }
  const result = new Uint8Array(head.length + data.byteLength);
  result.set(head);
  result.set(new Uint8Array(data.buffer), head.length);
  return result;
}

function writeFormats(name: string): void {
  const src = resolve(out, `${name}.ply`);
  const run = (...args: string[]) =>
    execFileSync(writer, ['-q', '-w', '-g', 'cpu', src, ...args], { stdio: 'inherit' });
  run(resolve(out, `${name}.compressed.ply`));
  run(resolve(out, `${name}.spz`));
  run('--spz-version', '3', resolve(out, `${name}.v3.spz`));
  run(resolve(out, `${name}.sog`));
  rmSync(resolve(out, `${name}-sog`), { recursive: true, force: true });
  mkdirSync(resolve(out, `${name}-sog`));
  run(resolve(out, `${name}-sog/meta.json`));
  run(resolve(out, `${name}.glb`));
}

const guitar = process.argv[2] ?? resolve(root, 'tests/fixtures/scenes/guitar.ply');
mkdirSync(out, { recursive: true });
writeFileSync(resolve(out, 'guitar-3k.ply'), subsamplePly(new Uint8Array(readFileSync(guitar)), 30));
writeFileSync(resolve(out, 'sh3-2k.ply'), syntheticSh3Ply(2048));
writeFormats('guitar-3k');
writeFileSync(
  resolve(out, 'guitar-3k.splat'),
  writeSplat(parsePly(new Uint8Array(readFileSync(resolve(out, 'guitar-3k.ply')))).cloud),
);
writeFormats('sh3-2k');
