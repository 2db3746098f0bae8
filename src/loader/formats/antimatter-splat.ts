import { RelightError } from '../../errors.ts';
import { maxSplatsOf, noUsableSplats, throwIfAborted } from './decode-guards.ts';
import { canonicalRowLayout, dcFromColor, logit, logScale } from './canonical-row.ts';
import type { SplatFormatReader } from './splat-format.ts';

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
 * Content check, for detection (the format has no magic): the length is a non-zero multiple of 32 and each of the
 * first 16 rows (fewer if the file is shorter) is plausible — finite positions within ±1e7, finite scales in
 * [0, 1e6], and quaternion bytes that decode to a length within [0.9, 1.1] (a unit quaternion after 8-bit rounding;
 * all-zero or all-128 bytes fail). Random bytes pass with negligible odds; text fails too: a lowercase letter as a
 * float's high byte is over 1e19, and digits, spaces, commas or full stops as quaternion bytes decode to lengths
 * over 1.1.
 * Call it only after every format with a magic number has been ruled out.
 */
export function looksLikeAntimatterSplat(bytes: Uint8Array): boolean {
  if (bytes.length === 0 || bytes.length % SPLAT_ROW_BYTES !== 0) return false;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const rows = Math.min(SNIFF_ROWS, bytes.length / SPLAT_ROW_BYTES);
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

/** Reads a whole `.splat` into the sink, row by row in file order. */
export const readAntimatterSplat: SplatFormatReader = async (bytes, makeSink, options) => {
  const max = maxSplatsOf(options);
  throwIfAborted(options.signal);
  if (bytes.length === 0) throw new RelightError('format-malformed', `${NAME}: the file is empty`);
  if (bytes.length % SPLAT_ROW_BYTES !== 0) {
    throw new RelightError(
      'format-truncated',
      `${NAME} is truncated: ${bytes.length} bytes is not a whole number of ${SPLAT_ROW_BYTES}-byte rows `
        + `(the last row has ${bytes.length % SPLAT_ROW_BYTES} bytes)`,
    );
  }
  const count = bytes.length / SPLAT_ROW_BYTES;
  if (count > max) {
    throw new RelightError('format-too-many-splats', `${NAME} holds ${count} splats; the limit is ${max}`);
  }

  const layout = canonicalRowLayout('3dgs', 0);
  const sink = makeSink(layout.map, count);
  const row = new Float64Array(layout.width);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const rot = layout.rotation;
  for (let i = 0; i < count; i++) {
    if ((i & 0xffff) === 0) throwIfAborted(options.signal);
    const o = i * SPLAT_ROW_BYTES;
    row[0] = view.getFloat32(o, true);
    row[1] = view.getFloat32(o + 4, true);
    row[2] = view.getFloat32(o + 8, true);
    for (let k = 0; k < 3; k++) {
      const s = view.getFloat32(o + 12 + 4 * k, true);
      // A negative linear scale is garbage, not a flat splat: NaN makes the sink drop and count it.
      row[7 + k] = s < 0 ? NaN : logScale(s);
      row[3 + k] = dcFromColor(bytes[o + 24 + k] / 255);
    }
    row[6] = logit(bytes[o + 27] / 255);
    // antimatter15's decoder reads (b − 128)/128; an all-128 quaternion is zero length and dropped by the sink.
    for (let k = 0; k < 4; k++) row[rot + k] = (bytes[o + 28 + k] - 128) / 128;
    sink.add(row);
  }
  if (sink.size === 0) throw noUsableSplats(NAME, sink.dropped);
  return { format: 'splat', cloud: sink.build(), kind: '3dgs', declaredCount: count, shDegree: 0, upAxis: null };
};
