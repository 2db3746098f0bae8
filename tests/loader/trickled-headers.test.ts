import { describe, expect, it } from 'vitest';
import { RelightError } from '../../src/errors.ts';
import { decodeRgbeSource } from '../../src/ibl/rgbe/rgbe-source.ts';
import { readSplatSource } from '../../src/loader/formats/read-source.ts';
import { SplatCloudBuilder } from '../../src/loader/splat-cloud.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';
import { rgbeHeaderBytes } from '../helpers/rgbe-writer.ts';

/**
 * Headers that arrive a byte at a time (a server trickling its response) must read as they do whole. Both readers
 * once re-copied and re-scanned the header from its start with every chunk, quadratic in its size: a 60 kB RGBE
 * header of short lines took minutes. Each case here is a header near the 64 KiB limit, in one-byte chunks.
 */
const outcome = async (run: () => Promise<unknown>): Promise<string> => {
  try {
    await run();
    return 'ok';
  } catch (e) {
    return e instanceof RelightError ? e.code : `untyped: ${String(e)}`;
  }
};

const sink = (map: ConstructorParameters<typeof SplatCloudBuilder>[0], n: number | null) =>
  new SplatCloudBuilder(map, n);

describe('headers trickled a byte at a time', () => {
  it('PLY: a header with a 60 kB comment line, and one with 3,000 comment lines, read as they do whole', async () => {
    const names = gaussianProperties();
    const random = rng(7);
    const rows = Array.from({ length: 4 }, () => randomRow(names, random));
    for (const comments of [['x'.repeat(60_000)], Array.from({ length: 3000 }, (_, i) => `c${i}`)]) {
      const bytes = writePly('binary_little_endian', [floatElement(names, rows)], { comments });
      const read = (chunk: number) =>
        readSplatSource({ totalBytes: bytes.length, chunks: chunksOf(bytes, chunk) }, sink).then((r) => r.cloud);
      const whole = await read(bytes.length);
      const trickled = await read(1);
      expect(trickled.count).toBe(4);
      expect(Array.from(trickled.positions)).toEqual(Array.from(whole.positions));
    }
  });

  it('PLY: a header past the limit fails as it does whole', async () => {
    const bytes = new TextEncoder().encode(`ply\nformat ascii 1.0\ncomment ${'y'.repeat(70_000)}\nend_header\n`);
    const read = (chunk: number) =>
      outcome(() => readSplatSource({ totalBytes: bytes.length, chunks: chunksOf(bytes, chunk) }, sink));
    expect(await read(1)).toBe(await read(bytes.length));
    expect(await read(1)).toBe('ply-missing-end-header');
  });

  it('RGBE: a header of 5,000 lines decodes as it does whole; one with no blank line fails as it does whole', async () => {
    const header = rgbeHeaderBytes('-Y 1 +X 2', ['FORMAT=32-bit_rle_rgbe', ...Array(5000).fill('EXPOSURE=1')]);
    const pixels = [128, 64, 32, 129, 10, 20, 30, 130];
    const file = Uint8Array.from([...header, ...pixels]);
    const decode = (bytes: Uint8Array, chunk: number) =>
      decodeRgbeSource({ totalBytes: bytes.length, chunks: chunksOf(bytes, chunk) });
    const whole = await decode(file, file.length);
    const trickled = await decode(file, 1);
    expect(Array.from(trickled.data)).toEqual(Array.from(whole.data));
    const unfinished = new TextEncoder().encode(`#?RADIANCE\n${'EXPOSURE=1\n'.repeat(5400)}`);
    expect(await outcome(() => decode(unfinished, 1))).toBe(await outcome(() => decode(unfinished, unfinished.length)));
  });
});
