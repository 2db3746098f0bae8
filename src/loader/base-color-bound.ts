import type { PackedSplats, Vec3Tuple } from './packed-splats.ts';
import { RECORD_WORDS, WORD, shRestPerChannel, shWords } from '../format/splat-layout.ts';
import { fromHalf } from '../util/half.ts';

let halfTable: Float32Array | null = null;

/** Every f16 bit pattern's value: the bound below reads up to 48 halves a splat. */
function halves(): Float32Array {
  if (!halfTable) {
    halfTable = new Float32Array(65536);
    for (let h = 0; h < 65536; h++) halfTable[h] = fromHalf(h);
  }
  return halfTable;
}

/**
 * An upper bound, per channel, on any splat's base colour (its SH colour clamped at 0, the G-buffer's `base`) from
 * any direction, read from the packed records and SH stream as the GPU reads them. For the real orthonormal SH basis
 * Σ_m Y_lm(d)² = (2l+1)/4π in every direction d, so by Cauchy–Schwarz band l adds at most ‖c_l‖·√((2l+1)/4π) to the
 * degree-0 colour. The relit element reads it to know whether the compact G-buffer's base range holds the scene.
 */
export function baseColorBound(packed: PackedSplats): Vec3Tuple {
  const table = halves();
  const records = packed.streams.records.data,
    stride = RECORD_WORDS[packed.kind];
  const rest = packed.streams.shRest?.data ?? null;
  // Halves per splat (RGB triplets, coefficient-major) and where each band's triplets end: bands 1–3 hold 3, 5, 7.
  const restHalves = rest ? 3 * shRestPerChannel(packed.shDegree) : 0,
    restStride = shWords(packed.shDegree);
  const bandEnd = [9, 24, 45].map((e) => Math.min(e, restHalves));
  const w = [1, 2, 3].map((l) => Math.sqrt((2 * l + 1) / (4 * Math.PI)));
  let r = 0,
    g = 0,
    b = 0;
  for (let i = 0; i < packed.count; i++) {
    const rg = records[i * stride + WORD.colorRg],
      bo = records[i * stride + WORD.colorBOpacity];
    let br = table[rg & 0xffff],
      bg = table[rg >>> 16],
      bb = table[bo & 0xffff];
    if (restHalves > 0) {
      const base = i * restStride;
      let h = 0;
      for (let band = 0; band < 3; band++) {
        let sr = 0,
          sg = 0,
          sb = 0;
        for (; h < bandEnd[band]; h += 3) {
          const v0 = half(rest!, base, h, table),
            v1 = half(rest!, base, h + 1, table),
            v2 = half(rest!, base, h + 2, table);
          sr += v0 * v0;
          sg += v1 * v1;
          sb += v2 * v2;
        }
        br += w[band] * Math.sqrt(sr);
        bg += w[band] * Math.sqrt(sg);
        bb += w[band] * Math.sqrt(sb);
      }
    }
    if (br > r) r = br;
    if (bg > g) g = bg;
    if (bb > b) b = bb;
  }
  return [r, g, b];
}

/** Half `h` of a splat's SH words (low half first). */
function half(words: Uint32Array, base: number, h: number, table: Float32Array): number {
  const word = words[base + (h >>> 1)];
  return table[h & 1 ? word >>> 16 : word & 0xffff];
}
