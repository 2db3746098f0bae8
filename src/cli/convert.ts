import { existsSync } from 'node:fs';
import { readFile, writeFile } from 'node:fs/promises';
import { loadDawn } from './dawn.ts';
import { siblingFileResolver } from './sibling-files.ts';
import { dirname, resolve as resolvePath } from 'node:path';
import { fileURLToPath } from 'node:url';
import { RelightError } from '../errors.ts';
import type { HdrImage } from '../ibl/rgbe/rgbe-image.ts';
import { decodeRgbeSource } from '../ibl/rgbe/rgbe-source.ts';
import {
  COMPACT_QUALITIES,
  compactFrameRotation,
  encodeCompactGltf,
  prepareCompactWriter,
  type CompactEncoding,
  type CompactQuality,
} from '../loader/formats/compact-writer.ts';
import type { ResourceResolver, SplatFormat } from '../loader/formats/splat-format.ts';
import { parseSource } from '../loader/load-pipeline.ts';
import { chunksOf } from '../util/byte-source.ts';
import type { SplatCloud } from '../loader/splat-cloud.ts';
import { guessUpAxis } from '../loader/up-axis.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { PinholeCamera } from '../render/camera.ts';
import { orbitCamera } from '../viewer/camera-orbit.ts';

/**
 * `relight convert <in> <out.glb>`: any splat file the loader reads → the compact relightable glTF
 * (src/loader/formats/compact-writer.ts, docs/COMPACT-FORMAT.md), then the written file read back through the
 * loader and rendered against the input, so the table says what a viewer of the file will see: bytes per splat on
 * the wire and the relit PSNR at three views under two environments (captured colour for scenes without material).
 */
export const CONVERT_USAGE = `usage: relight convert <splat file> <out.glb> [--quality high|medium|low]
                       [--sh-degree 0-3] [--check-size N]
         (--quality: default medium; --sh-degree: keep SH bands up to N; --check-size: the comparison renders'
          side, 16–1024, default 256, 0 skips them)`;

/** The two environments of the relit comparison (the bundled panoramas): soft studio light and a low warm sun. */
const CHECK_ENVIRONMENTS = ['studio', 'sunset'] as const;
// The panoramas sit in dist/hdri beside the packaged CLI (dist/cli/*.js) and in public/hdri beside the sources.
const HERE = dirname(fileURLToPath(import.meta.url));
const HDRI_DIR =
  [resolvePath(HERE, '../hdri'), resolvePath(HERE, '../../public/hdri')].find((dir) => existsSync(dir)) ??
  resolvePath(HERE, '../../public/hdri');
const CHECK_FOV_DEG = 40;
/** Three views round the object: azimuth and polar angle from the up axis (degrees). */
const CHECK_VIEWS = [
  { name: 'front-left', theta: 30, phi: 65 },
  { name: 'back', theta: 160, phi: 80 },
  { name: 'right, high', theta: 275, phi: 45 },
] as const;

export interface ConvertOptions {
  readonly quality: CompactQuality;
  readonly maxShDegree?: number;
  /** Side of the comparison renders in pixels; 0 skips them. */
  readonly checkSize: number;
}

export interface PsnrCell {
  readonly view: string;
  /** Environment name, or null for the captured-colour render of a scene without material. */
  readonly environment: string | null;
  /** dB over the pixels either image covers (RGBA); Infinity when identical. */
  readonly psnr: number;
  /** Pixels compared (covered by either image). */
  readonly pixels: number;
}

export interface ConvertReport {
  readonly input: string;
  readonly output: string;
  readonly format: SplatFormat;
  readonly kind: SplatCloud['kind'];
  readonly splats: number;
  readonly shDegree: number;
  readonly upAxis: UpAxis;
  readonly upAxisSource: 'format' | 'guess';
  readonly quality: CompactQuality;
  readonly inputBytes: number;
  readonly outputBytes: number;
  readonly attributeBytes: Readonly<Record<string, number>>;
  readonly jsonBytes: number;
  readonly checkSize: number;
  readonly psnr: readonly PsnrCell[];
}

function parseArgs(args: string[], usage: (message: string) => Error): { files: string[]; options: ConvertOptions } {
  const files: string[] = [];
  let quality: CompactQuality = 'medium';
  let maxShDegree: number | undefined;
  let checkSize = 256;
  const seen = new Set<string>();
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    if (!a.startsWith('--')) {
      files.push(a);
      continue;
    }
    if (seen.has(a) || i + 1 >= args.length) throw usage(CONVERT_USAGE);
    seen.add(a);
    const value = args[++i];
    if (a === '--quality') {
      if (!(COMPACT_QUALITIES as readonly string[]).includes(value)) {
        throw usage(`relight: --quality takes ${COMPACT_QUALITIES.join(', ')}`);
      }
      quality = value as CompactQuality;
    } else if (a === '--sh-degree') {
      maxShDegree = Number(value);
      if (!['0', '1', '2', '3'].includes(value)) throw usage('relight: --sh-degree takes 0, 1, 2 or 3');
    } else if (a === '--check-size') {
      checkSize = Number(value);
      if (!(Number.isInteger(checkSize) && (checkSize === 0 || (checkSize >= 16 && checkSize <= 1024)))) {
        throw usage('relight: --check-size takes 0 or an integer from 16 to 1024');
      }
    } else throw usage(CONVERT_USAGE);
  }
  if (files.length !== 2) throw usage(CONVERT_USAGE);
  return { files, options: { quality, ...(maxShDegree !== undefined ? { maxShDegree } : {}), checkSize } };
}

async function readBytes(path: string): Promise<Uint8Array> {
  try {
    return new Uint8Array(await readFile(path));
  } catch {
    throw new RelightError('fetch-failed', `cannot read "${path}": no such file`);
  }
}

/** Bytes in memory through the loader's own entry point (format detection, every reader). */
export function parseBytes(bytes: Uint8Array, resolve?: ResourceResolver) {
  return parseSource({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, resolve ? { resolve } : {});
}

/** Rotates a direction or point by the unit quaternion (x, y, z, w). */
function rotate(q: readonly number[], v: readonly number[]): [number, number, number] {
  const [x, y, z, w] = q;
  // v' = v + 2w(u × v) + 2u × (u × v), u = (x, y, z)
  const cx = y * v[2] - z * v[1],
    cy = z * v[0] - x * v[2],
    cz = x * v[1] - y * v[0];
  const ccx = y * cz - z * cy,
    ccy = z * cx - x * cz,
    ccz = x * cy - y * cx;
  return [v[0] + 2 * (w * cx + ccx), v[1] + 2 * (w * cy + ccy), v[2] + 2 * (w * cz + ccz)];
}

/** A camera in the frame the compact file's node rotation puts the scene in. */
function rotatedCamera(camera: PinholeCamera, q: readonly number[] | null): PinholeCamera {
  if (!q) return camera;
  return { ...camera, eye: rotate(q, camera.eye), target: rotate(q, camera.target), up: rotate(q, camera.up) };
}

/** Centre and bounding-sphere radius of the 1st–99th percentile box (stray floaters do not zoom the views out). */
function robustFraming(cloud: SplatCloud): { center: [number, number, number]; radius: number } {
  const n = cloud.count;
  const stride = Math.max(1, Math.floor(n / 20000));
  const center: [number, number, number] = [0, 0, 0];
  let diagonal2 = 0;
  for (let a = 0; a < 3; a++) {
    const values: number[] = [];
    for (let i = 0; i < n; i += stride) values.push(cloud.positions[i * 3 + a]);
    values.sort((x, y) => x - y);
    const lo = values[Math.floor(0.01 * (values.length - 1))],
      hi = values[Math.ceil(0.99 * (values.length - 1))];
    center[a] = (lo + hi) / 2;
    diagonal2 += (hi - lo) ** 2;
  }
  return { center, radius: Math.max(1e-6, Math.sqrt(diagonal2) / 2) };
}

/** The comparison views of a scene whose up axis is `up`, framing it with a small margin. */
export function checkCameras(cloud: SplatCloud, up: UpAxis, size: number): { name: string; camera: PinholeCamera }[] {
  const { center, radius } = robustFraming(cloud);
  const distance = (1.1 * radius) / Math.sin((CHECK_FOV_DEG * Math.PI) / 360);
  const rad = (deg: number) => (deg * Math.PI) / 180;
  return CHECK_VIEWS.map((v) => ({
    name: v.name,
    camera: orbitCamera(
      { theta: rad(v.theta), phi: rad(v.phi), radius: distance },
      center,
      up,
      CHECK_FOV_DEG,
      size,
      size,
    ),
  }));
}

/**
 * PSNR (dB, peak 255) of two RGBA8 images over the pixels either one covers (alpha > 0), all four channels: the
 * background, transparent in both, is left out, so the number speaks of the object alone.
 */
export function objectPsnr(a: Uint8Array, b: Uint8Array): { psnr: number; pixels: number } {
  let se = 0,
    pixels = 0;
  for (let i = 0; i < a.length; i += 4) {
    if (a[i + 3] === 0 && b[i + 3] === 0) continue;
    pixels++;
    for (let c = 0; c < 4; c++) se += (a[i + c] - b[i + c]) ** 2;
  }
  if (pixels === 0) return { psnr: Infinity, pixels };
  const mse = se / (pixels * 4);
  return { psnr: mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse), pixels };
}

export interface CheckEnvironment {
  readonly name: string;
  readonly image: HdrImage;
}

export async function loadCheckEnvironments(): Promise<CheckEnvironment[]> {
  return Promise.all(
    CHECK_ENVIRONMENTS.map(async (name) => {
      const bytes = await readBytes(resolvePath(HDRI_DIR, `${name}.hdr`));
      return { name, image: await decodeRgbeSource({ totalBytes: bytes.length, chunks: chunksOf(bytes) }) };
    }),
  );
}

export interface CheckImage {
  readonly view: string;
  readonly environment: string | null;
  readonly rgba: Uint8Array;
}

/** A Dawn device (SwiftShader without a GPU) for the comparison renders, destroyed after `run`. */
export async function withCheckDevice<T>(run: (device: GPUDevice) => Promise<T>): Promise<T> {
  const { createSafariLikeDevice } = await loadDawn('convert');
  const { device } = await createSafariLikeDevice('relight convert');
  try {
    return await run(device);
  } finally {
    device.destroy();
  }
}

/**
 * The comparison images of `cloud` at `views`: reference mode under each environment for a scene with material,
 * captured colour otherwise; transparent background. `rotation` is the frame the scene sits in relative to the
 * views' (a compact file's node rotation), so the cameras turn with it.
 */
export async function renderCheckImages(
  device: GPUDevice,
  cloud: SplatCloud,
  up: UpAxis,
  views: readonly { name: string; camera: PinholeCamera }[],
  environments: readonly CheckEnvironment[],
  rotation: readonly number[] | null,
): Promise<CheckImage[]> {
  const { renderStill } = await import('../render/render-scene.ts');
  const images: CheckImage[] = [];
  for (const { name, camera } of views) {
    for (const env of cloud.kind === 'ref-gaussian' ? environments : [null]) {
      const frame = await renderStill(device, cloud, env?.image ?? null, {
        camera: rotatedCamera(camera, rotation),
        mode: 'reference',
        background: null,
        up,
      });
      images.push({ view: name, environment: env?.name ?? null, rgba: frame.rgba });
    }
  }
  return images;
}

/** PSNR of each image of `b` against the image of `a` at the same view and environment. */
export function compareCheckImages(a: readonly CheckImage[], b: readonly CheckImage[]): PsnrCell[] {
  return b.map((image) => {
    const reference = a.find((r) => r.view === image.view && r.environment === image.environment);
    if (!reference) throw new RelightError('internal', `no reference image for ${image.view} / ${image.environment}`);
    return { view: image.view, environment: image.environment, ...objectPsnr(reference.rgba, image.rgba) };
  });
}

/** Reads `input`, writes the compact file to `output`, reads it back and compares. */
export async function convertFile(input: string, output: string, options: ConvertOptions): Promise<ConvertReport> {
  const inputBytes = await readBytes(input);
  const parsed = await parseBytes(inputBytes, siblingFileResolver(input));
  const { cloud } = parsed;
  const upAxis = parsed.upAxis ?? guessUpAxis(cloud, { lean: parsed.upAxisLean }).axis;
  await prepareCompactWriter();
  const encoding: CompactEncoding = encodeCompactGltf(cloud, {
    quality: options.quality,
    upAxis,
    ...(options.maxShDegree !== undefined ? { maxShDegree: options.maxShDegree } : {}),
  });
  try {
    await writeFile(output, encoding.bytes);
  } catch (e) {
    const why = e instanceof Error ? e.message.split('\n')[0] : String(e);
    throw new RelightError('bad-option', `cannot write "${output}": ${why}`);
  }
  const readBack = await parseBytes(encoding.bytes);
  if (readBack.cloud.kind !== cloud.kind || readBack.cloud.count !== cloud.count) {
    throw new RelightError(
      'internal',
      `the written file reads back as ${readBack.cloud.count} ${readBack.cloud.kind} splats, ` +
        `not ${cloud.count} ${cloud.kind} ` +
        '(does the glTF reader decode RELIGHT_gaussian_splatting_material yet?)',
    );
  }
  let psnr: PsnrCell[] = [];
  if (options.checkSize > 0) {
    const views = checkCameras(cloud, upAxis, options.checkSize);
    const environments = cloud.kind === 'ref-gaussian' ? await loadCheckEnvironments() : [];
    const frame = compactFrameRotation(upAxis);
    psnr = await withCheckDevice(async (device) =>
      compareCheckImages(
        await renderCheckImages(device, cloud, upAxis, views, environments, null),
        await renderCheckImages(device, readBack.cloud, readBack.upAxis ?? 'y', views, environments, frame),
      ),
    );
  }
  return {
    input,
    output,
    format: parsed.format,
    kind: cloud.kind,
    splats: cloud.count,
    shDegree: encoding.shDegree,
    upAxis,
    upAxisSource: parsed.upAxis ? 'format' : 'guess',
    quality: options.quality,
    inputBytes: inputBytes.length,
    outputBytes: encoding.bytes.length,
    attributeBytes: encoding.attributeBytes,
    jsonBytes: encoding.jsonBytes,
    checkSize: options.checkSize,
    psnr,
  };
}

const ATTRIBUTE_LABELS: readonly [string, string][] = [
  ['POSITION', 'position'],
  ['KHR_gaussian_splatting:ROTATION', 'rotation'],
  ['KHR_gaussian_splatting:SCALE', 'scale'],
  ['KHR_gaussian_splatting:OPACITY', 'opacity'],
  ['KHR_gaussian_splatting:SH_DEGREE_0_COEF_0', 'SH degree 0'],
  ['SH_REST', 'SH degrees 1–3'],
  ['RELIGHT_gaussian_splatting_material:ALBEDO', 'albedo'],
  ['RELIGHT_gaussian_splatting_material:REFLECTANCE', 'reflectance'],
  ['RELIGHT_gaussian_splatting_material:ROUGHNESS', 'roughness'],
];

const fmtDb = (x: number): string => (Number.isFinite(x) ? `${x.toFixed(1)} dB` : 'identical');

export function formatConvertReport(r: ConvertReport): string {
  const perSplat = (b: number) => (b / r.splats).toFixed(2);
  const bytes = (b: number) => b.toLocaleString('en-US');
  const row = (label: string, b: number) => `| ${label} | ${bytes(b)} | ${perSplat(b)} |`;
  const container = r.outputBytes - Object.values(r.attributeBytes).reduce((s, b) => s + b, 0);
  const up = `up ${r.upAxis} (${r.upAxisSource === 'format' ? 'from the format' : 'guessed'})`;
  const lines = [
    `relight convert: ${r.input} → ${r.output}`,
    `  ${bytes(r.splats)} ${r.kind} splats, SH degree ${r.shDegree}, ${r.format} in, ${up}, quality ${r.quality}`,
    '',
    '| | bytes | bytes/splat |',
    '|---|---:|---:|',
    row(`input (${r.format})`, r.inputBytes),
    row('output (.glb)', r.outputBytes),
    ...ATTRIBUTE_LABELS.filter(([key]) => r.attributeBytes[key] !== undefined).map(([key, label]) =>
      row(`· ${label}`, r.attributeBytes[key]),
    ),
    row('· JSON and headers', container),
  ];
  if (r.psnr.length > 0) {
    const environments = [...new Set(r.psnr.map((c) => c.environment))];
    const views = [...new Set(r.psnr.map((c) => c.view))];
    const cell = (v: string, e: string | null) => fmtDb(r.psnr.find((c) => c.view === v && c.environment === e)!.psnr);
    const worst = (e: string | null) =>
      fmtDb(Math.min(...r.psnr.filter((c) => c.environment === e).map((c) => c.psnr)));
    const shading = r.kind === 'ref-gaussian' ? 'relit (reference mode)' : 'captured colour';
    lines.push(
      '',
      `PSNR of the file as read back against the input, ${r.checkSize}×${r.checkSize}, ${shading}, RGBA over the ` +
        'pixels either image covers (the transparent background left out):',
      '',
      `| view | ${environments.map((e) => e ?? 'captured colour').join(' | ')} |`,
      `|---|${environments.map(() => '---:').join('|')}|`,
      ...views.map((v) => `| ${v} | ${environments.map((e) => cell(v, e)).join(' | ')} |`),
      `| worst | ${environments.map(worst).join(' | ')} |`,
    );
  }
  return lines.join('\n');
}

/**
 * The `relight convert` command. `usage` makes the error for bad arguments (the CLI passes its UsageError; by
 * default a RelightError 'bad-option'); both exit with status 2.
 */
export async function convertCommand(
  args: string[],
  usage: (message: string) => Error = (m) => new RelightError('bad-option', m),
): Promise<void> {
  const { files, options } = parseArgs(args, usage);
  // The check renders need Dawn: say so before the conversion rather than after it.
  if (options.checkSize > 0) await loadDawn('convert');
  const report = await convertFile(files[0], files[1], options);
  process.stdout.write(formatConvertReport(report) + '\n');
}
