/** IEEE 754 binary16 conversion, matching WGSL's pack2x16float / unpack2x16float. */
const f32 = new Float32Array(1);
const u32 = new Uint32Array(f32.buffer);

/** float → half bits, round to nearest even; overflow → ±Inf, NaN → quiet NaN. */
export function toHalf(value: number): number {
  f32[0] = value;
  const x = u32[0];
  const sign = (x >>> 16) & 0x8000;
  const exp = (x >>> 23) & 0xff;
  let mant = x & 0x7fffff;
  if (exp === 0xff) return sign | 0x7c00 | (mant ? 0x200 : 0);
  let e = exp - 127 + 15;
  if (e >= 0x1f) return sign | 0x7c00;
  if (e <= 0) {
    if (e < -10) return sign;
    mant |= 0x800000;
    const shift = 14 - e;
    const half = 1 << (shift - 1);
    let m = mant >>> shift;
    const rest = mant & ((1 << shift) - 1);
    if (rest > half || (rest === half && m & 1)) m++;
    return sign | m;
  }
  let m = mant >>> 13;
  const rest = mant & 0x1fff;
  if (rest > 0x1000 || (rest === 0x1000 && m & 1)) {
    m++;
    if (m === 0x400) {
      m = 0;
      e++;
      if (e >= 0x1f) return sign | 0x7c00;
    }
  }
  return sign | (e << 10) | m;
}

export function fromHalf(bits: number): number {
  const sign = bits & 0x8000 ? -1 : 1;
  const exp = (bits >>> 10) & 0x1f;
  const mant = bits & 0x3ff;
  if (exp === 0) return sign * mant * 2 ** -24;
  if (exp === 0x1f) return mant ? NaN : sign * Infinity;
  return sign * (1 + mant / 1024) * 2 ** (exp - 15);
}

/** Largest finite half. */
export const HALF_MAX = 65504;

/**
 * Half bits from float32 bits (as read through a Uint32Array view), round to nearest even, saturating
 * at ±HALF_MAX instead of overflowing to Inf; NaN stays NaN. The packer's hot path: no float store/load.
 */
export function halfFromFloatBits(x: number): number {
  const e = (x >>> 23) & 0xff;
  if (e > 112 && e < 143) {
    // Normal half range. Adding 0xfff plus the lowest kept bit rounds the 13 dropped mantissa bits to
    // nearest even; a carry moves into the exponent by itself.
    const r = x + 0xfff + ((x >>> 13) & 1);
    const h = ((x >>> 16) & 0x8000) | ((((r >>> 23) & 0xff) - 112) << 10) | ((r >>> 13) & 0x3ff);
    return (h & 0x7c00) === 0x7c00 ? (h & 0x8000) | 0x7bff : h;
  }
  return halfFromFloatBitsSlow(x);
}

function halfFromFloatBitsSlow(x: number): number {
  const e = (x >>> 23) & 0xff;
  if (e === 0xff && (x & 0x7fffff) !== 0) return ((x >>> 16) & 0x8000) | 0x7e00;
  if (e >= 143) return ((x >>> 16) & 0x8000) | 0x7bff;
  u32[0] = x;
  return toHalf(f32[0]); // subnormal or zero: rare, take the general path
}

/** Converts float32 values (given as their bits) to halves: dst[dstOffset + i·dstStride + j] for j < per. */
export function halvesFromFloats(
  src: Uint32Array,
  per: number,
  srcStride: number,
  dst: Uint16Array,
  dstStride: number,
  count: number,
): void {
  for (let i = 0; i < count; i++) {
    const s = i * srcStride,
      d = i * dstStride;
    for (let j = 0; j < per; j++) dst[d + j] = halfFromFloatBits(src[s + j]);
  }
}
