// The formats bench's input files: each source scene written in every format the repo reads, by
// @playcanvas/splat-transform's CLI where it writes the format and by a small writer here for antimatter15's `.splat`
// (which it reads but does not write). Written once into a directory under os.tmpdir() named by a hash of the source
// and the writer, and reused while both are unchanged: the SOG writer's k-means is slow on a CPU.
import { createHash } from 'node:crypto';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { BENCH_FORMATS, type BenchFormat } from './format-peers.ts';
import { propertyNames } from './synthetic-ply.ts';

export interface FormatFile {
  readonly format: BenchFormat;
  readonly path: string;
  readonly bytes: number;
}

export interface FormatSource {
  /** Short name, the cache directory's prefix. */
  readonly name: string;
  /** For the tables. */
  readonly label: string;
  readonly splats: number;
  readonly shDegree: number;
  readonly files: readonly FormatFile[];
  /** Whether the files came from an earlier run's directory. */
  readonly reused: boolean;
  readonly dir: string;
}

/**
 * What the SOG writer is told beyond its defaults: one k-means iteration for the SH palette instead of 10. The
 * palette's size and the image sizes do not depend on it, so neither do the file's layout or its decoder's work; only
 * how well the palette fits. Its CPU k-means searches a k-d tree of 65,536 centroids in 45 dimensions for every splat
 * of a large SH3 scene, which prunes little: each iteration is most of a full run's time.
 */
const SOG_ARGS = ['-i', '1'];

/** Changes whenever what this module writes changes, so older cached files are not reused. */
const WRITER_REVISION = 'formats-bench-1';

/** File name suffix per format (what splat-transform picks its writer by). */
const SUFFIX: Readonly<Record<BenchFormat, string>> = {
  ply: '.ply',
  'compressed-ply': '.compressed.ply',
  spz: '.spz',
  'spz-v3': '.v3.spz',
  splat: '.splat',
  sog: '.sog',
  glb: '.glb',
};

/**
 * A 3DGS scene with SH degree 3 as a capture holds one: centres on a noisy sphere shell (an object), colour and
 * view-dependent colour smooth across the surface (a sinusoid of position per coefficient, SH bands falling off)
 * with a little per-splat noise, so neighbours look alike as they do in real scenes and the entropy-coded formats
 * see realistic redundancy; log-scales around −4.5, random rotations, opacity logits in ±3. INRIA's property order
 * (with its zero normals), 248 bytes per splat. Seeded: the same bytes every run.
 */
export function syntheticSh3Ply(count: number, seed: number): Uint8Array {
  const names = propertyNames('3dgs'); // INRIA's order, SH3
  const header = new TextEncoder().encode(
    `ply\nformat binary_little_endian 1.0\ncomment synthetic SH3 3DGS scene (formats bench)\nelement vertex ${count}\n` +
      names.map((n) => `property float ${n}\n`).join('') +
      'end_header\n',
  );
  const random = mulberry32(seed);
  // One wave per colour coefficient (3 DC + 45 rest): frequency vector and phase.
  const waves = Array.from({ length: 48 }, () => ({
    k: [0, 0, 0].map(() => (random() * 2 - 1) * 3),
    phase: random() * 2 * Math.PI,
  }));
  const stride = names.length;
  const body = new Float32Array(count * stride);
  for (let i = 0; i < count; i++) {
    const o = i * stride;
    const u = random() * 2 - 1,
      phi = random() * 2 * Math.PI,
      r = 1 + 0.05 * (random() - 0.5);
    const s = Math.sqrt(1 - u * u);
    const x = r * s * Math.cos(phi),
      y = r * u,
      z = r * s * Math.sin(phi);
    body[o] = x;
    body[o + 1] = y;
    body[o + 2] = z;
    const wave = (c: number) => Math.sin(waves[c].k[0] * x + waves[c].k[1] * y + waves[c].k[2] * z + waves[c].phase);
    for (let c = 0; c < 3; c++) body[o + 6 + c] = 1.5 * wave(c) + (random() - 0.5) * 0.2;
    for (let k = 0; k < 45; k++) {
      // Channel-major f_rest: coefficient k % 15 of channel ⌊k / 15⌋; bands 1, 2, 3 hold 3, 5, 7 coefficients.
      const j = k % 15,
        band = j < 3 ? 1 : j < 8 ? 2 : 3;
      body[o + 9 + k] = (0.15 / band) * wave(3 + k) + (random() - 0.5) * 0.004;
    }
    body[o + 54] = (random() - 0.5) * 6;
    for (let k = 0; k < 3; k++) body[o + 55 + k] = -5 + random();
    for (let k = 0; k < 4; k++) body[o + 58 + k] = random() * 2 - 1;
  }
  const out = new Uint8Array(header.length + body.byteLength);
  out.set(header);
  out.set(new Uint8Array(body.buffer), header.length);
  return out;
}

const toByte = (v: number): number => Math.max(0, Math.min(255, Math.round(v)));

/**
 * antimatter15's `.splat` of an activated 3DGS cloud, in its order (src/loader/formats/antimatter-splat.ts has the
 * layout): 3 × f32 position, 3 × f32 linear scale, RGBA bytes (colour 0.5 + C0·f_dc and opacity, × 255 rounded),
 * the unit quaternion w, x, y, z as q·128 + 128 rounded, as antimatter15's in-browser converter writes them.
 */
export function antimatterSplatBytes(cloud: SplatCloud): Uint8Array {
  if (cloud.scaleComponents !== 3) throw new Error('format-sources: .splat holds 3D Gaussians only');
  const out = new Uint8Array(cloud.count * 32);
  const view = new DataView(out.buffer);
  const { positions: p, scales: s, colors: c, opacities: a, rotations: q } = cloud;
  for (let i = 0; i < cloud.count; i++) {
    const o = i * 32;
    for (let k = 0; k < 3; k++) {
      view.setFloat32(o + 4 * k, p[3 * i + k], true);
      view.setFloat32(o + 12 + 4 * k, s[3 * i + k], true);
      out[o + 24 + k] = toByte(c[3 * i + k] * 255);
    }
    out[o + 27] = toByte(a[i] * 255);
    for (let k = 0; k < 4; k++) out[o + 28 + k] = toByte(q[4 * i + k] * 128 + 128);
  }
  return out;
}

const hash = (...parts: (Uint8Array | string)[]): string => {
  const h = createHash('sha256');
  for (const p of parts) h.update(p);
  return h.digest('hex').slice(0, 16);
};

function splatTransformVersion(root: string): string {
  const file = join(root, 'node_modules/@playcanvas/splat-transform/package.json');
  return (JSON.parse(readFileSync(file, 'utf8')) as { version: string }).version;
}

interface Manifest {
  splats: number;
  shDegree: number;
  files: { format: BenchFormat; file: string; bytes: number }[];
}

/**
 * Writes (or finds, from an earlier run) every format of one source PLY under
 * `<tmp>/relight-formats-bench/<name>-<key>`, `key` a hash of the source (`sourceKey`), the writer's version and this
 * module's revision. `makePly` is called only when the directory is missing.
 */
function writeFormats(
  root: string,
  name: string,
  label: string,
  sourceKey: string,
  makePly: () => Uint8Array,
): FormatSource {
  const base = join(tmpdir(), 'relight-formats-bench');
  const key = hash(sourceKey, splatTransformVersion(root), WRITER_REVISION, SOG_ARGS.join(' '));
  const dir = join(base, `${name}-${key}`);
  const manifestPath = join(dir, 'manifest.json');
  const result = (m: Manifest, reused: boolean): FormatSource => ({
    name,
    label,
    splats: m.splats,
    shDegree: m.shDegree,
    reused,
    dir,
    files: m.files.map((f) => ({ format: f.format, path: join(dir, f.file), bytes: f.bytes })),
  });
  if (existsSync(manifestPath)) {
    const manifest = JSON.parse(readFileSync(manifestPath, 'utf8')) as Manifest;
    if (manifest.files.every((f) => existsSync(join(dir, f.file)))) return result(manifest, true);
  }
  // Earlier versions of this source (another key) are stale: remove them so the temp directory does not grow.
  if (existsSync(base)) {
    for (const entry of readdirSync(base)) {
      if (entry.startsWith(`${name}-`)) rmSync(join(base, entry), { recursive: true, force: true });
    }
  }
  mkdirSync(dir, { recursive: true });
  process.stderr.write(`formats bench: writing ${label} in every format into ${dir} (once: SOG's k-means is slow)\n`);
  const ply = makePly();
  const src = join(dir, `${name}${SUFFIX.ply}`);
  writeFileSync(src, ply);
  const cloud = parsePly(ply).cloud;
  const writer = resolve(root, 'node_modules/.bin/splat-transform');
  const manifest: Manifest = { splats: cloud.count, shDegree: cloud.shDegree, files: [] };
  for (const { id } of BENCH_FORMATS) {
    const file = `${name}${SUFFIX[id]}`;
    const out = join(dir, file);
    if (id === 'splat') writeFileSync(out, antimatterSplatBytes(cloud));
    else if (id !== 'ply') {
      const args = id === 'spz-v3' ? ['--spz-version', '3'] : id === 'sog' ? SOG_ARGS : [];
      execFileSync(writer, ['-q', '-w', '-g', 'cpu', src, ...args, out], { stdio: ['ignore', 'ignore', 'inherit'] });
    }
    manifest.files.push({ format: id, file, bytes: readFileSync(out).length });
  }
  writeFileSync(manifestPath, JSON.stringify(manifest, null, 2) + '\n');
  return result(manifest, false);
}

export interface FormatSourcesOptions {
  readonly root: string;
  /** Splats in the generated SH3 scene. */
  readonly syntheticSplats: number;
}

export interface FormatSources {
  readonly sources: readonly FormatSource[];
  /**
   * A small scene (4096 splats, SH3) in every format, which each loader of the memory probe reads once before its
   * baseline, so one-time starts (a codec's WebAssembly, lazily built tables) are not counted as the file's memory.
   */
  readonly warm: FormatSource;
}

/** The real capture (public/captures/guitar.spz, written out as a PLY by splat-transform) and a generated SH3 scene. */
export function prepareFormatSources(options: FormatSourcesOptions): FormatSources {
  const { root } = options;
  const spzPath = join(root, 'public/captures/guitar.spz');
  const spz = new Uint8Array(readFileSync(spzPath));
  const guitar = writeFormats(root, 'guitar', 'guitar (real capture, SH0)', hash(spz), () => {
    // The capture is shipped as SPZ; splat-transform writes it out as the PLY every other format is written from.
    const dir = join(tmpdir(), 'relight-formats-bench');
    mkdirSync(dir, { recursive: true });
    const ply = join(dir, 'from-spz-guitar.ply');
    const writer = resolve(root, 'node_modules/.bin/splat-transform');
    execFileSync(writer, ['-q', '-w', '-g', 'cpu', spzPath, ply], { stdio: ['ignore', 'ignore', 'inherit'] });
    const bytes = new Uint8Array(readFileSync(ply));
    rmSync(ply);
    return bytes;
  });
  const n = options.syntheticSplats;
  // Generated every run (about a second) and identified by its bytes, so a changed generator is never served stale.
  const sh3 = syntheticSh3Ply(n, 11);
  const label = `synthetic 3DGS (SH3, ${n.toLocaleString('en-US')} splats)`;
  const synthetic = writeFormats(root, `sh3-${n}`, label, hash(sh3), () => sh3);
  const small = syntheticSh3Ply(4096, 23);
  const warm = writeFormats(root, 'warm-4096', 'warm-up scene (SH3, 4096 splats)', hash(small), () => small);
  return { sources: [guitar, synthetic], warm };
}
