import { describe, expect, it } from 'vitest';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';
import { parsePly, PlyStreamParser } from '../../src/loader/ply-parser.ts';
import { packSplats, type PackOptions } from '../../src/loader/splat-packing.ts';
import { STREAMING_PACK_ROWS, streamingPackSink, type StreamPacked } from '../../src/loader/streaming-pack.ts';
import { runLoadPipeline } from '../../src/loader/load-pipeline.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import { mortonReorder } from '../../src/loader/morton-reorder.ts';
import { guessLuminance, guessUpAxis } from '../../src/loader/up-axis.ts';
import type { PackedSplats } from '../../src/loader/packed-splats.ts';

/**
 * The worker packs as it parses (src/loader/streaming-pack.ts): its scene must be bit for bit what packing the
 * whole parsed cloud gives (packSplats), over block boundaries, dropped rows, SH bands that are all zero, a lower
 * SH degree asked for, and a file of unknown size (storage grown as data arrives).
 */

interface FileSpec {
  readonly shRest: number;
  readonly scales?: 2 | 3;
  readonly material?: boolean;
  readonly rows: number;
  /** Zero every f_rest above this many coefficients per channel (bands left out by the trainer). */
  readonly usedPerChannel?: number;
  /** Every 97th row gets a NaN, every 89th a zero quaternion, every 83rd an infinite opacity logit. */
  readonly faults?: boolean;
}

function plyFile(spec: FileSpec, seed: number): Uint8Array {
  const names = gaussianProperties({
    shRest: spec.shRest,
    ...(spec.scales ? { scales: spec.scales } : {}),
    ...(spec.material ? { material: true } : {}),
  });
  const random = rng(seed);
  const perChannel = spec.shRest / 3;
  const rows = Array.from({ length: spec.rows }, (_, r) => {
    const row = randomRow(names, random);
    names.forEach((name, i) => {
      const m = /^f_rest_(\d+)$/.exec(name);
      if (m && spec.usedPerChannel !== undefined && Number(m[1]) % perChannel >= spec.usedPerChannel) row[i] = 0;
    });
    if (spec.faults) {
      if (r % 97 === 5) row[names.indexOf('scale_1')] = Number.NaN;
      if (r % 89 === 3) for (const q of ['rot_0', 'rot_1', 'rot_2', 'rot_3']) row[names.indexOf(q)] = 0;
      if (r % 83 === 1) row[names.indexOf('opacity')] = Number.POSITIVE_INFINITY;
    }
    return row;
  });
  return writePly('binary_little_endian', [floatElement(names, rows)]);
}

function streamPack(bytes: Uint8Array, options: PackOptions, knownSize: boolean): StreamPacked {
  const parser = new PlyStreamParser(knownSize ? { totalBytes: bytes.length } : {}, streamingPackSink(options));
  // Chunks that cut records: 1 MiB minus a few bytes.
  for (let i = 0; i < bytes.length && !parser.done; i += (1 << 20) - 13)
    parser.push(bytes.subarray(i, Math.min(bytes.length, i + (1 << 20) - 13)));
  return parser.finish().cloud;
}

/** Index of the first word where two arrays differ (-1: none); a loop, since deep equality of 10⁶ numbers is slow. */
function firstDifference(a: Uint32Array | Float32Array, b: Uint32Array | Float32Array): number {
  const x = new Uint32Array(a.buffer, a.byteOffset, a.length),
    y = new Uint32Array(b.buffer, b.byteOffset, b.length);
  if (x.length !== y.length) return Math.min(x.length, y.length);
  for (let i = 0; i < x.length; i++) if (x[i] !== y[i]) return i;
  return -1;
}

function expectSameScene(got: PackedSplats, want: PackedSplats): void {
  const { streams: gotStreams, ...gotRest } = got;
  const { streams: wantStreams, ...wantRest } = want;
  expect(gotRest).toEqual(wantRest);
  expect(Object.keys(gotStreams).sort()).toEqual(Object.keys(wantStreams).sort());
  for (const [name, stream] of Object.entries(wantStreams)) {
    const mine = gotStreams[name as keyof typeof gotStreams]!;
    expect(mine.stride, name).toBe(stream.stride);
    expect(mine.data.constructor, name).toBe(stream.data.constructor);
    expect(mine.data.length, name).toBe(stream.data.length);
    // Compared as words, so a float stream must match bit for bit.
    expect(firstDifference(mine.data, stream.data), name).toBe(-1);
  }
}

const ROWS = 2 * STREAMING_PACK_ROWS + 1234;
const CASES: { name: string; spec: FileSpec; options: PackOptions }[] = [
  { name: 'Ref-Gaussian, SH3', spec: { shRest: 45, scales: 2, material: true, rows: ROWS }, options: {} },
  {
    name: '3DGS, SH3, with dropped rows and infinite logits',
    spec: { shRest: 45, rows: ROWS, faults: true },
    options: {},
  },
  { name: '2DGS, SH1', spec: { shRest: 9, scales: 2, rows: STREAMING_PACK_ROWS + 1 }, options: {} },
  {
    name: '3DGS, SH3 in the file but bands 2 and 3 all zero (odd half count: padding)',
    spec: { shRest: 45, rows: ROWS, usedPerChannel: 3 },
    options: {},
  },
  { name: '3DGS, SH3 with SH degree 1 asked for', spec: { shRest: 45, rows: ROWS }, options: { maxShDegree: 1 } },
  { name: '3DGS, SH2 with SH degree 0 asked for', spec: { shRest: 24, rows: 999 }, options: { maxShDegree: 0 } },
];

describe('StreamingPackSink', () => {
  CASES.forEach(({ name, spec, options }, k) => {
    for (const knownSize of [true, false]) {
      it(`${name}, file size ${knownSize ? 'known' : 'unknown'}: the scene packSplats gives, and the up-axis input of the parsed cloud`, () => {
        const bytes = plyFile(spec, 40 + k);
        const cloud = parsePly(bytes).cloud;
        const streamed = streamPack(bytes, options, knownSize);
        expectSameScene(streamed.packed, packSplats(cloud, options));
        const input = streamed.upAxisInput!;
        expect(input.count).toBe(cloud.count);
        expect(firstDifference(input.positions, cloud.positions)).toBe(-1);
        expect(firstDifference(input.opacities, cloud.opacities)).toBe(-1);
        // The colours as the guess reads them: their luminance, computed the guess's way.
        expect('luminance' in input).toBe(true);
        const luminance = 'luminance' in input ? input.luminance : new Float64Array(0);
        const c = cloud.colors;
        const want = Float64Array.from({ length: cloud.count }, (_, i) =>
          guessLuminance(c[i * 3], c[i * 3 + 1], c[i * 3 + 2]),
        );
        const bits = (a: Float64Array) => new Uint32Array(a.buffer, a.byteOffset, a.length * 2);
        expect(luminance.length).toBe(cloud.count);
        expect(firstDifference(bits(luminance), bits(want))).toBe(-1);
        expect(guessUpAxis(input)).toEqual(guessUpAxis(cloud));
      });
    }
  });

  it('rejects an SH degree or splat limit outside its domain with a typed error: packer, parser and load pipeline', async () => {
    const bytes = plyFile({ shRest: 9, scales: 2, rows: 10 }, 1);
    const cloud = parsePly(bytes).cloud;
    for (const maxShDegree of [-1, 1.5, Number.NaN, 4])
      expect(() => packSplats(cloud, { maxShDegree })).toThrow(expect.objectContaining({ code: 'bad-option' }));
    for (const maxSplats of [0, 2.5, Number.NaN])
      expect(() => parsePly(bytes, { maxSplats })).toThrow(expect.objectContaining({ code: 'bad-option' }));
    for (const options of [
      { maxShDegree: -1 },
      { maxShDegree: 1.5 },
      { maxShDegree: Number.NaN },
      { maxShDegree: 4 },
      { maxSplats: 0 },
      { maxSplats: 2.5 },
    ]) {
      await expect(
        runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, options),
      ).rejects.toMatchObject({ code: 'bad-option' });
    }
    expect(
      (await runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, { maxShDegree: 0, maxSplats: 10 }))
        .packed.shDegree,
    ).toBe(0);
  });

  it('the load pipeline gives the scene of parse → pack → Morton reorder, and the same up axis', async () => {
    const bytes = plyFile({ shRest: 45, scales: 2, material: true, rows: ROWS, faults: true }, 7);
    const cloud = parsePly(bytes).cloud;
    const result = await runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes, 65536 + 3) }, {});
    expectSameScene(result.packed, mortonReorder(packSplats(cloud)));
    expect(result.upAxis).toBe(guessUpAxis(cloud).axis);
  });
});
