import { RelightError } from '../../errors.ts';
import { parseResolution, type RgbeOrientation } from './rgbe-orientation.ts';

/**
 * The header of a Radiance picture (`doc/filefmts.md`, `src/common/header.c`):
 *
 *   "#?" program-type "\n"  { header line "\n" }  "\n"  resolution "\n"  scanlines…
 *
 * EXPOSURE, COLORCORR and PIXASPECT are cumulative: every line multiplies. A stored pixel value is the radiance
 * times the product of the EXPOSURE values (and of COLORCORR, per channel), so true radiance = stored / product.
 */
export interface RgbeHeader {
  /** The word after `#?` (`RADIANCE`, `RGBE`, …). */
  readonly programType: string;
  /** Only RGBE is decoded; `32-bit_rle_xyze` is rejected. A header without FORMAT is RGBE, as in Radiance. */
  readonly format: '32-bit_rle_rgbe';
  /** Product of every EXPOSURE line; 1 without any. */
  readonly exposure: number;
  /** Per-channel product of every COLORCORR line; [1, 1, 1] without any. */
  readonly colorCorrection: readonly [number, number, number];
  /** Product of every PIXASPECT line (reported, not applied). */
  readonly pixelAspect: number;
  /** PRIMARIES (x,y of R, G, B and white) when given; reported, not applied. */
  readonly primaries: readonly number[] | null;
  readonly orientation: RgbeOrientation;
  /** Output (picture) size: the number after X and the number after Y. */
  readonly width: number;
  readonly height: number;
  /** Scanlines in the file and pixels per scanline, in file order (swapped against width/height for X-first). */
  readonly scanlines: number;
  readonly scanlineLength: number;
  /** Header lines not interpreted above (comments, commands, VIEW=, SOFTWARE=, …), in order. */
  readonly otherLines: readonly string[];
}

export interface RgbeHeaderScan {
  readonly header: RgbeHeader;
  /** Byte offset of the first scanline. */
  readonly dataOffset: number;
}

/** Header plus resolution line; anything longer is not a picture header. */
export const MAX_RGBE_HEADER_BYTES = 64 * 1024;
const MAX_MAGIC_LINE = 128;
const NL = 0x0a;

const FLOAT = /^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$/;
const latin1 = new TextDecoder('latin1');

/**
 * Reads the header and resolution line from the start of a file. Returns null while more bytes are needed
 * (`atEnd` false); throws a `rgbe-*` RelightError for anything that can never become a valid header. With `atEnd`,
 * a header whose resolution line lacks only its newline is accepted (the body is then empty).
 */
export function scanRgbeHeader(bytes: Uint8Array, atEnd: boolean): RgbeHeaderScan | null {
  checkMagicPrefix(bytes, atEnd);
  const limit = Math.min(bytes.length, MAX_RGBE_HEADER_BYTES);
  let pos = 0;
  let lineNo = 0;
  const state = new HeaderState();
  for (;;) {
    const nl = bytes.subarray(pos, limit).indexOf(NL);
    if (nl < 0) break;
    const line = stripCr(latin1.decode(bytes.subarray(pos, pos + nl)));
    pos += nl + 1;
    if (lineNo === 0) {
      state.magic(line);
    } else if (!state.inResolution) {
      if (line === '') state.inResolution = true;
      else state.line(line);
    } else {
      return { header: state.finish(line), dataOffset: pos };
    }
    lineNo++;
  }
  // No complete line left within the limit.
  if (lineNo === 0) {
    const firstLine = latin1.decode(bytes.subarray(0, Math.min(bytes.length, MAX_MAGIC_LINE)));
    if (bytes.length > MAX_MAGIC_LINE)
      throw new RelightError(
        'rgbe-not-rgbe',
        `not a Radiance RGBE file: no "#?" line in the first ${MAX_MAGIC_LINE} bytes`,
      );
    if (atEnd) state.magic(stripCr(firstLine)); // throws if it is not a magic line
  }
  if (bytes.length >= MAX_RGBE_HEADER_BYTES) {
    if (state.inResolution)
      throw new RelightError('rgbe-missing-resolution', 'RGBE header ends but no resolution line follows it');
    throw new RelightError(
      'rgbe-malformed-header',
      `RGBE header is longer than ${MAX_RGBE_HEADER_BYTES} bytes without the blank line that ends it`,
    );
  }
  if (!atEnd) return null;
  if (!state.inResolution) {
    throw new RelightError(
      'rgbe-missing-resolution',
      'RGBE file ends inside its header, before the blank line and resolution line',
    );
  }
  const rest = stripCr(latin1.decode(bytes.subarray(pos))).trim();
  if (rest === '')
    throw new RelightError('rgbe-missing-resolution', 'RGBE file ends after its header, without a resolution line');
  return { header: state.finish(rest), dataOffset: bytes.length };
}

function checkMagicPrefix(bytes: Uint8Array, atEnd: boolean): void {
  if (bytes.length === 0) {
    if (atEnd) throw new RelightError('rgbe-not-rgbe', 'empty file: not a Radiance RGBE file');
    return;
  }
  const ok = bytes[0] === 0x23 && (bytes.length < 2 || bytes[1] === 0x3f); // "#?"
  if (!ok || (atEnd && bytes.length < 2)) {
    const start = latin1.decode(bytes.subarray(0, Math.min(bytes.length, 16)));
    throw new RelightError(
      'rgbe-not-rgbe',
      `not a Radiance RGBE file: it starts with ${JSON.stringify(start)}, not "#?RADIANCE"`,
    );
  }
}

function stripCr(line: string): string {
  return line.endsWith('\r') ? line.slice(0, -1) : line;
}

function parseFloats(text: string, count: number, what: string): number[] {
  const parts = text
    .trim()
    .split(/\s+/)
    .filter((p) => p.length > 0);
  if (parts.length !== count || !parts.every((p) => FLOAT.test(p))) {
    throw new RelightError(
      'rgbe-malformed-header',
      `RGBE header line ${what}=${text.trim()} needs ${count} number${count > 1 ? 's' : ''}`,
    );
  }
  const values = parts.map(Number);
  if (!values.every(Number.isFinite))
    throw new RelightError('rgbe-malformed-header', `RGBE header line ${what}=${text.trim()} is out of range`);
  return values;
}

class HeaderState {
  inResolution = false;
  private programType = '';
  private exposure = 1;
  private colorCorrection: [number, number, number] = [1, 1, 1];
  private pixelAspect = 1;
  private primaries: number[] | null = null;
  private readonly otherLines: string[] = [];

  magic(line: string): void {
    const m = /^#\?(\S+)\s*$/.exec(line);
    if (!m) {
      throw new RelightError(
        'rgbe-not-rgbe',
        `not a Radiance RGBE file: first line is ${JSON.stringify(line.slice(0, 40))}, not "#?RADIANCE"`,
      );
    }
    this.programType = m[1];
  }

  line(line: string): void {
    if (line.startsWith('FORMAT=')) {
      const value = line.slice(7).trim();
      if (value === '32-bit_rle_xyze') {
        throw new RelightError(
          'rgbe-unsupported-format',
          'RGBE FORMAT=32-bit_rle_xyze (CIE XYZ primaries) is not supported; convert the file to 32-bit_rle_rgbe',
        );
      }
      if (value !== '32-bit_rle_rgbe') {
        throw new RelightError(
          'rgbe-unsupported-format',
          `unsupported Radiance FORMAT=${value}; only 32-bit_rle_rgbe is read`,
        );
      }
    } else if (line.startsWith('EXPOSURE=')) {
      this.exposure *= parseFloats(line.slice(9), 1, 'EXPOSURE')[0];
      if (!Number.isFinite(this.exposure))
        throw new RelightError(
          'rgbe-malformed-header',
          'RGBE EXPOSURE lines multiply to a value beyond the float range',
        );
    } else if (line.startsWith('COLORCORR=')) {
      const c = parseFloats(line.slice(10), 3, 'COLORCORR');
      for (let i = 0; i < 3; i++) this.colorCorrection[i] *= c[i];
      if (!this.colorCorrection.every(Number.isFinite))
        throw new RelightError(
          'rgbe-malformed-header',
          'RGBE COLORCORR lines multiply to a value beyond the float range',
        );
    } else if (line.startsWith('PIXASPECT=')) {
      this.pixelAspect *= parseFloats(line.slice(10), 1, 'PIXASPECT')[0];
    } else if (line.startsWith('PRIMARIES=')) {
      this.primaries = parseFloats(line.slice(10), 8, 'PRIMARIES');
    } else {
      this.otherLines.push(line);
    }
  }

  finish(resolutionLine: string): RgbeHeader {
    const r = parseResolution(resolutionLine);
    if (!r) {
      throw new RelightError(
        'rgbe-missing-resolution',
        `RGBE header is not followed by a resolution line (got ${JSON.stringify(resolutionLine.slice(0, 40))})`,
      );
    }
    return {
      programType: this.programType,
      format: '32-bit_rle_rgbe',
      exposure: this.exposure,
      colorCorrection: [...this.colorCorrection],
      pixelAspect: this.pixelAspect,
      primaries: this.primaries,
      ...r,
      otherLines: [...this.otherLines],
    };
  }
}
