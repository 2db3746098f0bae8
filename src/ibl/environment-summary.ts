import type { EnvironmentFormat } from './environment-decode.ts';
import type { HdrImage } from './rgbe/rgbe-image.ts';
import type { SanitizeCounts } from './rgbe/rgbe-sanitize.ts';
import { radianceStats, type Rgb } from './rgbe/rgbe-stats.ts';

/** What `relight hdr --json` prints for an environment that is not a Radiance file (which has its HdrSummary). */
export interface EnvironmentSummary {
  format: Exclude<EnvironmentFormat, 'rgbe'>;
  width: number;
  height: number;
  /** Per-channel linear radiance of the sanitised image. */
  min: Rgb;
  max: Rgb;
  mean: Rgb;
  sanitized: SanitizeCounts;
}

const FORMAT_WORDS: Record<EnvironmentSummary['format'], string> = {
  exr: 'OpenEXR (linear as stored)',
  'gainmap-jpeg': 'gain-map JPEG (HDR rendition at full capacity)',
  jpeg: 'JPEG (sRGB EOTF + highlight expansion)',
  png: 'PNG (sRGB EOTF + highlight expansion)',
  webp: 'WebP (sRGB EOTF + highlight expansion)',
  avif: 'AVIF (sRGB EOTF + highlight expansion)',
};

/** Summarises a decoded image after `sanitizeRadiance` has run on it and returned `sanitized`. */
export function summarizeEnvironment(
  image: HdrImage,
  format: EnvironmentSummary['format'],
  sanitized: SanitizeCounts,
): EnvironmentSummary {
  const { min, max, mean } = radianceStats(image);
  return { format, width: image.width, height: image.height, min, max, mean, sanitized: { ...sanitized } };
}

function num(v: number): string {
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1e-3 && a < 1e6 ? String(Number(v.toPrecision(5))) : v.toExponential(4);
}

export function formatEnvironmentSummary(file: string, s: EnvironmentSummary): string {
  const rgb = (p: Rgb): string => `(${p.map(num).join(', ')})`;
  return [
    `file:         ${file}`,
    `format:       ${FORMAT_WORDS[s.format]}`,
    `size:         ${s.width} × ${s.height}`,
    `min radiance: ${rgb(s.min)}`,
    `max radiance: ${rgb(s.max)}`,
    `mean:         ${rgb(s.mean)}`,
    `sanitised:    ${s.sanitized.nan} NaN, ${s.sanitized.inf} Inf, ${s.sanitized.negative} negative texels replaced`,
  ].join('\n');
}
