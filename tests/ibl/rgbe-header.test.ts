import { describe, expect, it } from 'vitest';
import { RgbeStreamDecoder, decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { MAX_RGBE_HEADER_BYTES, scanRgbeHeader } from '../../src/ibl/rgbe/rgbe-header.ts';
import { radianceOf, rgbeHeaderBytes, writeRgbe, type Quad } from '../helpers/rgbe-writer.ts';
import { expectCode } from '../helpers/expect-code.ts';

const text = (s: string) => Uint8Array.from(s, (c) => c.charCodeAt(0));
const PIXELS: Quad[] = [
  [100, 50, 25, 130],
  [200, 150, 100, 131],
];
const file = (headerLines: string[], magic = '#?RADIANCE') =>
  writeRgbe({ magic, headerLines, resolution: '-Y 1 +X 2', scanlines: [PIXELS], encoding: 'flat' });
const stored = PIXELS.flatMap((q) => [0, 1, 2].map((c) => radianceOf(q[c], q[3])));

describe('RGBE header', () => {
  it.each(['#?RADIANCE', '#?RGBE'])('accepts the %s magic line and reports the program type', (magic) => {
    const out = decodeRgbe(file(['FORMAT=32-bit_rle_rgbe'], magic));
    expect(out.header.programType).toBe(magic.slice(2));
    expect(Array.from(out.data)).toEqual(stored);
  });

  it.each([
    ['a PLY file', 'ply\nformat ascii 1.0\n'],
    ['a PPM', 'P6\n2 1\n255\n'],
    ['a shebang-like line', '#!RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n'],
    ['a bare program name', 'RADIANCE\n\n-Y 1 +X 2\n'],
    ['an empty program type', '#?\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n'],
    ['an empty file', ''],
    ['a lone "#"', '#'],
  ])('rejects %s as rgbe-not-rgbe', (_, content) => {
    expectCode(() => decodeRgbe(text(content)), 'rgbe-not-rgbe');
  });

  it('rejects a wrong magic from the first bytes pushed, without waiting for the rest', () => {
    expectCode(() => new RgbeStreamDecoder().push(text('PK')), 'rgbe-not-rgbe');
    expect(() => new RgbeStreamDecoder().push(text('#?RAD'))).not.toThrow();
  });

  it('accepts a header without FORMAT (Radiance assumes RGBE), comments and other lines, and keeps them', () => {
    const out = decodeRgbe(
      file(['# made by a test', 'SOFTWARE=relight tests', 'pfilt -x /2 -y /2', 'VIEW= -vta -vh 180']),
    );
    expect(out.header.format).toBe('32-bit_rle_rgbe');
    expect(out.header.otherLines).toEqual([
      '# made by a test',
      'SOFTWARE=relight tests',
      'pfilt -x /2 -y /2',
      'VIEW= -vta -vh 180',
    ]);
    expect(Array.from(out.data)).toEqual(stored);
  });

  it('rejects FORMAT=32-bit_rle_xyze with a clear message, and any other format', () => {
    const e = expectCode(() => decodeRgbe(file(['FORMAT=32-bit_rle_xyze'])), 'rgbe-unsupported-format');
    expect(e.message).toContain('xyze');
    expectCode(() => decodeRgbe(file(['FORMAT=ascii'])), 'rgbe-unsupported-format');
  });

  it('multiplies EXPOSURE lines in any float notation and divides the stored values by the product', () => {
    const out = decodeRgbe(
      file(['FORMAT=32-bit_rle_rgbe', 'EXPOSURE=2', 'EXPOSURE= 5.0e-1', 'EXPOSURE=.25', 'EXPOSURE=1.000000e+00']),
    );
    expect(out.header.exposure).toBe(0.25);
    expect(Array.from(out.data)).toEqual(stored.map((v) => Math.fround(v / 0.25)));
  });

  it('multiplies COLORCORR lines per channel and divides each channel by its product', () => {
    const out = decodeRgbe(file(['COLORCORR=2 1 0.5', 'COLORCORR= 1.5 4 1 ', 'EXPOSURE=2']));
    expect(out.header.colorCorrection).toEqual([3, 4, 0.5]);
    const div = [6, 8, 1];
    expect(Array.from(out.data)).toEqual(stored.map((v, i) => Math.fround(v / div[i % 3])));
  });

  it('reports PIXASPECT (cumulative) and PRIMARIES without applying them', () => {
    const out = decodeRgbe(
      file(['PIXASPECT=2', 'PIXASPECT=0.75', 'PRIMARIES= 0.64 0.33 0.3 0.6 0.15 0.06 0.3127 0.329']),
    );
    expect(out.header.pixelAspect).toBe(1.5);
    expect(out.header.primaries).toEqual([0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.329]);
    expect(Array.from(out.data)).toEqual(stored);
  });

  it.each(['EXPOSURE=abc', 'EXPOSURE=', 'EXPOSURE=1.5x', 'EXPOSURE=1e999', 'COLORCORR=1 2', 'PRIMARIES=1 2 3'])(
    'rejects the header line %s as rgbe-malformed-header',
    (line) => {
      expectCode(() => decodeRgbe(file([line])), 'rgbe-malformed-header');
    },
  );

  it('accepts CRLF line ends in the header and resolution line', () => {
    const body = PIXELS.flat();
    const out = decodeRgbe(
      Uint8Array.from([...text('#?RADIANCE\r\nFORMAT=32-bit_rle_rgbe\r\n\r\n-Y 1 +X 2\r\n'), ...body]),
    );
    expect(Array.from(out.data)).toEqual(stored);
  });

  it.each([
    ['a file that ends inside the header', '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n'],
    ['a file that ends after the blank line', '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n'],
    ['pixels straight after the blank line', '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n\x80\x40\x20\x82\n'],
    ['a resolution line with a Z axis', '#?RADIANCE\n\n-Y 1 +Z 2\n\x80\x40\x20\x82'],
  ])('reports %s as rgbe-missing-resolution', (_, content) => {
    expectCode(() => decodeRgbe(text(content)), 'rgbe-missing-resolution');
  });

  it.each(['-Y 0 +X 2', '-Y 2 -Y 2', 'Y 1 X 2', '-Y -1 +X 2'])(
    'rejects the resolution line "%s" as rgbe-bad-resolution',
    (line) => {
      expectCode(
        () => decodeRgbe(Uint8Array.from([...rgbeHeaderBytes(line), ...PIXELS.flat()])),
        'rgbe-bad-resolution',
      );
    },
  );

  it('gives up on a header longer than 64 KiB without its blank line', () => {
    const long = text('#?RADIANCE\n' + '# padding\n'.repeat(MAX_RGBE_HEADER_BYTES / 10 + 1));
    expectCode(() => new RgbeStreamDecoder().push(long), 'rgbe-malformed-header');
  });

  it('waits for more bytes while the header is incomplete and reports where the pixels start', () => {
    const bytes = file(['FORMAT=32-bit_rle_rgbe']);
    const headerLength = rgbeHeaderBytes('-Y 1 +X 2').length;
    expect(scanRgbeHeader(bytes.subarray(0, headerLength - 1), false)).toBeNull();
    const scan = scanRgbeHeader(bytes, false)!;
    expect(scan.dataOffset).toBe(headerLength);
    expect(scan.header).toMatchObject({
      width: 2,
      height: 1,
      orientation: '-Y +X',
      exposure: 1,
      scanlines: 1,
      scanlineLength: 2,
    });
  });
});
