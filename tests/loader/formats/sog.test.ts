import { readdirSync, readFileSync } from 'node:fs';
import { FORMAT_FIXTURES, fixture, cloudSink, matchByPosition } from '../../helpers/format-fixtures.ts';
import { createRequire } from 'node:module';
import { resolve } from 'node:path';
import encodeWebpWithCodec, { init as initWebpEncoder } from '@jsquash/webp/encode.js';
import { zipSync } from 'fflate';
import { beforeAll, describe, expect, it } from 'vitest';
import { RelightError } from '../../../src/errors.ts';
import { listZipEntries } from '../../../src/loader/formats/bounded-unzip.ts';
import { SH_C0 } from '../../../src/loader/formats/canonical-row.ts';
import { readSog } from '../../../src/loader/formats/sog.ts';
import type { FormatDecodeOptions } from '../../../src/loader/formats/splat-format.ts';
import { decodeWebp } from '../../../src/format/webp-decode.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { expectCodeAsync } from '../../helpers/expect-code.ts';

/**
 * Error bounds against the PLY source, from how splat-transform 3.10.2 writes SOG version 2 (writeSog):
 * - position: 16 bits per axis over [min, max] of t = sign(x)·ln(|x| + 1), truncated, so t is low by under one
 *   step s = (max − min)/65535 and |Δx| < s·(1 + |x|); checked per splat against that bound.
 * - rotation: smallest three, each trunc(255·(√2·q/2 + 1/2)): a stored component is off by < √2/255, the rebuilt
 *   largest (≥ 1/2) by < 1.7e-2, the quaternion by < 1.9e-2: an angle under 0.04 rad.
 * - opacity: trunc(255·σ), so σ is low by under 1/255.
 * - log-scale and f_dc: one 256-entry codebook each (optimal 1-D quantiser), every value labelled with its nearest
 *   entry: the decoder must return exactly the entry nearest the source value; the resulting max errors measured
 *   per fixture are the `logScale` and `color` (0.5 + C0·f_dc) bounds below.
 * - f_rest: a k-means palette (2048 entries for sh3-2k) whose centroids go through a third codebook: lossy, so the
 *   RMS over all coefficients is bounded, not the max.
 */
const TOLERANCE = {
  rotationRad: 0.04,
  opacity: 1 / 255 + 1e-6,
  /** float32 rounding of the source and of the decoded cloud, relative to the value. */
  slack: 2e-6,
  fixtures: {
    // Measured: log-scale 0.0484, colour 0.00435 (visible splats).
    'guitar-3k': { count: 3029, shDegree: 0, logScale: 0.05, color: 0.005, shRms: 0 },
    // Measured: log-scale 0.00392, colour 0.00126, SH RMS 0.00055 (the source's SH RMS is 0.094).
    'sh3-2k': { count: 2048, shDegree: 3, logScale: 0.005, color: 0.0015, shRms: 0.001 },
  },
} as const;

type FixtureName = keyof typeof TOLERANCE.fixtures;
const FIXTURE_NAMES = Object.keys(TOLERANCE.fixtures) as FixtureName[];
const decode = (bytes: Uint8Array, options: FormatDecodeOptions = {}) => readSog(bytes, cloudSink, options);
const text = (s: string): Uint8Array => new TextEncoder().encode(s);

interface Meta {
  [key: string]: unknown;
  count: number;
  means: { mins: number[]; maxs: number[]; files: string[] };
  scales: { codebook: (number | null)[]; files: string[] };
  quats: { files: string[] };
  sh0: { codebook: number[]; files: string[] };
  shN?: { count: number; bands: number; codebook: number[]; files: string[] };
}

/** The unzipped fixture folder: file name → bytes. */
function looseFiles(name: FixtureName): Map<string, Uint8Array> {
  const dir = resolve(FORMAT_FIXTURES, `${name}-sog`);
  return new Map(readdirSync(dir).map((f) => [f, new Uint8Array(readFileSync(resolve(dir, f)))]));
}

const metaOf = (files: Map<string, Uint8Array>): Meta =>
  JSON.parse(new TextDecoder().decode(files.get('meta.json'))) as Meta;

/** A resolver over in-memory sibling files that records what it was asked for. */
function resolverFor(files: Map<string, Uint8Array>): FormatDecodeOptions['resolve'] & { asked: string[] } {
  const asked: string[] = [];
  const fn = async (uri: string): Promise<Uint8Array> => {
    asked.push(uri);
    const data = files.get(uri);
    if (!data) throw new Error(`ENOENT: ${uri}`);
    return data;
  };
  return Object.assign(fn, { asked });
}

/** Decodes an unzipped SOG whose meta.json is `meta`, textures from `files`. */
function decodeLoose(meta: unknown, files: Map<string, Uint8Array>, options: FormatDecodeOptions = {}) {
  return decode(text(JSON.stringify(meta)), { resolve: resolverFor(files), ...options });
}

function nearestEntry(book: readonly number[], v: number): number {
  let best = book[0]!;
  for (const c of book) if (Math.abs(c - v) < Math.abs(best - v)) best = c;
  return best;
}

const sameFloats = (a: Float32Array | null, b: Float32Array | null): boolean =>
  a === null || b === null
    ? a === b
    : Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength));

function expectSameCloud(a: SplatCloud, b: SplatCloud): void {
  expect(a.count).toBe(b.count);
  for (const key of ['positions', 'scales', 'rotations', 'opacities', 'colors', 'shRest'] as const) {
    expect(sameFloats(a[key], b[key]), key).toBe(true);
  }
}

// A WebP encoder for the hand-made textures (version 1, hostile images): @jsquash/webp's, given its wasm as the
// reader's decoder is. `exact` keeps the colour under alpha 0, which libwebp otherwise drops.
let encoderReady: Promise<void> | null = null;
async function encodeWebp(rgba: Uint8Array, width: number, height: number, lossless = true): Promise<Uint8Array> {
  encoderReady ??= (async () => {
    const path = createRequire(import.meta.url).resolve('@jsquash/webp/codec/enc/webp_enc_simd.wasm');
    const init = initWebpEncoder as unknown as (m: WebAssembly.Module) => Promise<unknown>;
    await init(await WebAssembly.compile(readFileSync(path)));
  })();
  await encoderReady;
  const data = new Uint8ClampedArray(rgba.buffer, rgba.byteOffset, rgba.byteLength);
  const image = { data, width, height } as ImageData;
  const options = lossless ? { lossless: 1, exact: 1, quality: 0, method: 0 } : { lossless: 0, quality: 90 };
  return new Uint8Array(await encodeWebpWithCodec(image, options));
}

describe('readSog: the splat-transform fixtures against their PLY sources', () => {
  for (const name of FIXTURE_NAMES) {
    const tol = TOLERANCE.fixtures[name];

    it(`${name}.sog decodes within the format's quantisation of ${name}.ply, positions untransformed`, async () => {
      const files = looseFiles(name);
      const meta = metaOf(files);
      const result = await decode(fixture(`${name}.sog`));
      expect(result).toMatchObject({ format: 'sog', kind: '3dgs', declaredCount: tol.count, shDegree: tol.shDegree });
      expect(result.upAxis).toBeNull();
      const d = result.cloud;
      const s = parsePly(fixture(`${name}.ply`)).cloud;
      expect(d.count).toBe(s.count);
      expect(d.shDegree).toBe(s.shDegree);
      // The writer reorders splats along a Morton curve: match each back to its source by position.
      const match = matchByPosition(d, s, { noNearTies: true });

      const step = meta.means.mins.map((min, a) => (meta.means.maxs[a]! - min) / 65535);
      const dcBook = meta.sh0.codebook;
      const scaleBook = meta.scales.codebook as number[];
      let maxLogScale = 0;
      let maxColor = 0;
      let invisible = 0;
      let shSq = 0;
      // Worst error over its bound, per check (< 1 passes): one expect per check, not per splat.
      const worst = { position: 0, scaleEntry: 0, opacity: 0, rotation: 0, colorEntry: 0 };
      const note = (key: keyof typeof worst, ratio: number): void => {
        worst[key] = Math.max(worst[key], ratio);
      };
      for (let i = 0; i < d.count; i++) {
        const j = match[i]!;
        for (let a = 0; a < 3; a++) {
          const x = s.positions[3 * j + a]!;
          const bound = (step[a]! + TOLERANCE.slack) * (1 + Math.abs(x));
          note('position', Math.abs(d.positions[3 * i + a]! - x) / bound);
          // Scales: exactly the codebook entry nearest the source log-scale.
          const logS = Math.log(s.scales[3 * j + a]!);
          const got = Math.log(d.scales[3 * i + a]!);
          note('scaleEntry', Math.abs(got - nearestEntry(scaleBook, logS)) / 1e-5);
          maxLogScale = Math.max(maxLogScale, Math.abs(got - logS));
        }
        note('opacity', Math.abs(d.opacities[i]! - s.opacities[j]!) / TOLERANCE.opacity);
        let dot = 0;
        for (let k = 0; k < 4; k++) dot += d.rotations[4 * i + k]! * s.rotations[4 * j + k]!;
        note('rotation', (2 * Math.acos(Math.min(1, Math.abs(dot)))) / TOLERANCE.rotationRad);
        // The writer's lossless WebP encode (libwebp without `exact`) drops the colour of pixels whose alpha, the
        // opacity byte, is 0: those splats are invisible and their colour is not compared.
        if (s.opacities[j]! * 255 < 1) {
          invisible++;
          note('opacity', d.opacities[i] === 0 ? 0 : Infinity);
          continue;
        }
        for (let c = 0; c < 3; c++) {
          const dc = (s.colors[3 * j + c]! - 0.5) / SH_C0;
          const expected = 0.5 + SH_C0 * nearestEntry(dcBook, dc);
          note('colorEntry', Math.abs(d.colors[3 * i + c]! - expected) / 1e-5);
          maxColor = Math.max(maxColor, Math.abs(d.colors[3 * i + c]! - s.colors[3 * j + c]!));
        }
        if (d.shRest && s.shRest) {
          const n = d.shRest.length / d.count;
          for (let k = 0; k < n; k++) shSq += (d.shRest[n * i + k]! - s.shRest[n * j + k]!) ** 2;
        }
      }
      for (const [key, ratio] of Object.entries(worst)) expect(ratio, key).toBeLessThan(1);
      expect(maxLogScale).toBeLessThan(tol.logScale);
      expect(maxColor).toBeLessThan(tol.color);
      expect(invisible).toBeLessThan(d.count / 20);
      if (tol.shDegree > 0) {
        expect(Math.sqrt(shSq / ((d.count - invisible) * 45))).toBeLessThan(tol.shRms);
      } else {
        expect(d.shRest).toBeNull();
      }
    });

    it(`the unzipped ${name}-sog/meta.json, textures through the resolver, decodes exactly as the .sog`, async () => {
      const files = looseFiles(name);
      const resolver = resolverFor(files);
      const loose = await decode(files.get('meta.json')!, { resolve: resolver });
      const zipped = await decode(fixture(`${name}.sog`));
      expectSameCloud(loose.cloud, zipped.cloud);
      expect(loose).toMatchObject({ format: 'sog', declaredCount: zipped.declaredCount, upAxis: null });
      expect(resolver.asked.sort()).toEqual([...files.keys()].filter((f) => f !== 'meta.json').sort());
    });
  }

  it('reads an archive of the folder itself (meta.json one level down)', async () => {
    const files = looseFiles('guitar-3k');
    const zip = zipSync(Object.fromEntries([...files].map(([f, b]) => [`guitar/${f}`, b])), { level: 0 });
    expectSameCloud((await decode(zip)).cloud, (await decode(fixture('guitar-3k.sog'))).cloud);
  });

  it('reads a first codebook entry of null (a log(0) JSON cannot hold) as the engine does', async () => {
    const files = looseFiles('guitar-3k');
    const meta = metaOf(files);
    const book = meta.scales.codebook as number[];
    const patched = book[1]! + (book[1]! - book[255]!) / 255;
    const withNull = { ...meta, scales: { ...meta.scales, codebook: [null, ...book.slice(1)] } };
    const result = await decodeLoose(withNull, files);
    const reference = (await decodeLoose(meta, files)).cloud;
    let changed = 0;
    let wrong = 0;
    for (let i = 0; i < reference.scales.length; i++) {
      const usesFirst = reference.scales[i] === Math.fround(Math.exp(book[0]!));
      if (usesFirst) changed++;
      if (result.cloud.scales[i] !== (usesFirst ? Math.fround(Math.exp(patched)) : reference.scales[i])) wrong++;
    }
    expect(changed).toBeGreaterThan(0);
    expect(wrong).toBe(0);
  });
});

describe('readSog: version 1 (no codebooks: per-channel mins/maxs)', () => {
  let v2: SplatCloud;
  let v1Meta: Record<string, unknown>;
  let v1Files: Map<string, Uint8Array>;
  let ranges: { scale: number[][]; sh0: number[][]; sh: number[] };

  beforeAll(async () => {
    // Rewrite the sh3-2k textures the version-1 way: means, quats and SH labels are the same in both versions;
    // scales, sh0 and the SH centroids become bytes lerped between mins and maxs (rounded to the nearest).
    const files = looseFiles('sh3-2k');
    const meta = metaOf(files);
    v2 = (await decodeLoose(meta, files)).cloud;
    const img = async (f: string) => decodeWebp(files.get(f)!, f, 1 << 24);
    const [scales, sh0, centroids] = [await img('scales.webp'), await img('sh0.webp'), await img('shN_centroids.webp')];
    const count = meta.count;
    const rangeOf = (values: number[]): [number, number] =>
      values.reduce<[number, number]>(([lo, hi], v) => [Math.min(lo, v), Math.max(hi, v)], [Infinity, -Infinity]);
    const quant = (v: number, [lo, hi]: number[]): number => Math.round(((v - lo) / (hi - lo)) * 255);
    const scaleBook = meta.scales.codebook as number[];
    const dcBook = meta.sh0.codebook;
    const shBook = meta.shN!.codebook;
    // The opacity logit, clamped to ±6 (the bytes 0 and 255 are ∓Infinity in version 2).
    const logitOf = (b: number): number => Math.max(-6, Math.min(6, Math.log(b / 255 / (1 - b / 255))));
    const used = (image: { data: Uint8Array }, c: number, book: number[], n = count): number[] =>
      Array.from({ length: n }, (_, i) => book[image.data[4 * i + c]!]!);
    ranges = {
      scale: [0, 1, 2].map((c) => rangeOf(used(scales, c, scaleBook))),
      sh0: [...[0, 1, 2].map((c) => rangeOf(used(sh0, c, dcBook))), [-6, 6]],
      sh: rangeOf([0, 1, 2].flatMap((c) => used(centroids, c, shBook, centroids.width * centroids.height))),
    };
    const scalesV1 = new Uint8Array(scales.data.length).fill(255);
    const sh0V1 = new Uint8Array(sh0.data.length);
    for (let i = 0; i < count; i++) {
      for (let c = 0; c < 3; c++) {
        scalesV1[4 * i + c] = quant(scaleBook[scales.data[4 * i + c]!]!, ranges.scale[c]!);
        sh0V1[4 * i + c] = quant(dcBook[sh0.data[4 * i + c]!]!, ranges.sh0[c]!);
      }
      sh0V1[4 * i + 3] = quant(logitOf(sh0.data[4 * i + 3]!), ranges.sh0[3]!);
    }
    const centroidsV1 = new Uint8Array(centroids.data.length).fill(255);
    for (let p = 0; p < centroids.width * centroids.height; p++) {
      for (let c = 0; c < 3; c++) centroidsV1[4 * p + c] = quant(shBook[centroids.data[4 * p + c]!]!, ranges.sh);
    }
    v1Files = new Map(files);
    v1Files.set('scales.webp', await encodeWebp(scalesV1, scales.width, scales.height));
    v1Files.set('sh0.webp', await encodeWebp(sh0V1, sh0.width, sh0.height));
    v1Files.set('shN_centroids.webp', await encodeWebp(centroidsV1, centroids.width, centroids.height));
    const shape = [count, 3];
    const minsMaxs = (r: number[][]) => ({ mins: r.map((x) => x[0]), maxs: r.map((x) => x[1]) });
    v1Meta = {
      means: { shape, dtype: 'float32', mins: meta.means.mins, maxs: meta.means.maxs, files: meta.means.files },
      scales: { shape, dtype: 'float32', ...minsMaxs(ranges.scale), files: ['scales.webp'] },
      quats: { shape: [count, 4], dtype: 'uint8', encoding: 'quaternion_packed', files: ['quats.webp'] },
      sh0: { shape: [count, 1, 4], dtype: 'float32', ...minsMaxs(ranges.sh0), files: ['sh0.webp'] },
      shN: {
        shape: [count, 15, 3],
        dtype: 'float32',
        mins: ranges.sh[0],
        maxs: ranges.sh[1],
        quantization: 8,
        files: meta.shN!.files,
      },
    };
  });

  it('decodes within half a version-1 step of the same data read as version 2, bands from the width', async () => {
    const result = await decodeLoose(v1Meta, v1Files);
    expect(result).toMatchObject({ format: 'sog', declaredCount: 2048, shDegree: 3, upAxis: null });
    const d = result.cloud;
    expect(sameFloats(d.positions, v2.positions)).toBe(true);
    expect(sameFloats(d.rotations, v2.rotations)).toBe(true);
    const half = (r: number[]): number => (r[1]! - r[0]!) / 255 / 2 + 1e-5;
    // Worst error in half-steps of its range, per attribute (≤ 1 passes).
    const worst = { scale: 0, color: 0, opacity: 0, sh: 0 };
    for (let i = 0; i < d.count; i++) {
      for (let c = 0; c < 3; c++) {
        const dScale = Math.abs(Math.log(d.scales[3 * i + c]!) - Math.log(v2.scales[3 * i + c]!));
        worst.scale = Math.max(worst.scale, dScale / half(ranges.scale[c]!));
        const dDc = Math.abs(d.colors[3 * i + c]! - v2.colors[3 * i + c]!) / SH_C0;
        worst.color = Math.max(worst.color, dDc / half(ranges.sh0[c]!));
      }
      const sigma = v2.opacities[i]!;
      if (sigma > 0.01 && sigma < 0.99) {
        const logitV2 = Math.log(sigma / (1 - sigma));
        const logitV1 = Math.log(d.opacities[i]! / (1 - d.opacities[i]!));
        worst.opacity = Math.max(worst.opacity, Math.abs(logitV1 - logitV2) / (half(ranges.sh0[3]!) + 1e-4));
      }
    }
    for (let k = 0; k < d.shRest!.length; k++) {
      worst.sh = Math.max(worst.sh, Math.abs(d.shRest![k]! - v2.shRest![k]!) / half(ranges.sh));
    }
    for (const [key, ratio] of Object.entries(worst)) expect(ratio, key).toBeLessThanOrEqual(1);
  });

  it('refuses a version-1 SH centroids image of a width that is no band count', async () => {
    const files = new Map(v1Files);
    files.set('shN_centroids.webp', await encodeWebp(new Uint8Array(100 * 2 * 4), 100, 2));
    await expectCodeAsync(() => decodeLoose(v1Meta, files), 'format-malformed');
  });
});

/** Sets the uncompressed size that the central directory (and local header) declares for `name`. */
function withDeclaredSize(zip: Uint8Array, name: string, size: number): Uint8Array {
  const out = zip.slice();
  const view = new DataView(out.buffer);
  const entry = listZipEntries(out, 'test').find((e) => e.name === name)!;
  view.setUint32(entry.headerOffset + 22, size, true);
  const end = out.length - 22;
  let at = view.getUint32(end + 16, true);
  while (at < end) {
    const nameLength = view.getUint16(at + 28, true);
    const entryName = new TextDecoder().decode(out.subarray(at + 46, at + 46 + nameLength));
    if (entryName === name) view.setUint32(at + 24, size, true);
    at += 46 + nameLength + view.getUint16(at + 30, true) + view.getUint16(at + 32, true);
  }
  return out;
}

describe('readSog: hostile and broken inputs', () => {
  const files = looseFiles('sh3-2k');
  const meta = metaOf(files);
  const sog = fixture('sh3-2k.sog');

  it('zero bytes, garbage bytes, garbage JSON', async () => {
    await expectCodeAsync(() => decode(new Uint8Array(0)), 'format-truncated');
    await expectCodeAsync(() => decode(new Uint8Array(64).map((_, i) => (i * 37 + 11) & 0xff)), 'format-malformed');
    for (const json of ['{"version": 2, "count": ', '{ not json }', '[1, 2, 3]', '{}', '{"version":2}', 'null']) {
      await expectCodeAsync(() => decode(text(json), { resolve: resolverFor(files) }), 'format-malformed');
    }
    await expectCodeAsync(() => decode(new Uint8Array([0x7b, 0xff, 0xfe, 0x7d])), 'format-malformed');
  });

  it('unknown versions are refused by number, before any texture is fetched', async () => {
    for (const version of [3, 99, 0, '2', null]) {
      const resolver = resolverFor(files);
      const err = await expectCodeAsync(
        () => decode(text(JSON.stringify({ ...meta, version })), { resolve: resolver }),
        'format-unsupported-version',
      );
      expect(err.message).toContain(JSON.stringify(version));
      expect(resolver.asked).toEqual([]);
    }
    const zip = zipSync({ 'meta.json': text(JSON.stringify({ ...meta, version: 3 })) });
    await expectCodeAsync(() => decode(zip), 'format-unsupported-version');
  });

  it('a count over maxSplats is refused before any texture is fetched', async () => {
    const resolver = resolverFor(files);
    const err = await expectCodeAsync(
      () => decode(files.get('meta.json')!, { resolve: resolver, maxSplats: 2047 }),
      'format-too-many-splats',
    );
    expect(err.message).toContain('2,048');
    expect(resolver.asked).toEqual([]);
    await expectCodeAsync(() => decode(sog, { maxSplats: 0 }), 'bad-option');
  });

  it('a count larger than the textures hold (48×44 = 2112 pixels), or a non-positive one', async () => {
    const err = await expectCodeAsync(() => decodeLoose({ ...meta, count: 2113 }, files), 'format-malformed');
    expect(err.message).toContain('2113');
    // Fewer splats than the textures hold reads the first ones (the padding texels are not splats).
    expect((await decodeLoose({ ...meta, count: 2047 }, files)).cloud.count).toBe(2047);
    for (const count of [0, -1, 1.5, '2048', 1e300]) {
      const code = count === 1e300 ? 'format-too-many-splats' : 'format-malformed';
      await expectCodeAsync(() => decodeLoose({ ...meta, count }, files), code);
    }
  });

  it('a missing texture: no resolver, a resolver that fails, an archive without the entry', async () => {
    await expectCodeAsync(() => decode(files.get('meta.json')!), 'format-missing-resource');
    const partial = new Map(files);
    partial.delete('quats.webp');
    const err = await expectCodeAsync(() => decodeLoose(meta, partial), 'format-missing-resource');
    expect(err.message).toContain('quats.webp');
    const zip = zipSync(Object.fromEntries(partial), { level: 0 });
    await expectCodeAsync(() => decode(zip), 'format-missing-resource');
    await expectCodeAsync(() => decode(zipSync({ 'other.json': text('{}') })), 'format-malformed');
  });

  it('texture names that would leave the folder are refused', async () => {
    for (const name of ['../quats.webp', '/etc/quats.webp', 'https://example.com/q.webp', 'a\\b.webp', '']) {
      await expectCodeAsync(() => decodeLoose({ ...meta, quats: { files: [name] } }, files), 'format-malformed');
    }
  });

  it('textures whose sizes disagree with each other or with the count', async () => {
    const swapped = new Map(files);
    swapped.set('quats.webp', fixture('guitar-3k-sog/quats.webp')); // 56×56 among 48×44
    await expectCodeAsync(() => decodeLoose(meta, swapped), 'format-malformed');
    // A 16383×16383 canvas in a 30-byte header: refused from the header, before the decoder allocates 1 GB.
    const huge = new Uint8Array(30);
    huge.set(text('RIFF'), 0);
    new DataView(huge.buffer).setUint32(4, 22, true);
    huge.set(text('WEBPVP8L'), 8);
    new DataView(huge.buffer).setUint32(16, 10, true);
    huge[20] = 0x2f;
    new DataView(huge.buffer).setUint32(21, 0x3fff | (0x3fff << 14), true);
    for (const target of ['means_l.webp', 'shN_centroids.webp']) {
      const bomb = new Map(files);
      bomb.set(target, huge);
      await expectCodeAsync(() => decodeLoose(meta, bomb), 'format-malformed');
    }
    const narrow = new Map(files);
    narrow.set('shN_centroids.webp', files.get('shN_labels.webp')!);
    await expectCodeAsync(() => decodeLoose(meta, narrow), 'format-malformed');
  });

  it('broken texture bytes: truncated, not WebP, lossy WebP', async () => {
    for (const cut of [10, 29, 100, files.get('means_u.webp')!.length - 10]) {
      const broken = new Map(files);
      broken.set('means_u.webp', files.get('means_u.webp')!.subarray(0, cut));
      await expectCodeAsync(() => decodeLoose(meta, broken), 'format-malformed');
    }
    const notWebp = new Map(files);
    notWebp.set('sh0.webp', text('GIF89a but not really an image at all'));
    await expectCodeAsync(() => decodeLoose(meta, notWebp), 'format-malformed');
    const lossy = new Map(files);
    lossy.set('quats.webp', await encodeWebp(new Uint8Array(48 * 44 * 4).fill(200), 48, 44, false));
    const err = await expectCodeAsync(() => decodeLoose(meta, lossy), 'format-unsupported');
    expect(err.message).toContain('lossless');
  });

  it('texel values the format does not allow: a quaternion mode under 252, an SH label past the palette', async () => {
    const badQuats = new Map(files);
    badQuats.set('quats.webp', await encodeWebp(new Uint8Array(48 * 44 * 4).fill(128), 48, 44));
    await expectCodeAsync(() => decodeLoose(meta, badQuats), 'format-malformed');
    await expectCodeAsync(() => decodeLoose({ ...meta, shN: { ...meta.shN, count: 10 } }, files), 'format-malformed');
    for (const codebook of [[], new Array(300).fill(0), ['x'], [1, null, 2]]) {
      await expectCodeAsync(() => decodeLoose({ ...meta, sh0: { ...meta.sh0, codebook } }, files), 'format-malformed');
    }
    // A 16-entry codebook indexed by bytes above 15.
    const short = { ...meta, sh0: { ...meta.sh0, codebook: meta.sh0.codebook.slice(0, 16) } };
    await expectCodeAsync(() => decodeLoose(short, files), 'format-malformed');
    await expectCodeAsync(() => decodeLoose({ ...meta, shN: { ...meta.shN, bands: 4 } }, files), 'format-malformed');
  });

  it('zip bombs: an entry declaring a huge size, a tiny deflate stream expanding past what it declares', async () => {
    await expectCodeAsync(() => decode(withDeclaredSize(sog, 'meta.json', 0x7fffffff)), 'archive-too-large');
    // A texture may declare at most what a lossless WebP of 4·count + 4096 pixels can need.
    await expectCodeAsync(() => decode(withDeclaredSize(sog, 'quats.webp', 200 * 1024 * 1024)), 'archive-too-large');
    // meta.json padded with 4 MiB of spaces: stored it declares 4 MiB (over the 1 MiB cap for a meta.json);
    // deflated it is a few KiB, and declared as 20 KB it must stop at the first inflate step past that.
    const padded = new Uint8Array(4 * 1024 * 1024 + 20_000).fill(0x20);
    padded.set(files.get('meta.json')!);
    const stored = zipSync({ ...Object.fromEntries(files), 'meta.json': [padded, { level: 0 }] }, { level: 0 });
    const deflated = zipSync({ ...Object.fromEntries(files), 'meta.json': [padded, { level: 1 }] }, { level: 0 });
    expect(deflated.length - sog.length).toBeLessThan(64 * 1024);
    await expectCodeAsync(() => decode(stored), 'archive-too-large');
    await expectCodeAsync(() => decode(deflated), 'archive-too-large');
    // Stopped at the first inflate step past the declared size (the fuzzer's report times such inputs: speed goals
    // live there and in bench/, not here).
    const err = await expectCodeAsync(() => decode(withDeclaredSize(deflated, 'meta.json', 20_000)), 'archive-corrupt');
    expect(err.message).toContain('inflates past');
  });

  it('the .sog truncated at each entry boundary, and mid-entry', async () => {
    const cuts = new Set<number>([4, 22, sog.length - 23, sog.length - 1]);
    for (const e of listZipEntries(sog, 'SOG')) {
      if (e.headerOffset > 0) cuts.add(e.headerOffset);
      cuts.add(e.headerOffset + 30 + e.name.length + (e.compressedSize >> 1));
    }
    for (const cut of cuts) await expectCodeAsync(() => decode(sog.subarray(0, cut)), 'archive-corrupt');
  });

  it('an aborted signal stops the read', async () => {
    const controller = new AbortController();
    controller.abort();
    await expectCodeAsync(() => decode(sog, { signal: controller.signal }), 'aborted');
  });

  it('only RelightErrors escape, whatever byte of the meta.json is damaged', async () => {
    const source = files.get('meta.json')!;
    for (let at = 0; at < 400; at += 7) {
      const bytes = source.slice();
      bytes[at] = 0x5d; // ']'
      try {
        await decode(bytes, { resolve: resolverFor(files) });
      } catch (e) {
        expect(e).toBeInstanceOf(RelightError);
      }
    }
  });
});
