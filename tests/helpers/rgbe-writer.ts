// A Radiance RGBE writer for tests, written independently of the decoder so the two cannot share a mistake.
// It follows the writer side of Radiance (setcolr, fwritecolrs) and the old-style run quads of its oldest files.

export type Quad = readonly [number, number, number, number];
export type ScanlineEncoding = 'flat' | 'rle' | 'old-rle';

/** Radiance `setcolr`: the largest component keeps 8 bits of mantissa, truncated (the decoder adds back 0.5). */
export function toRgbe(r: number, g: number, b: number): Quad {
  const v = Math.max(r, g, b);
  if (v <= 1e-32) return [0, 0, 0, 0];
  // frexp: v = f · 2^x with 0.5 <= f < 1.
  let x = Math.ceil(Math.log2(v));
  if (v / 2 ** x >= 1) x++;
  if (v / 2 ** x < 0.5) x--;
  const f = ((v / 2 ** x) * 256) / v;
  const q = (c: number) => (c > 0 ? Math.floor(c * f) : 0);
  return [q(r), q(g), q(b), x + 128];
}

/** The value Radiance's `colr_color` gives a stored component (m, e): what a decoder must return. */
export function radianceOf(m: number, e: number): number {
  if (e === 0) return 0;
  let v = m + 0.5;
  for (let k = e; k < 136; k++) v /= 2;
  for (let k = 136; k < e; k++) v *= 2;
  return v;
}

/** One plane (component) of a new-style scanline: runs of 4+ equal bytes as (128+n, v), the rest as dumps ≤ 128. */
function encodePlane(bytes: number[]): number[] {
  const out: number[] = [];
  const literal: number[] = [];
  const flush = () => {
    while (literal.length > 0) {
      const take = literal.splice(0, 128);
      out.push(take.length, ...take);
    }
  };
  let i = 0;
  while (i < bytes.length) {
    let n = 1;
    while (i + n < bytes.length && n < 127 && bytes[i + n] === bytes[i]) n++;
    if (n >= 4) {
      flush();
      out.push(128 + n, bytes[i]);
    } else {
      literal.push(...bytes.slice(i, i + n));
    }
    i += n;
  }
  flush();
  return out;
}

/** Encodes one scanline of quads. `rle` needs 8…32767 pixels; `old-rle` must not hold a (1,1,1,x) pixel. */
export function encodeScanline(quads: readonly Quad[], encoding: ScanlineEncoding): number[] {
  if (encoding === 'flat') return quads.flatMap((q) => [...q]);
  if (encoding === 'rle') {
    if (quads.length < 8 || quads.length > 0x7fff)
      throw new Error(`test writer: no new-style RLE for ${quads.length} pixels`);
    const out = [2, 2, quads.length >> 8, quads.length & 255];
    for (let c = 0; c < 4; c++) out.push(...encodePlane(quads.map((q) => q[c])));
    return out;
  }
  // Old style: a pixel, then (1,1,1,d0) (1,1,1,d1)… for its repeats, count = d0 + 256·d1 + 65536·d2…
  const out: number[] = [];
  let i = 0;
  while (i < quads.length) {
    const q = quads[i];
    if (q[0] === 1 && q[1] === 1 && q[2] === 1)
      throw new Error('test writer: (1,1,1,x) cannot be stored in old-style RLE');
    out.push(...q);
    let repeats = 0;
    while (i + 1 + repeats < quads.length && quads[i + 1 + repeats].every((v, k) => v === q[k])) repeats++;
    for (let left = repeats; left > 0; left = Math.floor(left / 256)) out.push(1, 1, 1, left % 256);
    i += 1 + repeats;
  }
  return out;
}

export interface RgbeFileSpec {
  /** First line, default `#?RADIANCE`. */
  magic?: string;
  /** Header lines between the magic line and the blank line; default a FORMAT line. */
  headerLines?: string[];
  /** The resolution line, e.g. `-Y 2 +X 3`. */
  resolution: string;
  /** Scanlines in file order, each a list of quads. */
  scanlines: readonly (readonly Quad[])[];
  /** One encoding for all scanlines or one per scanline. */
  encoding?: ScanlineEncoding | ScanlineEncoding[];
}

export function writeRgbe(spec: RgbeFileSpec): Uint8Array {
  const lines = [
    spec.magic ?? '#?RADIANCE',
    ...(spec.headerLines ?? ['FORMAT=32-bit_rle_rgbe']),
    '',
    spec.resolution,
    '',
  ];
  const head = Array.from(lines.join('\n'), (ch) => ch.charCodeAt(0));
  const body = spec.scanlines.flatMap((line, s) => {
    const enc = Array.isArray(spec.encoding) ? spec.encoding[s] : (spec.encoding ?? 'rle');
    return encodeScanline(line, enc);
  });
  return Uint8Array.from([...head, ...body]);
}

/** Header bytes alone (magic, lines, blank line, resolution line), for hand-made bodies. */
export function rgbeHeaderBytes(
  resolution: string,
  headerLines: string[] = ['FORMAT=32-bit_rle_rgbe'],
  magic = '#?RADIANCE',
): number[] {
  return Array.from([magic, ...headerLines, '', resolution, ''].join('\n'), (ch) => ch.charCodeAt(0));
}

/** The project's deterministic PRNG (mulberry32). */
export { mulberry32 as rng } from '../../scripts/scenes/prng.ts';

/**
 * Random quads with long runs in each plane (so RLE has something to do) that never look like an old-style run
 * quad (1,1,1,x) or a new-style scanline header (2,2,x,y), so every encoding can store them.
 */
export function randomQuads(n: number, random: () => number): Quad[] {
  const out: Quad[] = [];
  let prev: Quad = [100, 120, 140, 130];
  for (let i = 0; i < n; i++) {
    let q: Quad;
    if (random() < 0.4) {
      q = prev;
    } else {
      const e = random() < 0.1 ? 0 : 120 + Math.floor(random() * 20);
      q = [3 + Math.floor(random() * 253), Math.floor(random() * 256), Math.floor(random() * 256), e];
    }
    out.push(q);
    prev = q;
  }
  return out;
}
