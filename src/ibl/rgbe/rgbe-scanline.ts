import { RelightError } from '../../errors.ts';

/** New-style run-length scanlines exist only for these lengths (Radiance MINELEN / MAXELEN); others are flat. */
export const RLE_MIN_LENGTH = 8;
export const RLE_MAX_LENGTH = 0x7fff;

const START = 0;
const RLE = 1;
const FLAT = 2;

/**
 * Reads scanlines of `length` pixels into RGBE quads, resumably: `read` takes whatever bytes have arrived, keeps
 * its place (plane, pixel, a pending run or dump, up to 3 bytes of a split quad) and carries on with the next
 * chunk, so any chunking costs the same and nothing but those 3 bytes is ever buffered.
 *
 * The type is decided per scanline, as Radiance's `freadcolrs` does:
 * - new-style run length: the line starts 2, 2, hi, lo with hi < 128 and hi·256+lo = length (only for lengths
 *   8…32767); then the four component planes in turn, each a sequence of runs (count > 128: count−128 copies of
 *   the next byte) and dumps (count 1…128: that many literal bytes);
 * - otherwise flat RGBE quads, in which a quad (1, 1, 1, n) is an old-style run: it repeats the previous pixel
 *   n << shift times, the shift starting at 0 and growing by 8 with each consecutive run quad. At the start of a
 *   scanline the previous pixel is the last one of the scanline before it.
 *
 * Throws `rgbe-run-overflow` for a run or dump past the end of the line and `rgbe-bad-scanline` for other data no
 * file can contain, as soon as the offending byte is read.
 */
export class RgbeScanlineReader {
  private readonly length: number;
  private readonly rleAllowed: boolean;
  private phase = START;
  /** The first quad of a scanline, or a quad split across chunks in a flat one. */
  private readonly quad = new Uint8Array(4);
  private quadBytes = 0;
  private component = 0;
  private pixel = 0;
  private runLeft = 0; // new-style run read, its value byte not yet
  private dumpLeft = 0; // new-style dump bytes still to come
  private shift = 0; // old-style run shift
  /** True once the current scanline is complete; call `next()` before reading another. */
  complete = false;

  constructor(length: number) {
    this.length = length;
    this.rleAllowed = length >= RLE_MIN_LENGTH && length <= RLE_MAX_LENGTH;
  }

  /** Starts the next scanline. */
  next(): void {
    this.phase = START;
    this.quadBytes = 0;
    this.component = this.pixel = this.runLeft = this.dumpLeft = this.shift = 0;
    this.complete = false;
  }

  /**
   * Consumes bytes `src[pos, end)` for scanline number `scanline` (file order, for messages), writing its quads at
   * `out[outPos …]`; `out` holds the scanlines before it below `outPos`. Returns where it stopped: at `end`, or
   * just past the scanline when it completed (`complete`).
   */
  read(src: Uint8Array, pos: number, end: number, out: Uint8Array, outPos: number, scanline: number): number {
    let p = pos;
    if (this.phase === START) {
      while (this.quadBytes < 4 && p < end) this.quad[this.quadBytes++] = src[p++];
      if (this.quadBytes < 4) return p;
      const q = this.quad;
      if (this.rleAllowed && q[0] === 2 && q[1] === 2 && (q[2] & 0x80) === 0) {
        const declared = (q[2] << 8) | q[3];
        if (declared !== this.length) {
          throw new RelightError(
            'rgbe-bad-scanline',
            `RGBE scanline ${scanline}: run-length header gives a length of ${declared}, the scanline has ${this.length} pixels`,
          );
        }
        this.phase = RLE;
        this.quadBytes = 0;
      } else {
        this.phase = FLAT;
        this.quadBytes = 0;
        this.flatQuad(q[0], q[1], q[2], q[3], out, outPos, scanline);
      }
    }
    return this.phase === RLE
      ? this.readRle(src, p, end, out, outPos, scanline)
      : this.readFlat(src, p, end, out, outPos, scanline);
  }

  private readRle(src: Uint8Array, p: number, end: number, out: Uint8Array, outPos: number, scanline: number): number {
    const length = this.length;
    let c = this.component;
    let j = this.pixel;
    for (;;) {
      if (this.dumpLeft > 0) {
        const n = Math.min(this.dumpLeft, end - p);
        for (let q = outPos + j * 4 + c, stop = p + n; p < stop; p++, q += 4) out[q] = src[p];
        j += n;
        this.dumpLeft -= n;
        if (this.dumpLeft > 0) break;
      } else if (this.runLeft > 0) {
        if (p >= end) break;
        const v = src[p++];
        for (let q = outPos + j * 4 + c, stop = q + this.runLeft * 4; q < stop; q += 4) out[q] = v;
        j += this.runLeft;
        this.runLeft = 0;
      } else if (j === length) {
        c++;
        j = 0;
        if (c === 4) {
          this.complete = true;
          break;
        }
      } else {
        if (p >= end) break;
        const code = src[p++];
        if (code > 128) {
          const n = code - 128;
          if (j + n > length) throw runOverflow(scanline, 'run', n, j, length, c);
          this.runLeft = n;
        } else {
          if (code === 0) {
            throw new RelightError(
              'rgbe-bad-scanline',
              `RGBE scanline ${scanline}: zero-length dump in component ${c} at pixel ${j}`,
            );
          }
          if (j + code > length) throw runOverflow(scanline, 'dump', code, j, length, c);
          this.dumpLeft = code;
        }
      }
    }
    this.component = c;
    this.pixel = j;
    return p;
  }

  private readFlat(src: Uint8Array, p: number, end: number, out: Uint8Array, outPos: number, scanline: number): number {
    const length = this.length;
    if (this.quadBytes > 0) {
      while (this.quadBytes < 4 && p < end) this.quad[this.quadBytes++] = src[p++];
      if (this.quadBytes < 4) return p;
      this.quadBytes = 0;
      const q = this.quad;
      this.flatQuad(q[0], q[1], q[2], q[3], out, outPos, scanline);
    }
    // Plain pixels inline (the common case), runs through flatQuad.
    let j = this.pixel;
    let o = outPos + j * 4;
    while (j < length && end - p >= 4) {
      const r = src[p];
      const g = src[p + 1];
      const b = src[p + 2];
      const e = src[p + 3];
      p += 4;
      if (r === 1 && g === 1 && b === 1) {
        this.pixel = j;
        this.flatQuad(r, g, b, e, out, outPos, scanline);
        j = this.pixel;
        o = outPos + j * 4;
      } else {
        out[o] = r;
        out[o + 1] = g;
        out[o + 2] = b;
        out[o + 3] = e;
        o += 4;
        j++;
        this.shift = 0;
      }
    }
    this.pixel = j;
    if (j === length) {
      this.complete = true;
      return p;
    }
    while (p < end) this.quad[this.quadBytes++] = src[p++];
    return p;
  }

  /** One quad of a flat scanline: a pixel, or an old-style run of the previous one. */
  private flatQuad(
    r: number,
    g: number,
    b: number,
    e: number,
    out: Uint8Array,
    outPos: number,
    scanline: number,
  ): void {
    const length = this.length;
    let j = this.pixel;
    let q = outPos + j * 4;
    if (r === 1 && g === 1 && b === 1) {
      // Repeat the previous pixel e << shift times (a float multiply: the shift may pass 31).
      const count = e * 2 ** this.shift;
      if (q === 0)
        throw new RelightError('rgbe-bad-scanline', `RGBE scanline ${scanline}: run-length repeat before any pixel`);
      if (j + count > length) throw runOverflow(scanline, 'old-style run', count, j, length, -1);
      for (let stop = q + count * 4; q < stop; q += 4) {
        out[q] = out[q - 4];
        out[q + 1] = out[q - 3];
        out[q + 2] = out[q - 2];
        out[q + 3] = out[q - 1];
      }
      j += count;
      this.shift += 8;
    } else {
      out[q] = r;
      out[q + 1] = g;
      out[q + 2] = b;
      out[q + 3] = e;
      j++;
      this.shift = 0;
    }
    this.pixel = j;
    if (j === length) this.complete = true;
  }
}

function runOverflow(
  scanline: number,
  what: string,
  count: number,
  at: number,
  length: number,
  component: number,
): RelightError {
  const where = component >= 0 ? ` in component ${component}` : '';
  return new RelightError(
    'rgbe-run-overflow',
    `RGBE scanline ${scanline}: ${what} of ${count} at pixel ${at}${where} passes the end of the ${length}-pixel line`,
  );
}
