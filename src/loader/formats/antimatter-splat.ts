import { RelightError } from '../../errors.ts';
import { maxSplatsOf, noUsableSplats, throwIfAborted } from './decode-guards.ts';
import { canonicalRowLayout, dcFromColor, logit, logScale } from './canonical-row.ts';
import type { SplatFormatReader } from './splat-format.ts';
import type { SplatSinkFactory } from '../ply-parser.ts';
import type { SplatSink } from '../splat-cloud.ts';

/**
 * antimatter15's `.splat` (https://github.com/antimatter15/splat, convert.py and main.js): no header, one 32-byte
 * little-endian row per splat —
 *   0  3 × f32  position
 *   12 3 × f32  linear scale (exp of PLY's log scale)
 *   24 4 × u8   RGBA: degree-0 colour (0.5 + C0·f_dc) × 255, then opacity (after sigmoid) × 255
 *   28 4 × u8   rotation w, x, y, z of the unit quaternion as q·128 + 128, clamped to 0…255
 * No SH, no up axis (the viewer shows the PLY's axes as they are).
 */

const NAME = '.splat';
export const SPLAT_ROW_BYTES = 32;

/** Rows the content check reads. */
const SNIFF_ROWS = 16;
/** Bounds for "plausible" in the content check: generous for real scenes, tight enough that text and noise fail. */
const MAX_ABS_POSITION = 1e7;
const MAX_SCALE = 1e6;
/** A written quaternion is unit length up to 8-bit rounding (≤ 1/64 off), so its decoded length is near 1. */
const MIN_QUAT_LENGTH = 0.9;
const MAX_QUAT_LENGTH = 1.1;

/**
 * Content check, for detection (the format has no magic): each of the first 16 whole rows of `bytes` (fewer if
 * there are fewer) is plausible — finite positions within ±1e7, finite scales in [0, 1e6], and quaternion bytes
 * that decode to a length within [0.9, 1.1] (a unit quaternion after 8-bit rounding; all-zero or all-128 bytes
 * fail). Random bytes pass with negligible odds; text fails too: a lowercase letter as a float's high byte is over
 * 1e19, and digits, spaces, commas or full stops as quaternion bytes decode to lengths over 1.1. `bytes` may be a
 * file's first bytes (a stream's prefix); it must hold at least one row.
 * Call it only after every format with a magic number has been ruled out.
 */
export function plausibleSplatRows(bytes: Uint8Array): boolean {
  const rows = Math.min(SNIFF_ROWS, Math.floor(bytes.length / SPLAT_ROW_BYTES));
  if (rows === 0) return false;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (let r = 0; r < rows; r++) {
    const o = r * SPLAT_ROW_BYTES;
    for (let k = 0; k < 3; k++) {
      const p = view.getFloat32(o + 4 * k, true);
      if (!(Math.abs(p) <= MAX_ABS_POSITION)) return false;
      const s = view.getFloat32(o + 12 + 4 * k, true);
      if (!(s >= 0 && s <= MAX_SCALE)) return false;
    }
    let length2 = 0;
    for (let k = 0; k < 4; k++) {
      const q = (bytes[o + 28 + k] - 128) / 128;
      length2 += q * q;
    }
    if (!(length2 >= MIN_QUAT_LENGTH ** 2 && length2 <= MAX_QUAT_LENGTH ** 2)) return false;
  }
  return true;
}

/** The whole-file check: a non-zero multiple of 32 bytes whose first rows are plausible. */
export function looksLikeAntimatterSplat(bytes: Uint8Array): boolean {
  return bytes.length > 0 && bytes.length % SPLAT_ROW_BYTES === 0 && plausibleSplatRows(bytes);
}

/** Bytes the content check wants before a stream is taken for `.splat` (fewer where the file is shorter). */
export const SPLAT_SNIFF_BYTES = SNIFF_ROWS * SPLAT_ROW_BYTES;

export interface SplatRowStreamOptions {
  /** The file's size when known: checked against whole rows and the limit before the sink is made. */
  readonly totalBytes?: number | null;
  readonly maxSplats?: number;
  readonly signal?: AbortSignal;
}

/**
 * `.splat` rows as chunks arrive: each whole row goes to the sink at once (the format is row-major with no header,
 * so a stream can be drawn as it loads); a row split across chunks waits for its remaining bytes.
 */
export class SplatRowStream<R> {
  private readonly max: number;
  private readonly totalBytes: number | null;
  private readonly signal: AbortSignal | undefined;
  private readonly layout = canonicalRowLayout('3dgs', 0);
  private readonly row: Float64Array;
  private readonly carry = new Uint8Array(SPLAT_ROW_BYTES);
  private carried = 0;
  private rows = 0;
  private readonly sink: SplatSink<R>;

  constructor(makeSink: SplatSinkFactory<R>, options: SplatRowStreamOptions = {}) {
    this.max = maxSplatsOf(options);
    this.totalBytes = options.totalBytes ?? null;
    this.signal = options.signal;
    throwIfAborted(this.signal);
    let capacity: number | null = null;
    if (this.totalBytes !== null) {
      if (this.totalBytes === 0) throw new RelightError('format-malformed', `${NAME}: the file is empty`);
      if (this.totalBytes % SPLAT_ROW_BYTES !== 0) throw truncated(this.totalBytes);
      capacity = this.totalBytes / SPLAT_ROW_BYTES;
      if (capacity > this.max) throw tooMany(capacity, this.max);
    }
    this.sink = makeSink(this.layout.map, capacity);
    this.row = new Float64Array(this.layout.width);
  }

  /** Rows read so far, kept or not. */
  get splatCount(): number {
    return this.rows;
  }

  /** A `.splat` is rows to its end: the whole stream is always needed. */
  get done(): boolean {
    return false;
  }

  /** Feeds the next bytes of the file; every row they complete is in the sink when it returns. */
  push(chunk: Uint8Array): void {
    let at = 0;
    if (this.carried > 0) {
      const take = Math.min(SPLAT_ROW_BYTES - this.carried, chunk.length);
      this.carry.set(chunk.subarray(0, take), this.carried);
      this.carried += take;
      at = take;
      if (this.carried < SPLAT_ROW_BYTES) return;
      this.emit(this.carry, 0, 1);
      this.carried = 0;
    }
    const whole = Math.floor((chunk.length - at) / SPLAT_ROW_BYTES);
    this.emit(chunk, at, whole);
    at += whole * SPLAT_ROW_BYTES;
    this.carry.set(chunk.subarray(at), 0);
    this.carried = chunk.length - at;
  }

  /** The scene, once the stream has ended; a partial last row or a short stream is format-truncated. */
  finish(): { cloud: R; declaredCount: number } {
    const bytes = this.rows * SPLAT_ROW_BYTES + this.carried;
    if (bytes === 0) throw new RelightError('format-malformed', `${NAME}: the file is empty`);
    if (this.carried > 0) throw truncated(bytes);
    if (this.totalBytes !== null && bytes < this.totalBytes) {
      throw new RelightError(
        'format-truncated',
        `${NAME} is truncated: the stream ended after ${bytes} of its ${this.totalBytes} bytes`,
      );
    }
    if (this.sink.size === 0) throw noUsableSplats(NAME, this.sink.dropped);
    return { cloud: this.sink.build(), declaredCount: this.rows };
  }

  private emit(bytes: Uint8Array, offset: number, count: number): void {
    if (this.rows + count > this.max) throw tooMany(this.rows + count, this.max);
    if (this.totalBytes !== null && (this.rows + count) * SPLAT_ROW_BYTES > this.totalBytes) {
      throw new RelightError('format-malformed', `${NAME}: the stream runs past its declared ${this.totalBytes} bytes`);
    }
    const view = new DataView(bytes.buffer, bytes.byteOffset + offset, count * SPLAT_ROW_BYTES);
    const row = this.row,
      sink = this.sink,
      rot = this.layout.rotation;
    for (let i = 0; i < count; i++) {
      if ((++this.rows & 0xffff) === 0) throwIfAborted(this.signal);
      const o = i * SPLAT_ROW_BYTES,
        b = offset + o;
      row[0] = view.getFloat32(o, true);
      row[1] = view.getFloat32(o + 4, true);
      row[2] = view.getFloat32(o + 8, true);
      for (let k = 0; k < 3; k++) {
        const s = view.getFloat32(o + 12 + 4 * k, true);
        // A negative linear scale is garbage, not a flat splat: NaN makes the sink drop and count it.
        row[7 + k] = s < 0 ? NaN : logScale(s);
        row[3 + k] = dcFromColor(bytes[b + 24 + k] / 255);
      }
      row[6] = logit(bytes[b + 27] / 255);
      // antimatter15's decoder reads (b − 128)/128; an all-128 quaternion is zero length and dropped by the sink.
      for (let k = 0; k < 4; k++) row[rot + k] = (bytes[b + 28 + k] - 128) / 128;
      sink.add(row);
    }
  }
}

const truncated = (bytes: number) =>
  new RelightError(
    'format-truncated',
    `${NAME} is truncated: ${bytes} bytes is not a whole number of ${SPLAT_ROW_BYTES}-byte rows ` +
      `(the last row has ${bytes % SPLAT_ROW_BYTES} bytes)`,
  );

const tooMany = (count: number, max: number) =>
  new RelightError('format-too-many-splats', `${NAME} holds ${count} splats; the limit is ${max}`);

/** Reads a whole `.splat` into the sink, row by row in file order. */
export const readAntimatterSplat: SplatFormatReader = async (bytes, makeSink, options) => {
  const stream = new SplatRowStream(makeSink, { ...options, totalBytes: bytes.length });
  stream.push(bytes);
  const { cloud, declaredCount } = stream.finish();
  return { format: 'splat', cloud, kind: '3dgs', declaredCount, shDegree: 0, upAxis: null };
};
