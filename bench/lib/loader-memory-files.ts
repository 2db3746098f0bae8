// The loader bench's per-format memory inputs: one source PLY (the repo's guitar capture, and a small warm-up scene
// cut from it) written in every format the loader reads. splat-transform's CLI writes the formats it writes (compressed
// PLY, SPZ 3 and 4, SOG bundled and unbundled, KHR glTF); this module writes the rest: ASCII PLY, SPZ 2 (with the
// repo's test encoder, tests/helpers/spz-writer.ts), antimatter15's .splat (bench/lib/format-sources.ts) and the compact
// relightable glTF (`relight convert`'s own code). Written once under os.tmpdir()/relight-loader-memory, keyed by a hash
// of the source and the writers, and reused while they are unchanged.
import { createHash } from 'node:crypto';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { findHeaderEnd, parsePlyHeader } from '../../src/loader/ply-header.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { convertFile } from '../../src/cli/convert.ts';
import { writeSpz } from '../../tests/helpers/spz-writer.ts';
import { antimatterSplatBytes } from './format-sources.ts';

export type MemoryFormat =
  | 'ply'
  | 'ply-ascii'
  | 'compressed-ply'
  | 'spz-v2'
  | 'spz-v3'
  | 'spz-v4'
  | 'splat'
  | 'sog'
  | 'sog-meta'
  | 'gltf'
  | 'relight-gltf';

export interface MemoryFormatInfo {
  readonly id: MemoryFormat;
  readonly label: string;
  /** The file's path inside a source's directory. */
  readonly file: string;
  /** An unbundled asset: its sibling files are fetched too (and counted as its bytes). */
  readonly siblings: boolean;
}

export const MEMORY_FORMATS: readonly MemoryFormatInfo[] = [
  { id: 'ply', label: 'PLY (binary)', file: 'scene.ply', siblings: false },
  { id: 'ply-ascii', label: 'PLY (ASCII)', file: 'scene.ascii.ply', siblings: false },
  { id: 'compressed-ply', label: 'compressed PLY', file: 'scene.compressed.ply', siblings: false },
  { id: 'spz-v2', label: 'SPZ v2', file: 'scene.v2.spz', siblings: false },
  { id: 'spz-v3', label: 'SPZ v3', file: 'scene.v3.spz', siblings: false },
  { id: 'spz-v4', label: 'SPZ v4', file: 'scene.spz', siblings: false },
  { id: 'splat', label: '.splat', file: 'scene.splat', siblings: false },
  { id: 'sog', label: 'SOG (zip)', file: 'scene.sog', siblings: false },
  { id: 'sog-meta', label: 'SOG (meta.json + images)', file: 'sog/meta.json', siblings: true },
  { id: 'gltf', label: 'glTF (KHR, .glb)', file: 'scene.glb', siblings: false },
  { id: 'relight-gltf', label: 'compact relightable glTF', file: 'scene.relight.glb', siblings: false },
];

/** Changes whenever what this module writes changes, so older cached files are not reused. */
const WRITER_REVISION = 'loader-memory-1';

export interface MemorySource {
  readonly label: string;
  readonly dir: string;
  readonly splats: number;
}

/** Float properties of an all-float binary little-endian PLY, by name, and the row count. */
function floatColumns(ply: Uint8Array): { names: string[]; rows: number; column: (name: string) => Float32Array } {
  const end = findHeaderEnd(ply);
  const header = parsePlyHeader(ply.subarray(0, end));
  const vertex = header.elements.find((e) => e.name === 'vertex')!;
  const names = vertex.properties.map((p) => p.name);
  if (
    header.format !== 'binary_little_endian' ||
    vertex.properties.some((p) => p.kind === 'list' || p.type !== 'float')
  )
    throw new Error('loader-memory-files: the source must be an all-float binary little-endian PLY');
  const stride = names.length;
  const body = new Float32Array(ply.slice(end, end + vertex.count * stride * 4).buffer);
  return {
    names,
    rows: vertex.count,
    column: (name) => {
      const k = names.indexOf(name);
      const out = new Float32Array(vertex.count);
      for (let i = 0; i < vertex.count; i++) out[i] = k < 0 ? 0 : body[i * stride + k];
      return out;
    },
  };
}

/** The first `rows` splats of an all-float binary PLY, as a PLY of their own. */
function firstRows(ply: Uint8Array, rows: number): Uint8Array {
  const end = findHeaderEnd(ply);
  const header = new TextDecoder('latin1').decode(ply.subarray(0, end));
  const vertex = parsePlyHeader(ply.subarray(0, end)).elements.find((e) => e.name === 'vertex')!;
  const stride = vertex.properties.length * 4;
  const head = new TextEncoder().encode(header.replace(/element vertex \d+/, `element vertex ${rows}`));
  const out = new Uint8Array(head.length + rows * stride);
  out.set(head);
  out.set(ply.subarray(end, end + rows * stride), head.length);
  return out;
}

/** The same splats as an ASCII PLY (each float32 printed in the shortest form that reads back to it). */
function asciiPly(ply: Uint8Array): Uint8Array {
  const { names, rows, column } = floatColumns(ply);
  const columns = names.map(column);
  const lines = [
    'ply',
    'format ascii 1.0',
    `element vertex ${rows}`,
    ...names.map((n) => `property float ${n}`),
    'end_header',
  ];
  for (let i = 0; i < rows; i++) lines.push(columns.map((c) => String(c[i])).join(' '));
  return new TextEncoder().encode(lines.join('\n') + '\n');
}

/** SPZ version 2 (3-byte rotations) of the splats, with the test encoder written from the format's description. */
function spzV2(ply: Uint8Array): Uint8Array {
  const { names, rows, column } = floatColumns(ply);
  const interleave = (cols: string[]) => {
    const data = cols.map(column);
    const out = new Float32Array(rows * cols.length);
    for (let i = 0; i < rows; i++) for (let k = 0; k < cols.length; k++) out[i * cols.length + k] = data[k][i];
    return out;
  };
  const rest = names.filter((n) => n.startsWith('f_rest_')).length;
  const shDegree = rest >= 45 ? 3 : rest >= 24 ? 2 : rest >= 9 ? 1 : 0;
  const restCount = 3 * ((shDegree + 1) ** 2 - 1);
  return writeSpz(
    {
      count: rows,
      shDegree,
      positions: interleave(['x', 'y', 'z']),
      dc: interleave(['f_dc_0', 'f_dc_1', 'f_dc_2']),
      opacities: column('opacity'),
      scales: interleave(['scale_0', 'scale_1', 'scale_2']),
      rotations: interleave(['rot_0', 'rot_1', 'rot_2', 'rot_3']),
      ...(restCount > 0 ? { shRest: interleave(Array.from({ length: restCount }, (_, k) => `f_rest_${k}`)) } : {}),
    },
    { version: 2 },
  );
}

const hash = (...parts: (Uint8Array | string)[]): string => {
  const h = createHash('sha256');
  for (const p of parts) h.update(p);
  return h.digest('hex').slice(0, 16);
};

async function writeSource(root: string, name: string, label: string, ply: Uint8Array): Promise<MemorySource> {
  const base = join(tmpdir(), 'relight-loader-memory');
  const version = JSON.parse(readFileSync(join(root, 'node_modules/@playcanvas/splat-transform/package.json'), 'utf8'))
    .version as string;
  const dir = join(base, `${name}-${hash(ply, version, WRITER_REVISION)}`);
  const splats = floatColumns(ply).rows;
  const done = join(dir, 'done');
  if (existsSync(done)) return { label, dir, splats };
  if (existsSync(base)) {
    for (const entry of readdirSync(base))
      if (entry.startsWith(`${name}-`)) rmSync(join(base, entry), { recursive: true, force: true });
  }
  mkdirSync(join(dir, 'sog'), { recursive: true });
  process.stderr.write(`loader bench: writing ${label} in every format into ${dir} (once)\n`);
  const src = join(dir, 'scene.ply');
  writeFileSync(src, ply);
  const writer = resolve(root, 'node_modules/.bin/splat-transform');
  const splatTransform = (out: string, args: string[] = []) =>
    execFileSync(writer, ['-q', '-w', '-g', 'cpu', src, ...args, join(dir, out)], {
      stdio: ['ignore', 'ignore', 'inherit'],
    });
  for (const info of MEMORY_FORMATS) {
    const out = join(dir, info.file);
    switch (info.id) {
      case 'ply':
        break;
      case 'ply-ascii':
        writeFileSync(out, asciiPly(ply));
        break;
      case 'spz-v2':
        writeFileSync(out, spzV2(ply));
        break;
      case 'spz-v3':
        splatTransform(info.file, ['--spz-version', '3']);
        break;
      case 'splat':
        writeFileSync(out, antimatterSplatBytes(parsePly(ply).cloud));
        break;
      case 'sog':
        // One k-means pass (bench/lib/format-sources.ts says why): the layout and the decoder's work are the same.
        splatTransform(info.file, ['-i', '1']);
        break;
      case 'sog-meta':
        splatTransform(info.file, ['-i', '1']);
        break;
      case 'relight-gltf':
        await convertFile(src, out, { quality: 'high', checkSize: 0 });
        break;
      default:
        splatTransform(info.file);
    }
  }
  writeFileSync(done, '');
  return { label, dir, splats };
}

/** The guitar capture and a 4096-splat warm-up scene cut from it, each in every format of MEMORY_FORMATS. */
export async function prepareMemorySources(root: string, guitarPath: string) {
  const guitar = new Uint8Array(readFileSync(guitarPath));
  return {
    guitar: await writeSource(root, 'guitar', 'guitar.ply (real 3DGS capture, SH0)', guitar),
    warm: await writeSource(root, 'warm', 'warm-up (first 4096 splats of guitar.ply)', firstRows(guitar, 4096)),
  };
}
