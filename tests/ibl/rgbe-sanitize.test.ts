import { describe, expect, it } from 'vitest';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { sanitizeRadiance } from '../../src/ibl/rgbe/rgbe-sanitize.ts';
import { radianceStats } from '../../src/ibl/rgbe/rgbe-stats.ts';
import { writeRgbe, type Quad } from '../helpers/rgbe-writer.ts';

describe('radiance sanitiser', () => {
  it('replaces NaN, ±Inf and negatives and counts the texels that had each', () => {
    const data = Float32Array.from([
      1,
      2,
      3, // clean
      NaN,
      0.5,
      -1, // NaN and negative in one texel
      Infinity,
      4,
      5, // +Inf
      -Infinity,
      6,
      7, // −Inf
      -0,
      -1e-30,
      8, // −0 is left alone, a tiny negative is not
      9,
      10,
      NaN, // NaN
    ]);
    const counts = sanitizeRadiance(data);
    expect(counts).toEqual({ nan: 2, inf: 2, negative: 2 });
    expect(Array.from(data)).toEqual([1, 2, 3, 0, 0.5, 0, 9, 4, 5, 0, 6, 7, -0, 0, 8, 9, 10, 0]);
    expect(data.every(Number.isFinite)).toBe(true);
    expect(Array.from(data).every((v) => v >= 0)).toBe(true);
  });

  it('replaces +Inf by the brightest finite value of the same channel, or 0 when the channel has none', () => {
    const data = Float32Array.from([Infinity, Infinity, 1, 5, Infinity, 2, 3, Infinity, 4]);
    sanitizeRadiance(data);
    expect(Array.from(data)).toEqual([5, 0, 1, 5, 0, 2, 3, 0, 4]);
  });

  it('leaves clean data untouched and reports zero counts', () => {
    const data = Float32Array.from({ length: 300 }, (_, i) => i * 0.37);
    const copy = Float32Array.from(data);
    expect(sanitizeRadiance(data)).toEqual({ nan: 0, inf: 0, negative: 0 });
    expect(data).toEqual(copy);
  });

  it('counts the Inf and NaN an EXPOSURE of 0 makes out of a decode, and the Inf of an overflowing exposure', () => {
    const quads: Quad[] = [
      [100, 50, 25, 130],
      [0, 0, 0, 0],
      [255, 255, 255, 255],
    ];
    const zero = decodeRgbe(
      writeRgbe({ headerLines: ['EXPOSURE=0'], resolution: '-Y 1 +X 3', scanlines: [quads], encoding: 'flat' }),
    );
    expect(zero.data[0]).toBe(Infinity);
    expect(zero.data[3]).toBeNaN(); // stored 0 / exposure 0
    expect(sanitizeRadiance(zero.data)).toEqual({ nan: 1, inf: 2, negative: 0 });
    expect(zero.data.every(Number.isFinite)).toBe(true);

    const tiny = decodeRgbe(
      writeRgbe({ headerLines: ['EXPOSURE=1e-3'], resolution: '-Y 1 +X 3', scanlines: [quads], encoding: 'flat' }),
    );
    expect(tiny.data[6]).toBe(Infinity); // 1.7e38 / 1e-3 is past float32
    expect(tiny.data[0]).toBeCloseTo((100.5 * 2 ** -6) / 1e-3, 2);
    const counts = sanitizeRadiance(tiny.data);
    expect(counts).toEqual({ nan: 0, inf: 1, negative: 0 });
    expect(tiny.data[6]).toBe(tiny.data[0]); // the brightest finite red
  });

  it('gives negative radiance for a negative EXPOSURE, which the sanitiser then zeroes and counts', () => {
    const quads: Quad[] = [
      [100, 50, 25, 130],
      [10, 20, 30, 128],
    ];
    const img = decodeRgbe(
      writeRgbe({ headerLines: ['EXPOSURE=-2'], resolution: '-Y 1 +X 2', scanlines: [quads], encoding: 'flat' }),
    );
    expect(img.data[0]).toBeLessThan(0);
    expect(sanitizeRadiance(img.data)).toEqual({ nan: 0, inf: 0, negative: 2 });
  });
});

describe('radiance stats', () => {
  it('reports per-channel min, max and mean', () => {
    const s = radianceStats({
      width: 2,
      height: 2,
      data: Float32Array.from([1, 10, 100, 3, 30, 300, 0, 0, 0, 4, 40, 400]),
    });
    expect(s).toEqual({ min: [0, 0, 0], max: [4, 40, 400], mean: [2, 20, 200] });
  });
});
