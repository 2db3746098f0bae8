import type { RgbeImage } from './rgbe-image.ts';
import type { RgbeOrientation } from './rgbe-orientation.ts';
import type { SanitizeCounts } from './rgbe-sanitize.ts';
import { radianceStats, type Rgb } from './rgbe-stats.ts';

/** What `relight hdr --json` prints. */
export interface HdrSummary {
  width: number;
  height: number;
  orientation: RgbeOrientation;
  /** Product of the file's EXPOSURE lines; the values below are already divided by it. */
  exposure: number;
  /** Per-channel radiance of the sanitised image. */
  min: Rgb;
  max: Rgb;
  mean: Rgb;
  sanitized: SanitizeCounts;
}

/** Summarises a decoded image after `sanitizeRadiance` has run on it and returned `sanitized`. */
export function summarizeHdr(image: RgbeImage, sanitized: SanitizeCounts): HdrSummary {
  const { min, max, mean } = radianceStats(image);
  return {
    width: image.width,
    height: image.height,
    orientation: image.header.orientation,
    exposure: image.header.exposure,
    min,
    max,
    mean,
    sanitized: { ...sanitized },
  };
}

const ORIENTATION_WORDS: Record<RgbeOrientation, string> = {
  '-Y +X': 'standard: rows top to bottom, left to right',
  '-Y -X': 'rows top to bottom, right to left',
  '+Y +X': 'rows bottom to top, left to right',
  '+Y -X': 'rows bottom to top, right to left',
  '+X +Y': 'columns left to right, bottom to top',
  '+X -Y': 'columns left to right, top to bottom',
  '-X +Y': 'columns right to left, bottom to top',
  '-X -Y': 'columns right to left, top to bottom',
};

function num(v: number): string {
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1e-3 && a < 1e6 ? String(Number(v.toPrecision(5))) : v.toExponential(4);
}

export function formatHdrSummary(file: string, s: HdrSummary, colorCorrection?: readonly number[]): string {
  const rgb = (p: Rgb): string => `(${p.map(num).join(', ')})`;
  const lines = [
    `file:         ${file}`,
    `size:         ${s.width} × ${s.height}`,
    `orientation:  ${s.orientation} (${ORIENTATION_WORDS[s.orientation]}; output is top row first)`,
    `exposure:     ${num(s.exposure)}${s.exposure === 1 ? ' (no EXPOSURE line, or they multiply to 1)' : ' (values divided by it: true radiance)'}`,
  ];
  if (colorCorrection && colorCorrection.some((c) => c !== 1)) {
    lines.push(`colorcorr:    (${colorCorrection.map(num).join(', ')}) (values divided by it per channel)`);
  }
  lines.push(
    `min radiance: ${rgb(s.min)}`,
    `max radiance: ${rgb(s.max)}`,
    `mean:         ${rgb(s.mean)}`,
    `sanitised:    ${s.sanitized.nan} NaN, ${s.sanitized.inf} Inf, ${s.sanitized.negative} negative texels replaced`,
  );
  return lines.join('\n');
}
