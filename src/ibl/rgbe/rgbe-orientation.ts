import { RelightError } from '../../errors.ts';

/**
 * The resolution line of a Radiance picture (`resolu.h`): two signed axes, the first being the slow one (the axis
 * the scanlines advance along), the second the axis along a scanline. The number after X is always the picture's
 * width and the number after Y its height, whichever comes first. The picture has its origin at the lower left,
 * +X to the right and +Y up; a `-` means the file walks that axis from the high end.
 *
 * Written without the sizes, e.g. `-Y +X` for the standard `-Y H +X W`.
 */
export type RgbeOrientation = '-Y +X' | '-Y -X' | '+Y +X' | '+Y -X' | '+X +Y' | '+X -Y' | '-X +Y' | '-X -Y';

interface OrientationRule {
  /** The first axis is Y: file scanlines are picture rows. Otherwise they are picture columns. */
  readonly scanlinesAreRows: boolean;
  /** File order walks X from the right edge (XDECR). */
  readonly xFromRight: boolean;
  /** File order walks Y from the top edge (YDECR); +Y is up, so `-Y` starts at the top. */
  readonly yFromTop: boolean;
}

/**
 * All eight orientations. For file scanline `s` and pixel `p` along it, in a W×H picture, the output pixel (always
 * top row first, left to right, +Y up) is:
 *
 * | resolution line | scanline s, pixel p → output (row, col) | what it is                            |
 * |-----------------|------------------------------------------|---------------------------------------|
 * | `-Y H +X W`     | (s, p)                                   | standard: rows top→bottom, left→right |
 * | `-Y H -X W`     | (s, W−1−p)                               | mirrored left↔right                   |
 * | `+Y H +X W`     | (H−1−s, p)                               | mirrored top↔bottom (bottom row first)|
 * | `+Y H -X W`     | (H−1−s, W−1−p)                           | rotated 180°                          |
 * | `+X W +Y H`     | (H−1−p, s)                               | columns left→right, each bottom→top   |
 * | `+X W -Y H`     | (p, s)                                   | columns left→right, each top→bottom (transposed) |
 * | `-X W +Y H`     | (H−1−p, W−1−s)                           | columns right→left, each bottom→top   |
 * | `-X W -Y H`     | (p, W−1−s)                               | columns right→left, each top→bottom   |
 *
 * For the X-first forms a file scanline holds H pixels and there are W of them.
 */
export const RGBE_ORIENTATIONS: Readonly<Record<RgbeOrientation, OrientationRule>> = {
  '-Y +X': { scanlinesAreRows: true, xFromRight: false, yFromTop: true },
  '-Y -X': { scanlinesAreRows: true, xFromRight: true, yFromTop: true },
  '+Y +X': { scanlinesAreRows: true, xFromRight: false, yFromTop: false },
  '+Y -X': { scanlinesAreRows: true, xFromRight: true, yFromTop: false },
  '+X +Y': { scanlinesAreRows: false, xFromRight: false, yFromTop: false },
  '+X -Y': { scanlinesAreRows: false, xFromRight: false, yFromTop: true },
  '-X +Y': { scanlinesAreRows: false, xFromRight: true, yFromTop: false },
  '-X -Y': { scanlinesAreRows: false, xFromRight: true, yFromTop: true },
};

export interface RgbeResolution {
  readonly orientation: RgbeOrientation;
  /** Picture width (the number after X) and height (after Y). */
  readonly width: number;
  readonly height: number;
  /** Scanlines in the file and pixels per scanline, in file order. */
  readonly scanlines: number;
  readonly scanlineLength: number;
}

const RESOLUTION = /^([-+])([XY])\s+(\d+)\s+([-+])([XY])\s+(\d+)$/;
/** Looser shape, to tell "a resolution line with bad values" from "no resolution line at all". */
const RESOLUTION_LIKE = /^[-+]?[XY]\s+[-+]?\d+\s+[-+]?[XY]\s+[-+]?\d+$/;

/** Parses a resolution line (without its newline); null when the line is not one. */
export function parseResolution(line: string): RgbeResolution | null {
  const text = line.trim();
  const m = RESOLUTION.exec(text);
  if (!m) {
    if (RESOLUTION_LIKE.test(text))
      throw new RelightError('rgbe-bad-resolution', `bad RGBE resolution line ${JSON.stringify(text)}`);
    return null;
  }
  const [, s1, a1, n1, s2, a2, n2] = m;
  if (a1 === a2)
    throw new RelightError(
      'rgbe-bad-resolution',
      `RGBE resolution line ${JSON.stringify(text)} names axis ${a1} twice`,
    );
  const first = parseSize(n1, text);
  const second = parseSize(n2, text);
  const orientation = `${s1}${a1} ${s2}${a2}` as RgbeOrientation;
  const width = a1 === 'X' ? first : second;
  const height = a1 === 'Y' ? first : second;
  return { orientation, width, height, scanlines: first, scanlineLength: second };
}

function parseSize(digits: string, line: string): number {
  // More than 9 digits is beyond any size limit; keep the value exact and let the caller reject it.
  const n = digits.length > 9 ? Number.MAX_SAFE_INTEGER : Number(digits);
  if (n <= 0)
    throw new RelightError('rgbe-bad-resolution', `RGBE resolution line ${JSON.stringify(line)} has a zero size`);
  return n;
}

/**
 * Where file scanline `s` goes in the output: its pixel `p` lands at output pixel index `start + p·step`
 * (index = row·width + col). Every orientation is linear in `p` for a fixed scanline.
 */
export function scanlinePlacement(
  orientation: RgbeOrientation,
  width: number,
  height: number,
  s: number,
): { start: number; step: number } {
  const o = RGBE_ORIENTATIONS[orientation];
  if (o.scanlinesAreRows) {
    const row = o.yFromTop ? s : height - 1 - s;
    return o.xFromRight ? { start: row * width + width - 1, step: -1 } : { start: row * width, step: 1 };
  }
  const col = o.xFromRight ? width - 1 - s : s;
  return o.yFromTop ? { start: col, step: width } : { start: (height - 1) * width + col, step: -width };
}
