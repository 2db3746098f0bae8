import type { SplatCloud } from './splat-cloud.ts';
import { RadixSorter } from './radix-sort.ts';
import type { UpAxis } from '../format/up-axis.ts';

/** The vertical candidates the guess compares before choosing the sign of Y. */
export type VerticalAxis = 'y' | 'z';

export interface AxisCues {
  extent: number;
  asymmetry: number;
  darkness: number;
  score: number;
}

/** Which end of Y is up: each cue > 0 speaks for +Y. */
export interface SignCues {
  /** (0.5 − the opacity-weighted median's place along the 2–98 % range) × 2: mass sits low. */
  mass: number;
  /** (luminance of the top 15 % − the bottom 15 %) / mean luminance: the top is lit, the bottom in shadow. */
  light: number;
  /** −SIGN_PRIOR for captures (3DGS, 2DGS: COLMAP's y-down frame), 0 for Ref-Gaussian data, ±SIGN_PRIOR for a lean. */
  prior: number;
  score: number;
}

/**
 * What the guess reads of a scene: centres, opacities and either the degree-0 colours (float arrays) or their
 * guessLuminance per splat, and its kind. The load's sink keeps the luminance (8 B/splat, not 12 for the colours).
 */
export type UpAxisInput = Pick<SplatCloud, 'kind' | 'count' | 'positions' | 'opacities'> &
  ({ readonly colors: Float32Array } | { readonly luminance: Float64Array });

/** The luminance the guess weighs a splat's brightness by, from its degree-0 colour. */
export function guessLuminance(r: number, g: number, b: number): number {
  return Math.max(0, 0.2126 * r + 0.7152 * g + 0.0722 * b);
}

export interface UpAxisGuess {
  readonly axis: UpAxis;
  /** Per-candidate evidence, and the sign's cues, for `relight inspect` and for tuning. */
  readonly evidence: { readonly y: AxisCues; readonly z: AxisCues; readonly sign: SignCues };
}

/** Score difference below which the cues count as undecided (they are each O(1) when they speak). */
const UNDECIDED_MARGIN = 0.1;

/**
 * How far a capture's COLMAP origin leans towards −Y: COLMAP's world is its first camera's frame, y pointing down
 * for a camera held upright, and the INRIA pipeline and the PlayCanvas examples keep it (they turn every capture
 * 180° about X). Weaker than a clear mass or light cue, so a capture re-oriented to +Y still reads as +Y.
 */
const SIGN_PRIOR = 0.75;

/** How much a capture's score leans to Y over Z (see guessUpAxis). */
const CAPTURE_Y_PRIOR = 2.5;

/**
 * Splat indices in ascending order of one coordinate, ties in index order: a stable radix sort of the float32 bits
 * made order-preserving (negatives: all bits flipped; the rest: the sign bit set). A comparator sort of an index array
 * cost more than parsing and packing together (bench/README.md, loader: the up-axis guess). The keys and the sorter
 * are reused for both axes: the guess's scratch is 16 B/splat, taken while the whole scene is in memory.
 */
class CoordinateOrder {
  private readonly keys: Uint32Array;
  private readonly sorter: RadixSorter;

  constructor(n: number) {
    this.keys = new Uint32Array(n);
    this.sorter = new RadixSorter(n);
  }

  /** The order of `positions[3i + axis]`; a view into the sorter's buffer, valid until the next call. */
  ascending(positions: Float32Array, axis: number, n: number): Uint32Array {
    const bits = new Uint32Array(positions.buffer, positions.byteOffset, 3 * n);
    const keys = this.keys;
    for (let i = 0; i < n; i++) {
      const b = bits[i * 3 + axis];
      keys[i] = (b & 0x80000000 ? ~b : b | 0x80000000) >>> 0;
    }
    return this.sorter.sort(keys, n, 32);
  }
}

/** What a format says about its up axis, short of naming it (guessUpAxis). */
export interface UpAxisGuessOptions {
  /**
   * The axis the file's format names but its writers do not always follow (SPZ: +Y): the sign leans to it instead
   * of to COLMAP's −Y.
   */
  readonly lean?: 'y' | '-y' | null;
}

/**
 * Guesses whether the capture is Y-up, −Y-up (raw COLMAP captures) or Z-up (Blender, the Ref-Gaussian synthetic
 * datasets), for the formats that do not say (PLY, compressed PLY, SOG, .splat). Three cues per candidate axis,
 * each scale-free:
 * - extent: objects on a shop page (cars, shoes, bags) are flatter vertically than horizontally, so a
 *   clearly shorter candidate axis is likely up;
 * - asymmetry: gravity puts the heavy part at one end of the vertical axis (a guitar's body, a car's
 *   wheels), so the opacity-weighted median sits off the middle of that axis;
 * - darkness: contact shadows and tyres/soles make one end of the vertical axis darker;
 * - provenance: plain 3DGS/2DGS files are COLMAP reconstructions (±Y vertical), which weighs towards Y.
 * Then the sign of Y from where the mass and the shadow sit along it (SignCues), with a lean towards COLMAP's −Y
 * for captures. The override (`up-axis` = y | -y | z) exists because no heuristic is always right.
 */
export function guessUpAxis(cloud: UpAxisInput, options: UpAxisGuessOptions = {}): UpAxisGuess {
  const n = cloud.count;
  const orders = new CoordinateOrder(n);
  const positions = cloud.positions;
  const luminance = 'luminance' in cloud ? cloud.luminance : null;
  const colors = 'colors' in cloud ? cloud.colors : null;
  const stats = (axis: 1 | 2) => {
    const order = orders.ascending(positions, axis, n);
    const value = (i: number) => positions[i * 3 + axis];
    // Value below which `fraction` of the (unweighted) splats lie.
    const quantile = (fraction: number) => value(order[Math.min(n - 1, Math.max(0, Math.floor(fraction * (n - 1))))]);
    const lo = quantile(0.02),
      hi = quantile(0.98);
    const range = Math.max(hi - lo, 1e-12);
    // Opacity-weighted median along the axis.
    let total = 0;
    for (let i = 0; i < n; i++) total += cloud.opacities[i];
    let acc = 0,
      median = lo;
    for (let k = 0; k < n; k++) {
      const i = order[k];
      acc += cloud.opacities[i];
      if (acc >= total / 2) {
        median = value(i);
        break;
      }
    }
    const asymmetry = Math.abs((median - lo) / range - 0.5) * 2;
    // Mean luminance of the lowest and highest 15 % along the axis.
    const bandLo = quantile(0.15),
      bandHi = quantile(0.85);
    let lumLo = 0,
      wLo = 0,
      lumHi = 0,
      wHi = 0,
      lumAll = 0;
    for (let i = 0; i < n; i++) {
      const lum = luminance ? luminance[i] : guessLuminance(colors![i * 3], colors![i * 3 + 1], colors![i * 3 + 2]);
      const w = cloud.opacities[i];
      lumAll += lum * w;
      const v = value(i);
      if (v <= bandLo) {
        lumLo += lum * w;
        wLo += w;
      }
      if (v >= bandHi) {
        lumHi += lum * w;
        wHi += w;
      }
    }
    const mean = lumAll / Math.max(total, 1e-12);
    const signedLight = wLo > 0 && wHi > 0 && mean > 0 ? (lumHi / wHi - lumLo / wLo) / mean : 0;
    return {
      extent: range,
      asymmetry,
      darkness: Math.abs(signedLight),
      mass: (0.5 - (median - lo) / range) * 2,
      signedLight,
    };
  };
  const y = stats(1),
    z = stats(2);
  // > 0 when Z is the shorter candidate; bounded so a tall object (a standing guitar) can still win on the other cues.
  const shortness = Math.max(-0.5, Math.min(0.5, Math.log(y.extent / z.extent)));
  // Plain 3DGS/2DGS files come from COLMAP reconstructions of real captures, whose vertical is ±Y; a flat object
  // standing upright (a logo, a frame) is thin in depth, which the cues alone would read as Z. Z-up captures
  // (nerfstudio's exports) win only on overwhelming evidence. Ref-Gaussian's synthetic (Blender) training sets are
  // Z-up, so its data gets no Y prior.
  const prior = cloud.kind === 'ref-gaussian' ? 0 : CAPTURE_Y_PRIOR;
  const scoreZ = shortness + 3 * z.asymmetry + z.darkness;
  const scoreY = -shortness + 3 * y.asymmetry + y.darkness + prior;
  // Which end of Y: the heavy end (a body, a base, the ground) and the darker end (contact shadow) are the bottom.
  const signPrior = options.lean
    ? options.lean === 'y'
      ? SIGN_PRIOR
      : -SIGN_PRIOR
    : cloud.kind === 'ref-gaussian'
      ? 0
      : -SIGN_PRIOR;
  const signScore = 3 * y.mass + y.signedLight + signPrior;
  const vertical: VerticalAxis = scoreZ > scoreY + UNDECIDED_MARGIN ? 'z' : 'y';
  const cues = (c: typeof y, score: number): AxisCues => ({
    extent: c.extent,
    asymmetry: c.asymmetry,
    darkness: c.darkness,
    score,
  });
  return {
    // Without clear evidence (a sphere, a cube): +Y for Ref-Gaussian data (the reference's frame), −Y for captures.
    axis: vertical === 'z' ? 'z' : signScore < -UNDECIDED_MARGIN ? '-y' : 'y',
    evidence: {
      y: cues(y, scoreY),
      z: cues(z, scoreZ),
      sign: { mass: y.mass, light: y.signedLight, prior: signPrior, score: signScore },
    },
  };
}
