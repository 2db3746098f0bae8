import { RelightError } from '../../errors.ts';
import { maxSplatsOf, noUsableSplats, throwIfAborted } from './decode-guards.ts';
import { canonicalRowLayout, logit, type CanonicalRowLayout } from './canonical-row.ts';
import { listZipEntries, unzipBounded } from './bounded-unzip.ts';
import type { SplatSink } from '../splat-cloud.ts';
import type { FormatDecodeOptions, SplatFormatReader } from './splat-format.ts';
import { decodeWebp, readWebpInfo, type RgbaImage, type WebpInfo } from '../../format/webp-decode.ts';

/**
 * PlayCanvas SOG ("Spatially Ordered Gaussians"): a meta.json plus lossless WebP textures holding one splat per
 * pixel, either zipped (.sog) or as loose files beside the meta.json. Written by splat-transform
 * (https://github.com/playcanvas/splat-transform, src/lib/writers/write-sog.ts) and read by the PlayCanvas
 * engine (src/scene/gsplat/gsplat-sog-data.js). Two layouts are read:
 * - version 2 (what splat-transform writes): 256-entry codebooks for log-scales, f_dc and SH coefficients;
 * - version 1 (no `version` key, count in `means.shape[0]`): per-channel mins/maxs, bytes lerped between them.
 * Any other version is refused; the engine's version 3 (axis-angle quaternions, a squared opacity, 24-bit labels)
 * has no writer in splat-transform to test against.
 * Shared by both: positions as 16 bits split over means_l/means_u, lerped between per-axis mins/maxs of
 * sign(x)·ln(|x|+1); quaternions as "smallest three" in RGB with 252 + the index of the dropped (largest) w/x/y/z
 * component in alpha; sh0's alpha is the opacity; the SH palette is a labels image (16-bit index, R + G·256)
 * into a centroids image of 64 entries per row, each entry one pixel per coefficient, RGB the three channels.
 * SOG names no axes: the writer stores the PLY frame unchanged, so upAxis is null and the loader guesses.
 */

const FORMAT = 'SOG';
/** meta.json holds three 256-entry codebooks and a few arrays; anything much larger is not a SOG meta. */
const MAX_META_BYTES = 1024 * 1024;
/** The SH palette index is 16 bits in both versions. */
const MAX_PALETTE = 65536;
/** SH coefficients per channel for 1, 2, 3 bands. */
const SH_COEFFS = [0, 3, 8, 15] as const;

type Json = null | boolean | number | string | Json[] | { [key: string]: Json };
type JsonObject = { [key: string]: Json };

function malformed(what: string): RelightError {
  return new RelightError('format-malformed', `${FORMAT}: ${what}`);
}

const isObject = (v: Json | undefined): v is JsonObject => typeof v === 'object' && v !== null && !Array.isArray(v);

function field(parent: JsonObject, key: string, where: string): JsonObject {
  const v = parent[key];
  if (!isObject(v)) throw malformed(`meta.json has no ${where}${key} object`);
  return v;
}

function numbers(parent: JsonObject, key: string, length: number, where: string): number[] {
  const v = parent[key];
  if (!Array.isArray(v) || v.length !== length || !v.every((x) => typeof x === 'number' && Number.isFinite(x))) {
    throw malformed(`meta.json ${where}.${key} is not an array of ${length} finite numbers`);
  }
  return v as number[];
}

function finite(parent: JsonObject, key: string, where: string): number {
  const v = parent[key];
  if (typeof v !== 'number' || !Number.isFinite(v)) throw malformed(`meta.json ${where}.${key} is not a finite number`);
  return v;
}

/**
 * A 1–256 entry codebook. JSON has no −Infinity, so a writer's log(0) arrives as null; like the engine, a null
 * first entry is extrapolated from its neighbours (the codebooks are sorted ascending).
 */
function codebook(parent: JsonObject, where: string): Float64Array {
  const v = parent['codebook'];
  if (!Array.isArray(v) || v.length < 1 || v.length > 256) {
    throw malformed(`meta.json ${where}.codebook is not an array of 1 to 256 numbers`);
  }
  const out = new Float64Array(v.length);
  for (let i = 0; i < v.length; i++) {
    const x = v[i];
    if (x === null && i === 0 && v.length > 2 && typeof v[1] === 'number' && typeof v[v.length - 1] === 'number') {
      out[0] = v[1] + (v[1] - (v[v.length - 1] as number)) / (v.length - 1);
    } else if (typeof x === 'number' && Number.isFinite(x)) {
      out[i] = x;
    } else {
      throw malformed(`meta.json ${where}.codebook[${i}] is not a finite number`);
    }
  }
  return out;
}

/** A texture name must stay beside the meta.json: no absolute paths, URL schemes or `..`. */
function files(parent: JsonObject, length: number, where: string): string[] {
  const v = parent['files'];
  if (!Array.isArray(v) || v.length < length) {
    throw malformed(`meta.json ${where}.files does not name ${length} file(s)`);
  }
  return v.slice(0, length).map((name) => {
    if (
      typeof name !== 'string' ||
      name.length === 0 ||
      name.length > 1024 ||
      /[\0\\:]/.test(name) ||
      name.startsWith('/') ||
      name.split('/').includes('..')
    ) {
      throw malformed(`meta.json ${where}.files entry ${JSON.stringify(name)} is not a plain relative file name`);
    }
    return name;
  });
}

/** Per-channel dequantisation of one 8-bit texture channel. */
type Lut = (byte: number) => number;

interface SogLayout {
  readonly version: 1 | 2;
  readonly count: number;
  readonly means: { readonly mins: number[]; readonly maxs: number[]; readonly files: string[] };
  readonly quats: string;
  readonly scales: { readonly file: string; readonly luts: [Lut, Lut, Lut] };
  readonly sh0: { readonly file: string; readonly luts: [Lut, Lut, Lut]; readonly opacity: Lut };
  /** Absent without higher SH bands. `bands` is null in v1, where the centroids' width tells it. */
  readonly shN: {
    readonly files: string[];
    readonly bands: number | null;
    readonly paletteCount: number;
    readonly lut: Lut;
  } | null;
}

function lerpLut(min: number, max: number): Lut {
  return (b) => min + (max - min) * (b / 255);
}

function codebookLut(book: Float64Array, where: string): Lut {
  return (b) => {
    if (b >= book.length) throw malformed(`a ${where} texel indexes entry ${b} of a ${book.length}-entry codebook`);
    return book[b]!;
  };
}

function readCount(value: Json | undefined, where: string): number {
  if (typeof value !== 'number' || !Number.isInteger(value) || value < 1) {
    throw malformed(`meta.json ${where} is ${JSON.stringify(value ?? null)}, not a positive splat count`);
  }
  return value;
}

function readMeans(means: JsonObject): SogLayout['means'] {
  const mins = numbers(means, 'mins', 3, 'means');
  return { mins, maxs: numbers(means, 'maxs', 3, 'means'), files: files(means, 2, 'means') };
}

function parseV2(meta: JsonObject): SogLayout {
  const count = readCount(meta['count'], 'count');
  const means = field(meta, 'means', '');
  const scales = field(meta, 'scales', '');
  const sh0 = field(meta, 'sh0', '');
  const scaleBook = codebook(scales, 'scales');
  const colorBook = codebook(sh0, 'sh0');
  let shN: SogLayout['shN'] = null;
  if (meta['shN'] !== undefined) {
    const sh = field(meta, 'shN', '');
    const bands = sh['bands'];
    if (bands !== 1 && bands !== 2 && bands !== 3) {
      throw malformed(`meta.json shN.bands is ${JSON.stringify(bands ?? null)}, not 1, 2 or 3`);
    }
    const paletteCount = readCount(sh['count'], 'shN.count');
    if (paletteCount > MAX_PALETTE) throw malformed(`meta.json shN.count ${paletteCount} exceeds the 16-bit palette`);
    shN = { files: files(sh, 2, 'shN'), bands, paletteCount, lut: codebookLut(codebook(sh, 'shN'), 'shN centroid') };
  }
  const scaleLut = codebookLut(scaleBook, 'scales');
  const colorLut = codebookLut(colorBook, 'sh0');
  return {
    version: 2,
    count,
    means: readMeans(means),
    quats: files(field(meta, 'quats', ''), 1, 'quats')[0]!,
    scales: { file: files(scales, 1, 'scales')[0]!, luts: [scaleLut, scaleLut, scaleLut] },
    // Version 2 stores sigmoid(opacity) as a byte; 0 and 255 are the exact limits (logit ∓Infinity).
    sh0: { file: files(sh0, 1, 'sh0')[0]!, luts: [colorLut, colorLut, colorLut], opacity: (b) => logit(b / 255) },
    shN,
  };
}

function parseV1(meta: JsonObject): SogLayout {
  const means = field(meta, 'means', '');
  const shape = means['shape'];
  if (!Array.isArray(shape) || shape.length < 1) throw malformed('meta.json means.shape is not an array');
  const count = readCount(shape[0], 'means.shape[0]');
  const scales = field(meta, 'scales', '');
  const sh0 = field(meta, 'sh0', '');
  const sMin = numbers(scales, 'mins', 3, 'scales');
  const sMax = numbers(scales, 'maxs', 3, 'scales');
  const cMin = numbers(sh0, 'mins', 4, 'sh0');
  const cMax = numbers(sh0, 'maxs', 4, 'sh0');
  let shN: SogLayout['shN'] = null;
  if (meta['shN'] !== undefined) {
    const sh = field(meta, 'shN', '');
    const lut = lerpLut(finite(sh, 'mins', 'shN'), finite(sh, 'maxs', 'shN'));
    shN = { files: files(sh, 2, 'shN'), bands: null, paletteCount: MAX_PALETTE, lut };
  }
  return {
    version: 1,
    count,
    means: readMeans(means),
    quats: files(field(meta, 'quats', ''), 1, 'quats')[0]!,
    scales: {
      file: files(scales, 1, 'scales')[0]!,
      luts: [lerpLut(sMin[0]!, sMax[0]!), lerpLut(sMin[1]!, sMax[1]!), lerpLut(sMin[2]!, sMax[2]!)],
    },
    // Version 1 lerps the opacity logit itself between sh0.mins[3] and sh0.maxs[3].
    sh0: {
      file: files(sh0, 1, 'sh0')[0]!,
      luts: [lerpLut(cMin[0]!, cMax[0]!), lerpLut(cMin[1]!, cMax[1]!), lerpLut(cMin[2]!, cMax[2]!)],
      opacity: lerpLut(cMin[3]!, cMax[3]!),
    },
    shN,
  };
}

function parseMeta(bytes: Uint8Array): SogLayout {
  let meta: Json;
  try {
    meta = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(bytes)) as Json;
  } catch (e) {
    throw malformed(`meta.json is not valid JSON (${e instanceof Error ? e.message : String(e)})`);
  }
  if (!isObject(meta)) throw malformed('meta.json is not a JSON object');
  const version = meta['version'];
  if (version === 2) return parseV2(meta);
  if (version === undefined) {
    if (isObject(meta['means']) && Array.isArray(meta['means']['shape'])) return parseV1(meta);
    throw malformed('meta.json has neither a version nor the version-1 means.shape');
  }
  throw new RelightError(
    'format-unsupported-version',
    `${FORMAT}: meta.json version ${JSON.stringify(version)} is not supported (versions 1 and 2 are read)`,
  );
}

/**
 * Pixels a texture for `count` splats may have. splat-transform pads each side to a multiple of 4 around √count
 * (under count + 8√count + 16 pixels); a power-of-two square is under 4·count. More than that is refused
 * before decoding, since a tiny lossless WebP can declare a canvas of a gigabyte.
 */
const maxPixelsFor = (count: number): number => 4 * count + 4096;
/** Lossless WebP stays near 4 bytes a pixel at worst; twice that, plus headers, bounds an honest file. */
const maxFileBytesFor = (pixels: number): number => 8 * pixels + 65536;

interface Textures {
  readonly means: [RgbaImage, RgbaImage];
  readonly quats: RgbaImage;
  readonly scales: RgbaImage;
  readonly sh0: RgbaImage;
  readonly shN: { readonly centroids: RgbaImage; readonly labels: RgbaImage; readonly coeffs: number } | null;
}

type Fetch = (name: string, maxBytes: number) => Promise<Uint8Array>;

function checkLossless(info: WebpInfo, name: string): void {
  if (info.animated) throw new RelightError('format-unsupported', `${FORMAT}: ${name} is an animated WebP`);
  if (!info.lossless) {
    throw new RelightError(
      'format-unsupported',
      `${FORMAT}: ${name} is lossy WebP; SOG textures must be lossless, since every byte is an exact value`,
    );
  }
}

/** Fetches every texture, checks all sizes against the count, then decodes them. */
async function loadTextures(layout: SogLayout, fetchFile: Fetch, signal: AbortSignal | undefined): Promise<Textures> {
  const { count } = layout;
  const pixelCap = maxPixelsFor(count);
  const perSplat = [...layout.means.files, layout.quats, layout.scales.file, layout.sh0.file];
  if (layout.shN) perSplat.push(layout.shN.files[1]!);
  const raw = new Map<string, Uint8Array>();
  for (const name of perSplat) raw.set(name, await fetchFile(name, maxFileBytesFor(pixelCap)));
  const centroidsName = layout.shN?.files[0];
  const centroidCap = 64 * 15 * (MAX_PALETTE / 64);
  if (centroidsName !== undefined) raw.set(centroidsName, await fetchFile(centroidsName, maxFileBytesFor(centroidCap)));
  throwIfAborted(signal);

  // Every per-splat texture has the same size, which must hold `count` splats without being absurdly larger.
  let width = 0;
  let height = 0;
  for (const name of perSplat) {
    const info = readWebpInfo(raw.get(name)!, `${FORMAT} ${name}`);
    checkLossless(info, name);
    if (width === 0) {
      width = info.width;
      height = info.height;
      if (width * height < count) {
        throw malformed(`meta.json declares ${count} splats but ${name} has ${width * height} pixels`);
      }
      if (width * height > pixelCap) {
        throw malformed(`${name} is ${width}×${height}, far more pixels than ${count} splats need`);
      }
    } else if (info.width !== width || info.height !== height) {
      throw malformed(`${name} is ${info.width}×${info.height} but ${perSplat[0]} is ${width}×${height}`);
    }
  }
  let coeffs = 0;
  if (layout.shN && centroidsName !== undefined) {
    const info = readWebpInfo(raw.get(centroidsName)!, `${FORMAT} ${centroidsName}`);
    checkLossless(info, centroidsName);
    // 64 palette entries per row, one pixel per coefficient: the width fixes the band count.
    const bands = layout.shN.bands ?? SH_COEFFS.findIndex((c, b) => b > 0 && info.width === 64 * c);
    coeffs = SH_COEFFS[bands] ?? 0;
    if (bands < 1 || info.width !== 64 * coeffs) {
      throw malformed(
        `${centroidsName} is ${info.width} pixels wide, not 64 palette entries of ` +
          `${layout.shN.bands === null ? '3, 8 or 15' : coeffs} coefficients`,
      );
    }
    if (info.height > MAX_PALETTE / 64) {
      throw malformed(`${centroidsName} has ${info.height} rows, more than a 16-bit palette needs`);
    }
  }

  const decode = async (name: string, maxPixels: number): Promise<RgbaImage> => {
    throwIfAborted(signal);
    return decodeWebp(raw.get(name)!, `${FORMAT} ${name}`, maxPixels);
  };
  const [l, u] = layout.means.files as [string, string];
  const means: [RgbaImage, RgbaImage] = [await decode(l, pixelCap), await decode(u, pixelCap)];
  const quats = await decode(layout.quats, pixelCap);
  const scales = await decode(layout.scales.file, pixelCap);
  const sh0 = await decode(layout.sh0.file, pixelCap);
  let shN: Textures['shN'] = null;
  if (layout.shN && centroidsName !== undefined) {
    const centroids = await decode(centroidsName, centroidCap);
    shN = { centroids, labels: await decode(layout.shN.files[1]!, pixelCap), coeffs };
  }
  throwIfAborted(signal);
  return { means, quats, scales, sh0, shN };
}

/** sign(v)·(e^|v| − 1), the inverse of the writer's sign(x)·ln(|x| + 1). */
const unlog = (v: number): number => (v < 0 ? -Math.expm1(-v) : Math.expm1(v));

/** Component order (w, x, y, z indices) of the three stored values, for each dropped component. */
const QUAT_KEPT = [
  [1, 2, 3],
  [0, 2, 3],
  [0, 1, 3],
  [0, 1, 2],
] as const;

function fillRows(
  layout: SogLayout,
  row: CanonicalRowLayout,
  tex: Textures,
  sink: Pick<SplatSink<unknown>, 'add'>,
): void {
  const values = new Float64Array(row.width);
  const { mins, maxs } = layout.means;
  const [lo, hi] = [tex.means[0].data, tex.means[1].data];
  const q = tex.quats.data;
  const s = tex.scales.data;
  const c = tex.sh0.data;
  const [sx, sy, sz] = layout.scales.luts;
  const [cr, cg, cb] = layout.sh0.luts;
  const opacity = layout.sh0.opacity;
  const sh = tex.shN;
  const shLut = layout.shN?.lut;
  const palette = sh ? Math.min(layout.shN!.paletteCount, 64 * sh.centroids.height) : 0;
  const K = row.shRestPerChannel;
  const quat = [0, 0, 0, 0];
  for (let i = 0; i < layout.count; i++) {
    const o = i * 4;
    for (let a = 0; a < 3; a++) {
      const v = lo[o + a]! | (hi[o + a]! << 8);
      values[row.position + a] = unlog(mins[a]! + (maxs[a]! - mins[a]!) * (v / 65535));
    }
    values[row.dc] = cr(c[o]!);
    values[row.dc + 1] = cg(c[o + 1]!);
    values[row.dc + 2] = cb(c[o + 2]!);
    values[row.opacity] = opacity(c[o + 3]!);
    values[row.scale] = sx(s[o]!);
    values[row.scale + 1] = sy(s[o + 1]!);
    values[row.scale + 2] = sz(s[o + 2]!);

    const tag = q[o + 3]! - 252;
    if (tag < 0 || tag > 3) throw malformed(`splat ${i}'s quaternion mode byte is ${q[o + 3]}, not 252–255`);
    const kept = QUAT_KEPT[tag]!;
    let sum = 0;
    for (let k = 0; k < 3; k++) {
      const v = ((q[o + k]! / 255) * 2 - 1) / Math.SQRT2;
      quat[kept[k]!] = v;
      sum += v * v;
    }
    // The dropped component was the largest, stored with a non-negative sign.
    quat[tag] = Math.sqrt(Math.max(0, 1 - sum));
    for (let k = 0; k < 4; k++) values[row.rotation + k] = quat[k]!;

    if (sh && shLut) {
      const label = sh.labels.data[o]! | (sh.labels.data[o + 1]! << 8);
      if (label >= palette) throw malformed(`splat ${i}'s SH palette label ${label} is past the ${palette} entries`);
      const base = ((label >> 6) * sh.centroids.width + (label & 63) * sh.coeffs) * 4;
      const cent = sh.centroids.data;
      // Centroid pixel j holds coefficient j of the R, G, B channels; the row is channel-major like PLY.
      for (let j = 0; j < sh.coeffs; j++) {
        values[row.shRest + j] = shLut(cent[base + j * 4]!);
        values[row.shRest + K + j] = shLut(cent[base + j * 4 + 1]!);
        values[row.shRest + 2 * K + j] = shLut(cent[base + j * 4 + 2]!);
      }
    }
    sink.add(values);
  }
}

function isZip(bytes: Uint8Array): boolean {
  return (
    bytes.length >= 4 &&
    bytes[0] === 0x50 &&
    bytes[1] === 0x4b &&
    ((bytes[2] === 3 && bytes[3] === 4) || (bytes[2] === 5 && bytes[3] === 6))
  );
}

function looksLikeJson(bytes: Uint8Array): boolean {
  let i = bytes[0] === 0xef && bytes[1] === 0xbb && bytes[2] === 0xbf ? 3 : 0;
  while (i < bytes.length && (bytes[i] === 0x20 || bytes[i] === 0x09 || bytes[i] === 0x0a || bytes[i] === 0x0d)) i++;
  return bytes[i] === 0x7b;
}

function dirOf(path: string): string {
  const slash = path.lastIndexOf('/');
  return slash < 0 ? '' : path.slice(0, slash + 1);
}

/** The archive's meta.json: at the root, or the only one in a folder (an archive of the folder itself). */
function zipSource(bytes: Uint8Array): { meta: Uint8Array; fetch: Fetch } {
  const names = listZipEntries(bytes, FORMAT).map((e) => e.name);
  let metaName = 'meta.json';
  if (!names.includes(metaName)) {
    const nested = names.filter((n) => n.endsWith('/meta.json'));
    if (nested.length !== 1) throw malformed(`the archive has ${nested.length === 0 ? 'no' : 'several'} meta.json`);
    metaName = nested[0]!;
  }
  const read = (path: string, maxBytes: number): Uint8Array | undefined =>
    unzipBounded(bytes, {
      label: FORMAT,
      maxEntryBytes: maxBytes,
      maxTotalBytes: maxBytes,
      include: (n) => n === path,
    }).get(path);
  const base = dirOf(metaName);
  const fetch: Fetch = async (name, maxBytes) => {
    const entry = read(base + name, maxBytes);
    if (!entry) {
      throw new RelightError(
        'format-missing-resource',
        `${FORMAT}: the archive has no ${base + name}, which meta.json names`,
      );
    }
    return entry;
  };
  return { meta: read(metaName, MAX_META_BYTES)!, fetch };
}

function resolverSource(options: FormatDecodeOptions): Fetch {
  return async (name, maxBytes) => {
    const { resolve } = options;
    if (!resolve) {
      throw new RelightError(
        'format-missing-resource',
        `${FORMAT}: meta.json names ${name}, but the asset came as bytes alone with no way to fetch its textures`,
      );
    }
    let data: Uint8Array;
    try {
      data = await resolve(name);
    } catch (e) {
      if (e instanceof RelightError && e.code === 'aborted') throw e;
      throw new RelightError(
        'format-missing-resource',
        `${FORMAT}: could not fetch ${name}, which meta.json names (${e instanceof Error ? e.message : String(e)})`,
      );
    }
    if (!(data instanceof Uint8Array)) {
      throw new RelightError('format-missing-resource', `${FORMAT}: the resolver gave no bytes for ${name}`);
    }
    if (data.length > maxBytes) throw malformed(`${name} is ${data.length} bytes, far more than its texture can need`);
    return data;
  };
}

/**
 * Reads a SOG: the zipped .sog bytes, or the bytes of an unzipped meta.json (its textures fetched through
 * `options.resolve`). Everything is validated against the count, the texture sizes and `maxSplats` before the
 * sink is made.
 */
export const readSog: SplatFormatReader = async (bytes, makeSink, options) => {
  const maxSplats = maxSplatsOf(options);
  throwIfAborted(options.signal);
  if (bytes.length === 0) throw new RelightError('format-truncated', `${FORMAT}: the input is empty (0 bytes)`);
  let metaBytes: Uint8Array;
  let fetchFile: Fetch;
  if (isZip(bytes)) {
    const zip = zipSource(bytes);
    metaBytes = zip.meta;
    fetchFile = zip.fetch;
  } else if (looksLikeJson(bytes)) {
    if (bytes.length > MAX_META_BYTES) {
      throw malformed(`meta.json is ${bytes.length} bytes, over the ${MAX_META_BYTES} cap`);
    }
    metaBytes = bytes;
    fetchFile = resolverSource(options);
  } else {
    throw malformed(`the ${bytes.length} bytes are neither a zip archive nor a meta.json`);
  }
  const layout = parseMeta(metaBytes);
  if (layout.count > maxSplats) {
    throw new RelightError(
      'format-too-many-splats',
      `${FORMAT}: meta.json declares ${layout.count.toLocaleString('en-US')} splats, over the limit of ` +
        `${maxSplats.toLocaleString('en-US')}`,
    );
  }
  const textures = await loadTextures(layout, fetchFile, options.signal);
  const shDegree = textures.shN ? SH_COEFFS.indexOf(textures.shN.coeffs as 3 | 8 | 15) : 0;
  const row = canonicalRowLayout('3dgs', shDegree);
  // Sized only now: the count fits maxSplats and the textures hold that many pixels.
  const sink = makeSink(row.map, layout.count);
  fillRows(layout, row, textures, sink);
  // Every splat dropped (non-finite, zero quaternions): an error, as for the other readers, never an empty scene.
  if (sink.size === 0) throw noUsableSplats(FORMAT, sink.dropped);
  return { format: 'sog', cloud: sink.build(), kind: '3dgs', declaredCount: layout.count, shDegree, upAxis: null };
};
