import type { SplatCloud } from './splat-cloud.ts';
import { RadixSorter } from './radix-sort.ts';

/**
 * The scene's up direction: +Y (OpenGL, the reference), −Y (COLMAP's y-down camera frame, which many 3DGS captures
 * keep: guitar.ply is one) or +Z (Blender). The guess below tells Y from Z only; −Y is chosen by the user.
 */
export type UpAxis = 'y' | '-y' | 'z';
/** What guessUpAxis decides between. */
export type GuessedUpAxis = 'y' | 'z';

/** What the guess reads of a scene: centres, opacities and degree-0 colours (float arrays), and its kind. */
export type UpAxisInput = Pick<SplatCloud, 'kind' | 'count' | 'positions' | 'opacities' | 'colors'>;

export interface UpAxisGuess {
  readonly axis: GuessedUpAxis;
  /** Per-candidate evidence, for the CLI and for tuning. */
  readonly evidence: Readonly<Record<GuessedUpAxis, { extent: number; asymmetry: number; darkness: number; score: number }>>;
}

/** Score difference below which the cues count as undecided (they are each O(1) when they speak). */
const UNDECIDED_MARGIN = 0.1;

/** Value below which `fraction` of the (unweighted) samples lie. */
function quantile(sorted: Float32Array, fraction: number): number {
  return sorted[Math.min(sorted.length - 1, Math.max(0, Math.floor(fraction * (sorted.length - 1))))];
}

/**
 * Indices of `values` in ascending order, ties in index order: a stable radix sort of the float32 bits made
 * order-preserving (negatives: all bits flipped; the rest: the sign bit set). A comparator sort of an index array
 * took 1.4 s of a 3.3 s load of 1M splats; this takes a few tens of ms.
 */
function ascendingOrder(values: Float32Array): Uint32Array {
  const n = values.length;
  const bits = new Uint32Array(values.buffer, values.byteOffset, n);
  const keys = new Uint32Array(n);
  for (let i = 0; i < n; i++) {
    const b = bits[i];
    keys[i] = (b & 0x80000000 ? ~b : b | 0x80000000) >>> 0;
  }
  return new RadixSorter(n).sort(keys, n, 32);
}

/**
 * Guesses whether the capture is Y-up (3DGS / OpenGL convention) or Z-up (Blender, the Ref-Gaussian
 * synthetic datasets). Three cues per candidate axis, each scale-free:
 * - extent: objects on a shop page (cars, shoes, bags) are flatter vertically than horizontally, so a
 *   clearly shorter candidate axis is likely up;
 * - asymmetry: gravity puts the heavy part at one end of the vertical axis (a guitar's body, a car's
 *   wheels), so the opacity-weighted median sits off the middle of that axis;
 * - darkness: contact shadows and tyres/soles make one end of the vertical axis darker;
 * - provenance: plain 3DGS/2DGS files are COLMAP reconstructions (±Y vertical), which weighs towards Y.
 * The override (`up-axis` = y | z) exists because no heuristic is always right.
 */
export function guessUpAxis(cloud: UpAxisInput): UpAxisGuess {
  const n = cloud.count;
  const stats = (axis: 1 | 2) => {
    const values = new Float32Array(n);
    for (let i = 0; i < n; i++) values[i] = cloud.positions[i * 3 + axis];
    const order = ascendingOrder(values);
    const sorted = new Float32Array(n);
    for (let k = 0; k < n; k++) sorted[k] = values[order[k]];
    const lo = quantile(sorted, 0.02), hi = quantile(sorted, 0.98);
    const range = Math.max(hi - lo, 1e-12);
    // Opacity-weighted median along the axis.
    let total = 0;
    for (let i = 0; i < n; i++) total += cloud.opacities[i];
    let acc = 0, median = lo;
    for (let k = 0; k < n; k++) {
      const i = order[k];
      acc += cloud.opacities[i];
      if (acc >= total / 2) {
        median = values[i];
        break;
      }
    }
    const asymmetry = Math.abs((median - lo) / range - 0.5) * 2;
    // Mean luminance of the lowest and highest 15 % along the axis.
    const bandLo = quantile(sorted, 0.15), bandHi = quantile(sorted, 0.85);
    let lumLo = 0, wLo = 0, lumHi = 0, wHi = 0, lumAll = 0;
    for (let i = 0; i < n; i++) {
      const c = cloud.colors;
      const lum = Math.max(0, 0.2126 * c[i * 3] + 0.7152 * c[i * 3 + 1] + 0.0722 * c[i * 3 + 2]);
      const w = cloud.opacities[i];
      lumAll += lum * w;
      if (values[i] <= bandLo) { lumLo += lum * w; wLo += w; }
      if (values[i] >= bandHi) { lumHi += lum * w; wHi += w; }
    }
    const mean = lumAll / Math.max(total, 1e-12);
    const darkness = wLo > 0 && wHi > 0 && mean > 0 ? Math.abs(lumHi / wHi - lumLo / wLo) / mean : 0;
    return { extent: range, asymmetry, darkness };
  };
  const y = stats(1), z = stats(2);
  // > 0 when Z is the shorter candidate; bounded so a tall object (a standing guitar) can still win on the other cues.
  const shortness = Math.max(-0.5, Math.min(0.5, Math.log(y.extent / z.extent)));
  // Plain 3DGS/2DGS files come from COLMAP reconstructions of real captures, whose vertical is ±Y;
  // Ref-Gaussian's synthetic (Blender) training sets are Z-up, so only its data gets no Y prior.
  const prior = cloud.kind === 'ref-gaussian' ? 0 : 1;
  const scoreZ = shortness + 3 * z.asymmetry + z.darkness;
  const scoreY = -shortness + 3 * y.asymmetry + y.darkness + prior;
  return {
    // Without clear evidence (a sphere, a cube) keep the Y-up convention of 3DGS and WebGPU viewers.
    axis: scoreZ > scoreY + UNDECIDED_MARGIN ? 'z' : 'y',
    evidence: { y: { ...y, score: scoreY }, z: { ...z, score: scoreZ } },
  };
}
