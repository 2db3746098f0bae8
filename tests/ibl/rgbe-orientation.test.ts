import { describe, expect, it } from 'vitest';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { RGBE_ORIENTATIONS, type RgbeOrientation } from '../../src/ibl/rgbe/rgbe-orientation.ts';
import { radianceOf, randomQuads, rng, writeRgbe, type Quad } from '../helpers/rgbe-writer.ts';

// The picture, as it must come out (top row first, left to right):
//     a b c
//     d e f
// Each label is a distinct quad; its red channel identifies it after decoding.
const LABELS = 'abcdef';
const quadOf = (label: string): Quad => [10 + 20 * LABELS.indexOf(label), 33, 44, 130];
const labelOf = (red: number): string =>
  [...LABELS].find((l) => Math.fround(radianceOf(quadOf(l)[0], 130)) === red) ?? '?';

// How each orientation stores that picture: the file's scanlines in order, written out by hand from
// Radiance's definition (origin lower left, +X right, +Y up; the first axis is the one scanlines advance along).
const FILE_ORDER: [string, string[]][] = [
  ['-Y 2 +X 3', ['abc', 'def']], // rows top→bottom, left→right (standard)
  ['-Y 2 -X 3', ['cba', 'fed']], // rows top→bottom, right→left
  ['+Y 2 +X 3', ['def', 'abc']], // rows bottom→top, left→right
  ['+Y 2 -X 3', ['fed', 'cba']], // rows bottom→top, right→left
  ['+X 3 +Y 2', ['da', 'eb', 'fc']], // columns left→right, each bottom→top
  ['+X 3 -Y 2', ['ad', 'be', 'cf']], // columns left→right, each top→bottom
  ['-X 3 +Y 2', ['fc', 'eb', 'da']], // columns right→left, each bottom→top
  ['-X 3 -Y 2', ['cf', 'be', 'ad']], // columns right→left, each top→bottom
];

describe('RGBE orientation', () => {
  it('covers all eight orientations', () => {
    expect(Object.keys(RGBE_ORIENTATIONS).sort()).toEqual(FILE_ORDER.map(([r]) => r.replace(/ \d+/g, '')).sort());
  });

  it.each(FILE_ORDER)(
    'puts every pixel of a "%s" file where it belongs: top row first, left to right',
    (resolution, scanlines) => {
      const file = writeRgbe({
        resolution,
        scanlines: scanlines.map((line) => [...line].map(quadOf)),
        encoding: 'flat',
      });
      const out = decodeRgbe(file);
      expect(out.width).toBe(3);
      expect(out.height).toBe(2);
      expect(out.header.orientation).toBe(resolution.replace(/ \d+/g, ''));
      expect(out.header.scanlines).toBe(scanlines.length);
      expect(out.header.scanlineLength).toBe(scanlines[0].length);
      const grid = Array.from({ length: 6 }, (_, i) => labelOf(out.data[i * 3])).join('');
      expect(grid).toBe('abcdef');
    },
  );

  it('maps a run-length encoded X-first file onto the same picture as its standard form', () => {
    // 20 wide, 12 high: X-first scanlines hold 12 pixels, long enough for new-style RLE.
    const W = 20,
      H = 12;
    const r = rng(21);
    const picture = Array.from({ length: H }, () => randomQuads(W, r)); // picture[row][col], top row first
    const standard = decodeRgbe(writeRgbe({ resolution: `-Y ${H} +X ${W}`, scanlines: picture })).data;
    const cases: [RgbeOrientation, (s: number, p: number) => Quad, number, number][] = [
      ['+X -Y', (s, p) => picture[p][s], W, H],
      ['-X +Y', (s, p) => picture[H - 1 - p][W - 1 - s], W, H],
      ['+Y -X', (s, p) => picture[H - 1 - s][W - 1 - p], H, W],
    ];
    for (const [o, at, n, len] of cases) {
      const scanlines = Array.from({ length: n }, (_, s) => Array.from({ length: len }, (_, p) => at(s, p)));
      const [a1, a2] = o.split(' ');
      const resolution = `${a1} ${a1.endsWith('X') ? W : H} ${a2} ${a2.endsWith('X') ? W : H}`;
      const out = decodeRgbe(writeRgbe({ resolution, scanlines, encoding: 'rle' }));
      expect([out.width, out.height]).toEqual([W, H]);
      expect(Array.from(out.data)).toEqual(Array.from(standard));
    }
  });
});
