import { describe, expect, it } from 'vitest';
import { RgbeStreamDecoder, decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { decodeRgbeSource } from '../../src/ibl/rgbe/rgbe-source.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import {
  encodeScanline,
  radianceOf,
  randomQuads,
  rgbeHeaderBytes,
  rng,
  toRgbe,
  writeRgbe,
  type Quad,
  type ScanlineEncoding,
} from '../helpers/rgbe-writer.ts';
import { expectCode } from '../helpers/expect-code.ts';

/** Expected float RGB of quads (file order = output order for `-Y H +X W`). */
function expected(quads: readonly Quad[], divisor: readonly [number, number, number] = [1, 1, 1]): number[] {
  return quads.flatMap((q) => [0, 1, 2].map((c) => Math.fround(radianceOf(q[c], q[3]) / divisor[c])));
}

function image(width: number, height: number, seed = 1): Quad[][] {
  const r = rng(seed);
  return Array.from({ length: height }, () => randomQuads(width, r));
}

const bytes = (...parts: (number[] | Uint8Array)[]) => Uint8Array.from(parts.flatMap((p) => Array.from(p)));

describe('RGBE scanlines', () => {
  it.each<ScanlineEncoding>(['flat', 'rle', 'old-rle'])(
    'decodes %s scanlines to (m+0.5)·2^(e−136) per channel',
    (encoding) => {
      const lines = image(40, 5);
      const out = decodeRgbe(writeRgbe({ resolution: '-Y 5 +X 40', scanlines: lines, encoding }));
      expect(out.width).toBe(40);
      expect(out.height).toBe(5);
      expect(Array.from(out.data)).toEqual(expected(lines.flat()));
    },
  );

  it('gives the same image for flat, new-style and old-style run-length files', () => {
    const lines = image(300, 7, 3);
    const [flat, rle, old] = (['flat', 'rle', 'old-rle'] as const).map((encoding) =>
      writeRgbe({ resolution: '-Y 7 +X 300', scanlines: lines, encoding }),
    );
    expect(rle.length).toBeLessThan(flat.length); // the test data really is compressible
    expect(old.length).toBeLessThan(flat.length);
    const a = decodeRgbe(flat).data;
    expect(Array.from(decodeRgbe(rle).data)).toEqual(Array.from(a));
    expect(Array.from(decodeRgbe(old).data)).toEqual(Array.from(a));
  });

  it('decides the encoding per scanline, so flat, new-style and old-style lines can alternate', () => {
    const lines = image(64, 6, 5);
    const encodings: ScanlineEncoding[] = ['rle', 'flat', 'old-rle', 'flat', 'rle', 'old-rle'];
    const out = decodeRgbe(writeRgbe({ resolution: '-Y 6 +X 64', scanlines: lines, encoding: encodings }));
    expect(Array.from(out.data)).toEqual(expected(lines.flat()));
  });

  it('decodes e = 0 as exactly 0 whatever the mantissas, and e = 255 as a finite value', () => {
    const quads: Quad[] = [
      [200, 100, 50, 0],
      [255, 255, 255, 255],
      [0, 0, 0, 1],
      [128, 64, 32, 136],
    ];
    const out = decodeRgbe(writeRgbe({ resolution: '-Y 1 +X 4', scanlines: [quads], encoding: 'flat' })).data;
    expect(Array.from(out.subarray(0, 3))).toEqual([0, 0, 0]);
    expect(out[3]).toBe(255.5 * 2 ** 119);
    expect(Number.isFinite(out[3])).toBe(true);
    expect(out[6]).toBe(0.5 * 2 ** -135); // a float32 subnormal, kept exactly
    expect(Array.from(out.subarray(9))).toEqual([128.5, 64.5, 32.5]);
  });

  it('round-trips radiance through an RGBE encoder within RGBE precision (1 %)', () => {
    const values = [1e-20, 0.001, 0.18, 1, 3.14159, 42, 11800, 1e30];
    const quads = values.map((v) => toRgbe(v, v / 2, v / 7));
    const out = decodeRgbe(
      writeRgbe({ resolution: `-Y 1 +X ${values.length}`, scanlines: [quads], encoding: 'flat' }),
    ).data;
    values.forEach((v, i) => {
      expect(Math.abs(out[i * 3] - v) / v).toBeLessThan(0.01);
      expect(Math.abs(out[i * 3 + 1] - v / 2) / (v / 2)).toBeLessThan(0.01);
    });
  });

  it('reads scanlines shorter than 8 pixels as flat, even when the first pixel looks like a run-length header', () => {
    const quads: Quad[] = [
      [2, 2, 0, 7],
      [10, 20, 30, 128],
      [2, 2, 0, 7],
      [40, 50, 60, 129],
      [7, 7, 7, 130],
      [9, 9, 9, 131],
      [11, 12, 13, 132],
    ];
    const out = decodeRgbe(writeRgbe({ resolution: '-Y 1 +X 7', scanlines: [quads], encoding: 'flat' }));
    expect(Array.from(out.data)).toEqual(expected(quads));
  });

  it('reads scanlines longer than 32767 pixels as flat, even when the first pixel looks like a run-length header', () => {
    const r = rng(9);
    const quads = randomQuads(32768, r);
    quads[0] = [2, 2, 5, 130];
    const out = decodeRgbe(writeRgbe({ resolution: '-Y 1 +X 32768', scanlines: [quads], encoding: 'flat' }));
    expect(out.width).toBe(32768);
    expect(Array.from(out.data.subarray(0, 6))).toEqual(expected(quads.slice(0, 2)));
    expect(Array.from(out.data)).toEqual(expected(quads));
  });

  it('adds the counts of consecutive old-style run quads as base-256 digits (n, n<<8, n<<16)', () => {
    const p: Quad = [50, 60, 70, 130];
    const q: Quad = [80, 90, 100, 131];
    // p, then 300 repeats = (1,1,1,44)(1,1,1,1); q, then 256 repeats = (1,1,1,0)(1,1,1,1); then p.
    const body = [...p, 1, 1, 1, 44, 1, 1, 1, 1, ...q, 1, 1, 1, 0, 1, 1, 1, 1, ...p];
    const out = decodeRgbe(bytes(rgbeHeaderBytes('-Y 1 +X 559'), body)).data;
    const want = expected([...Array(301).fill(p), ...Array(257).fill(q), p]);
    expect(Array.from(out)).toEqual(want);
    // And the test writer produces exactly these quads for such a line.
    expect(encodeScanline([...Array(301).fill(p), ...Array(257).fill(q), p], 'old-rle')).toEqual(body);
  });

  it('lets an old-style run at the start of a scanline repeat the last pixel of the scanline before', () => {
    const p: Quad = [50, 60, 70, 130];
    const q: Quad = [80, 90, 100, 131];
    const body = [...p, ...q, 1, 1, 1, 2];
    const out = decodeRgbe(bytes(rgbeHeaderBytes('-Y 2 +X 2'), body)).data;
    expect(Array.from(out)).toEqual(expected([p, q, q, q]));
  });

  it('rejects an old-style run before the first pixel of the file', () => {
    const e = expectCode(
      () => decodeRgbe(bytes(rgbeHeaderBytes('-Y 1 +X 3'), [1, 1, 1, 2, 50, 60, 70, 130])),
      'rgbe-bad-scanline',
    );
    expect(e.message).toContain('scanline 0');
  });

  it('rejects a new-style run past the end of the line, naming the scanline', () => {
    const good = encodeScanline(image(8, 1)[0], 'rle');
    // Scanline 1: red plane = a run of 9 in an 8-pixel line.
    const bad = [2, 2, 0, 8, 128 + 9, 77];
    const e = expectCode(() => decodeRgbe(bytes(rgbeHeaderBytes('-Y 3 +X 8'), good, bad, good)), 'rgbe-run-overflow');
    expect(e.message).toContain('scanline 1');
    // The same run split as 5 + 4 overruns at its second part.
    expectCode(
      () => decodeRgbe(bytes(rgbeHeaderBytes('-Y 1 +X 8'), [2, 2, 0, 8, 128 + 5, 1, 128 + 4, 2])),
      'rgbe-run-overflow',
    );
  });

  it('rejects a new-style literal dump past the end of the line', () => {
    const dump = [2, 2, 0, 8, 9, 1, 2, 3, 4, 5, 6, 7, 8, 9];
    const e = expectCode(() => decodeRgbe(bytes(rgbeHeaderBytes('-Y 1 +X 8'), dump)), 'rgbe-run-overflow');
    expect(e.message).toContain('scanline 0');
  });

  it('rejects an old-style run past the end of the line', () => {
    const p: Quad = [50, 60, 70, 130];
    const e = expectCode(
      () => decodeRgbe(bytes(rgbeHeaderBytes('-Y 2 +X 4'), [...p, ...p, ...p, ...p], [...p, 1, 1, 1, 4])),
      'rgbe-run-overflow',
    );
    expect(e.message).toContain('scanline 1');
  });

  it('rejects a run-length header whose length is not the scanline length, and a zero-length dump', () => {
    const e = expectCode(
      () => decodeRgbe(bytes(rgbeHeaderBytes('-Y 1 +X 10'), [2, 2, 0, 9], Array(40).fill(1))),
      'rgbe-bad-scanline',
    );
    expect(e.message).toMatch(/9.*10/);
    expectCode(
      () => decodeRgbe(bytes(rgbeHeaderBytes('-Y 1 +X 8'), [2, 2, 0, 8, 0], Array(40).fill(130))),
      'rgbe-bad-scanline',
    );
  });

  it.each<ScanlineEncoding>(['flat', 'rle', 'old-rle'])(
    'reports a truncated %s file with the scanline it ends in',
    (encoding) => {
      const lines = image(50, 10, 7);
      const file = writeRgbe({ resolution: '-Y 10 +X 50', scanlines: lines, encoding });
      const header = rgbeHeaderBytes('-Y 10 +X 50').length;
      const firstFour = lines.slice(0, 4).reduce((n, l) => n + encodeScanline(l, encoding).length, 0);
      // Cut in the middle of scanline 4, and exactly at its start.
      for (const cut of [header + firstFour + 5, header + firstFour]) {
        const decoder = new RgbeStreamDecoder();
        decoder.push(file.subarray(0, cut));
        expect(decoder.scanlinesDecoded).toBe(4);
        const e = expectCode(() => decoder.finish(), 'rgbe-truncated');
        expect(e.message).toContain('scanline 4 of 10');
      }
    },
  );

  it('reports a file that ends right after its resolution line as truncated in scanline 0', () => {
    const e = expectCode(() => decodeRgbe(Uint8Array.from(rgbeHeaderBytes('-Y 3 +X 3'))), 'rgbe-truncated');
    expect(e.message).toMatch(/need at least|scanline 0 of 3/);
    const s = new RgbeStreamDecoder();
    s.push(Uint8Array.from(rgbeHeaderBytes('-Y 3 +X 3')));
    expect(expectCode(() => s.finish(), 'rgbe-truncated').message).toContain('scanline 0 of 3');
    const noNewline = Uint8Array.from(rgbeHeaderBytes('-Y 3 +X 3').slice(0, -1));
    const t = new RgbeStreamDecoder();
    t.push(noNewline);
    expect(expectCode(() => t.finish(), 'rgbe-truncated').message).toContain('scanline 0 of 3');
  });

  it('rejects an absurd size from the header alone, before any pixel data is read or allocated', () => {
    const decoder = new RgbeStreamDecoder();
    const e = expectCode(() => decoder.push(Uint8Array.from(rgbeHeaderBytes('-Y 100000 +X 100000'))), 'rgbe-too-large');
    expect(e.message).toContain('100000 × 100000');
    expectCode(
      () => new RgbeStreamDecoder().push(Uint8Array.from(rgbeHeaderBytes('-Y 99999999999999 +X 1'))),
      'rgbe-too-large',
    );
    expectCode(
      () => new RgbeStreamDecoder({ maxPixels: 100 }).push(Uint8Array.from(rgbeHeaderBytes('-Y 11 +X 10'))),
      'rgbe-too-large',
    );
    expect(() =>
      new RgbeStreamDecoder({ maxPixels: 110 }).push(Uint8Array.from(rgbeHeaderBytes('-Y 11 +X 10'))),
    ).not.toThrow();
  });

  it('rejects a size that no encoding could fit in the known file size, before allocating', () => {
    const head = Uint8Array.from(rgbeHeaderBytes('-Y 4096 +X 4096'));
    const e = expectCode(() => new RgbeStreamDecoder({ totalBytes: head.length + 100 }).push(head), 'rgbe-truncated');
    expect(e.message).toMatch(/4096 × 4096 pixels need at least \d+ bytes, the file has \d+/);
    // The smallest possible body: one pixel, then runs (1,1,1,n) carrying every line on.
    const p: Quad = [9, 9, 9, 130];
    const minimal = bytes(rgbeHeaderBytes('-Y 3 +X 4'), [...p, 1, 1, 1, 3], [1, 1, 1, 4], [1, 1, 1, 4]);
    expect(Array.from(decodeRgbe(minimal).data)).toEqual(expected(Array(12).fill(p)));
  });

  it('decodes the same image whatever the chunk boundaries', () => {
    const lines = image(33, 9, 11);
    const encodings: ScanlineEncoding[] = ['rle', 'flat', 'old-rle', 'rle', 'rle', 'flat', 'old-rle', 'flat', 'rle'];
    const file = writeRgbe({
      resolution: '-Y 9 +X 33',
      headerLines: ['# a comment', 'FORMAT=32-bit_rle_rgbe', 'EXPOSURE=2'],
      scanlines: lines,
      encoding: encodings,
    });
    const whole = Array.from(decodeRgbe(file).data);
    expect(whole).toEqual(expected(lines.flat(), [2, 2, 2]));
    for (const size of [1, 2, 3, 7, 64, 1000]) {
      const decoder = new RgbeStreamDecoder({ totalBytes: file.length });
      for (let i = 0; i < file.length; i += size) decoder.push(file.subarray(i, i + size));
      expect(decoder.done).toBe(true);
      expect(Array.from(decoder.finish().data)).toEqual(whole);
    }
  });

  it('ignores bytes after the last scanline and reports done as soon as it is read', () => {
    const lines = image(10, 2, 2);
    const file = writeRgbe({ resolution: '-Y 2 +X 10', scanlines: lines });
    const decoder = new RgbeStreamDecoder();
    decoder.push(file);
    expect(decoder.done).toBe(true);
    decoder.push(Uint8Array.of(1, 2, 3, 4, 5));
    expect(Array.from(decoder.finish().data)).toEqual(expected(lines.flat()));
  });

  it('streams a ByteSource and stops pulling chunks once the image is complete', async () => {
    const lines = image(100, 20, 4);
    const file = writeRgbe({ resolution: '-Y 20 +X 100', scanlines: lines });
    const padded = bytes(file, new Uint8Array(5000));
    let pulled = 0;
    const source = {
      totalBytes: padded.length,
      chunks: (async function* () {
        for await (const c of chunksOf(padded, 256)) {
          pulled++;
          yield c;
        }
      })(),
    };
    const progress: number[] = [];
    const out = await decodeRgbeSource(source, { onProgress: (p) => progress.push(p.scanlines) });
    expect(Array.from(out.data)).toEqual(expected(lines.flat()));
    expect(pulled).toBe(Math.ceil(file.length / 256));
    expect(progress.at(-1)).toBe(20);
    const controller = new AbortController();
    controller.abort();
    await expect(
      decodeRgbeSource({ totalBytes: null, chunks: chunksOf(file, 100) }, { signal: controller.signal }),
    ).rejects.toMatchObject({ code: 'aborted' });
  });
});
