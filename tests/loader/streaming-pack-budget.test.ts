import { describe, expect, it } from 'vitest';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';
import { PlyStreamParser } from '../../src/loader/ply-parser.ts';
import { packSplats, type PackOptions } from '../../src/loader/splat-packing.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { streamingPackSink, type StreamPacked } from '../../src/loader/streaming-pack.ts';
import { isRelightError } from '../../src/errors.ts';

/**
 * The worker's pack under a GPU budget (PackOptions.maxStreamBytes, the device's largest storage buffer): SH bands
 * are dropped, highest first, until the SH stream fits, the lower bands kept bit for bit as packSplats keeps them at
 * that degree; a scene whose records cannot fit is refused with 'scene-too-large' before its rows are read.
 */
const ROWS = 1000;

function sh3File(rows: number): Uint8Array {
  const names = gaussianProperties({ shRest: 45 });
  const random = rng(7);
  return writePly('binary_little_endian', [
    floatElement(
      names,
      Array.from({ length: rows }, () => randomRow(names, random)),
    ),
  ]);
}

function streamPack(bytes: Uint8Array, options: PackOptions, knownSize: boolean): StreamPacked {
  const parser = new PlyStreamParser(knownSize ? { totalBytes: bytes.length } : {}, streamingPackSink(options));
  for (let i = 0; i < bytes.length && !parser.done; i += 4093) parser.push(bytes.subarray(i, i + 4093));
  return parser.finish().cloud;
}

describe('streaming pack under a GPU stream bound', () => {
  const file = sh3File(ROWS);
  // SH stream bytes per splat at degrees 3, 2, 1: 92, 48, 20; records of 3DGS: 28.
  for (const [bytes, degree] of [
    [92 * ROWS, 3],
    [92 * ROWS - 1, 2],
    [48 * ROWS - 1, 1],
    [28 * ROWS, 1],
  ] as const) {
    for (const knownSize of [true, false]) {
      it(`${bytes} bytes per stream keeps SH degree ${degree} (size ${knownSize ? 'known' : 'unknown'})`, () => {
        const { packed } = streamPack(file, { maxStreamBytes: bytes }, knownSize);
        expect(packed.shDegree).toBe(degree);
        expect(packed.fileShDegree).toBe(degree < 3 ? 3 : undefined);
        const reference = packSplats(parsePly(file).cloud, { maxShDegree: degree });
        expect(packed.streams.records.data).toEqual(reference.streams.records.data);
        if (degree > 0) expect(packed.streams.shRest!.data).toEqual(reference.streams.shRest!.data);
        else expect(packed.streams.shRest).toBeUndefined();
      });
    }
  }

  it('the page’s max-sh-degree cut is reported the same way', () => {
    const { packed } = streamPack(file, { maxShDegree: 1 }, true);
    expect([packed.shDegree, packed.fileShDegree]).toEqual([1, 3]);
  });

  for (const knownSize of [true, false]) {
    it(`records over the bound are refused with scene-too-large (size ${knownSize ? 'known' : 'unknown'})`, () => {
      let error: unknown = null;
      try {
        streamPack(file, { maxStreamBytes: 28 * ROWS - 4 }, knownSize);
      } catch (e) {
        error = e;
      }
      expect(isRelightError(error) && error.code).toBe('scene-too-large');
      expect(String((error as Error).message)).toContain(`records buffer of ${28 * ROWS} bytes`);
    });
  }
});
