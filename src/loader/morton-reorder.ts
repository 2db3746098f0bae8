import type { PackedSplats, SplatStream, SplatStreams } from './packed-splats.ts';
import { RadixSorter } from './radix-sort.ts';

/** Spreads the low 10 bits of v so that bit i lands at bit 3i. */
function spread3(v: number): number {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

/**
 * 30-bit Morton codes of the splat centres, 10 bits per axis, x → bit 3i, y → 3i+1, z → 3i+2.
 * The grid spans mean ± 2.5σ per axis (clamped to the bounds) so a few outliers don't squeeze the
 * object into a handful of cells.
 */
export function mortonCodes(centers: Float32Array, n: number): Uint32Array {
  const lo = [0, 0, 0];
  const scale = [0, 0, 0];
  for (let a = 0; a < 3; a++) {
    let sum = 0,
      sum2 = 0,
      mn = Infinity,
      mx = -Infinity;
    for (let i = 0; i < n; i++) {
      const v = centers[i * 3 + a];
      sum += v;
      sum2 += v * v;
      if (v < mn) mn = v;
      if (v > mx) mx = v;
    }
    const mean = sum / n;
    const sigma = Math.sqrt(Math.max(0, sum2 / n - mean * mean));
    const a0 = Math.max(mn, mean - 2.5 * sigma);
    const a1 = Math.min(mx, mean + 2.5 * sigma);
    lo[a] = a0;
    scale[a] = a1 > a0 ? 1023 / (a1 - a0) : 0;
  }
  const codes = new Uint32Array(n);
  for (let i = 0; i < n; i++) {
    let code = 0;
    for (let a = 0; a < 3; a++) {
      const cell = Math.min(1023, Math.max(0, Math.floor((centers[i * 3 + a] - lo[a]) * scale[a])));
      code |= spread3(cell) << a;
    }
    codes[i] = code >>> 0;
  }
  return codes;
}

/** Rows of `stride` words gathered in `order`: one monomorphic loop for every stream (float ones through a word view). */
function permuteWords(data: Uint32Array, stride: number, order: Uint32Array): Uint32Array {
  const out = new Uint32Array(order.length * stride);
  if (stride === 1) {
    for (let i = 0; i < order.length; i++) out[i] = data[order[i]];
    return out;
  }
  for (let i = 0, dst = 0; i < order.length; i++, dst += stride) {
    const src = order[i] * stride;
    for (let k = 0; k < stride; k++) out[dst + k] = data[src + k];
  }
  return out;
}

function permuteStream<T extends Uint32Array | Float32Array>(
  stream: SplatStream<T>,
  order: Uint32Array,
): SplatStream<T> {
  const { data, stride } = stream;
  const out = permuteWords(new Uint32Array(data.buffer, data.byteOffset, data.length), stride, order);
  return { data: (data instanceof Float32Array ? new Float32Array(out.buffer) : out) as T, stride };
}

function checkStreams(packed: PackedSplats, order: Uint32Array, caller: string): [string, SplatStream][] {
  if (order.length !== packed.count)
    throw new Error(`${caller}: permutation has ${order.length} entries for ${packed.count} splats`);
  const entries = Object.entries(packed.streams) as [string, SplatStream][];
  for (const [name, stream] of entries) {
    if (stream.data.length !== packed.count * stream.stride) {
      throw new Error(
        `${caller}: stream "${name}" holds ${stream.data.length} words, expected ${packed.count}×${stream.stride}`,
      );
    }
  }
  return entries;
}

/**
 * Applies one permutation (`order[newIndex] = oldIndex`) to every per-splat stream of the scene.
 * Iterating the streams object, rather than naming streams, is what guarantees that position, shape,
 * colour, SH and material always move together.
 */
export function reorderSplats(packed: PackedSplats, order: Uint32Array): PackedSplats {
  const streams = {} as Record<string, SplatStream>;
  for (const [name, stream] of checkStreams(packed, order, 'reorderSplats'))
    streams[name] = permuteStream(stream, order);
  return { ...packed, streams: streams as unknown as SplatStreams };
}

/** The Morton order of the scene's centres: a view into the sort's own buffer, the sort's other scratch left to collect. */
function mortonOrder(packed: PackedSplats): Uint32Array {
  const n = packed.count;
  return new RadixSorter(n).sort(mortonCodes(packed.streams.centers.data, n), n, 30);
}

/** Reorders the scene along a Morton curve so splats close in space are close in memory. */
export function mortonReorder(packed: PackedSplats): PackedSplats {
  return reorderSplats(packed, mortonOrder(packed));
}

/** Set in an entry of the order while permuting in place: that row is placed. Counts stay below 2³¹ splats. */
const PLACED = 0x80000000;

/**
 * Rows of `stride` words put in `order` where they lie (`out[i] = data[order[i]]`), by following the permutation's
 * cycles: each row is read once from where it lies and written where the cycle's previous row was, so no second
 * copy of the stream exists. The order's entries are marked PLACED as the walk goes and unmarked after.
 */
function permuteRowsInPlace(data: Uint32Array, stride: number, order: Uint32Array): void {
  const n = order.length;
  const first = new Uint32Array(stride);
  for (let start = 0; start < n; start++) {
    if (order[start] & PLACED) continue;
    const at = start * stride;
    for (let w = 0; w < stride; w++) first[w] = data[at + w];
    let j = start;
    for (;;) {
      const from = order[j];
      order[j] = (from | PLACED) >>> 0;
      const dst = j * stride;
      if (from === start) {
        for (let w = 0; w < stride; w++) data[dst + w] = first[w];
        break;
      }
      const src = from * stride;
      for (let w = 0; w < stride; w++) data[dst + w] = data[src + w];
      j = from;
    }
  }
  for (let i = 0; i < n; i++) order[i] &= ~PLACED;
}

/**
 * Streams wider than this many words per splat (the records, the SH) are permuted in place; the narrow ones (the
 * centres, the source index: 16 B/splat together) are gathered into copies, which for them is faster than walking
 * the cycles (a random read of the order per row, against a sequential one).
 */
const IN_PLACE_MIN_STRIDE = 4;

/**
 * mortonReorder for a scene the caller hands over (the load pipeline): the wide streams are permuted where they lie
 * (permuteRowsInPlace) and the narrow ones replaced by copies, so the reorder's peak is the scene plus the sort's
 * scratch (16 B/splat) or the order and the centres' copy (16 B/splat), not the scene plus its largest stream (the
 * SH, 92 B/splat at degree 3). Bit for bit what mortonReorder gives. Returns `packed` itself.
 */
export function mortonReorderInPlace(packed: PackedSplats): PackedSplats {
  const order = mortonOrder(packed);
  const streams = packed.streams as unknown as Record<string, SplatStream>;
  for (const [name, stream] of checkStreams(packed, order, 'mortonReorderInPlace')) {
    const { data, stride } = stream;
    if (stride >= IN_PLACE_MIN_STRIDE)
      permuteRowsInPlace(new Uint32Array(data.buffer, data.byteOffset, data.length), stride, order);
    else streams[name] = permuteStream(stream, order);
  }
  return packed;
}
