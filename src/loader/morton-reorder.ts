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
    let sum = 0, sum2 = 0, mn = Infinity, mx = -Infinity;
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

function permuteStream<T extends Uint32Array | Float32Array>(stream: SplatStream<T>, order: Uint32Array): SplatStream<T> {
  const { data, stride } = stream;
  const out = new (data.constructor as { new (n: number): T })(data.length);
  for (let i = 0; i < order.length; i++) {
    const src = order[i] * stride;
    const dst = i * stride;
    for (let k = 0; k < stride; k++) out[dst + k] = data[src + k];
  }
  return { data: out, stride };
}

/**
 * Applies one permutation (`order[newIndex] = oldIndex`) to every per-splat stream of the scene.
 * Iterating the streams object, rather than naming streams, is what guarantees that position, shape,
 * colour, SH and material always move together.
 */
export function reorderSplats(packed: PackedSplats, order: Uint32Array): PackedSplats {
  if (order.length !== packed.count) throw new Error(`reorderSplats: permutation has ${order.length} entries for ${packed.count} splats`);
  const streams = {} as Record<string, SplatStream>;
  for (const [name, stream] of Object.entries(packed.streams) as [string, SplatStream][]) {
    if (stream.data.length !== packed.count * stream.stride) {
      throw new Error(`reorderSplats: stream "${name}" holds ${stream.data.length} words, expected ${packed.count}×${stream.stride}`);
    }
    streams[name] = permuteStream(stream, order);
  }
  return { ...packed, streams: streams as unknown as SplatStreams };
}

/** Reorders the scene along a Morton curve so splats close in space are close in memory. */
export function mortonReorder(packed: PackedSplats): PackedSplats {
  const n = packed.count;
  const codes = mortonCodes(packed.streams.centers.data, n);
  const order = new RadixSorter(n).sort(codes, n, 30);
  return reorderSplats(packed, order.slice());
}
