import type { SplatFieldMap } from './splat-kind.ts';
import type { SplatKind } from '../format/splat-kind.ts';

/** SH band-0 constant: Y_0^0 = 1 / (2√π). */
export const SH_C0 = 0.28209479177387814;

export interface SplatMaterial {
  /** sigmoid(refl_strength), [0, 1]. */
  readonly reflectance: Float32Array;
  /** sigmoid(roughness), [0, 1]. */
  readonly roughness: Float32Array;
  /** sigmoid(ori_color_0..2), RGB per splat, [0, 1]; the F0 tint. */
  readonly albedo: Float32Array;
}

export interface DroppedCounts {
  /**
   * Splats with a NaN in a property the renderer uses, or an infinite value where no activation makes it
   * finite (position, SH, log-scale overflow, rotation).
   */
  nan: number;
  /** Splats whose quaternion has zero length. */
  zeroQuaternion: number;
}

/**
 * Activated splats, one flat array per attribute, holding only what the renderer uses.
 * Activations follow the reference (refgaussian.md §1): opacity sigmoid, scale exp,
 * quaternion L2-normalised (w first), colour = 0.5 + C0·f_dc (no clamp yet: higher SH bands add to it).
 */
export interface SplatCloud {
  readonly kind: SplatKind;
  readonly count: number;
  readonly shDegree: number;
  /** xyz per splat. */
  readonly positions: Float32Array;
  /** 3 per splat for 3DGS, 2 for surfels. */
  readonly scaleComponents: 2 | 3;
  readonly scales: Float32Array;
  /** w, x, y, z per splat, unit length. */
  readonly rotations: Float32Array;
  readonly opacities: Float32Array;
  /** Degree-0 colour per splat (RGB). */
  readonly colors: Float32Array;
  /** Higher SH bands: per splat, coefficient-major RGB triplets [k][c]; null at degree 0. */
  readonly shRest: Float32Array | null;
  readonly material: SplatMaterial | null;
  readonly dropped: DroppedCounts;
  /** Kept splats that had an infinite logit (an exact 0 or 1 after sigmoid). */
  readonly saturatedLogits: number;
}

const sigmoid = (x: number): number => 1 / (1 + Math.exp(-x));
const FLOAT32_MAX = 3.4028234663852886e38;
/** Whether v[from..to) all fit a float32 (a value already checked finite could still overflow one). */
function storesAsFloat32(v: Float64Array, from: number, to: number): boolean {
  for (let i = from; i < to; i++) if (!(Math.abs(v[i]) <= FLOAT32_MAX)) return false;
  return true;
}
/** An activated [0, 1] value as sigmoid(logit(x)) gives it: clamped (logit is ±∞ outside). */
const unit = (x: number): number => (x <= 0 ? 0 : x >= 1 ? 1 : x);
/** logScale's floor on a linear scale (the smallest float32 subnormal). */
const MIN_SCALE = 1.401298464324817e-45;

/**
 * Where the parser puts each vertex it decodes: `add` receives the raw values of `propertyOrder`, `build` returns
 * the scene once the vertex element is complete (SplatCloudBuilder: float arrays; StreamingPackSink: GPU records).
 */
export interface SplatSink<R> {
  readonly propertyOrder: readonly number[];
  /** Splats kept so far. */
  readonly size: number;
  readonly dropped: DroppedCounts;
  add(v: Float64Array): void;
  /**
   * `add` for a reader that holds decoded, already activated values (glTF's accessors), which saves the
   * log/exp and logit/sigmoid round trips and the per-value permute. `v` is the same row, but opacity and material
   * are in [0, 1] (values outside are clamped, as `logit`'s infinities would be) and scales are linear; the f_rest
   * values, in stored order (coefficient-major RGB triplets, k·3 + c), are read from `rest` at `at`.
   */
  addActivated?(v: Float64Array, rest: Float32Array, at: number): void;
  build(): R;
}

/**
 * Collects activated splats from raw property values. The parser reads the properties listed in
 * `propertyOrder` into a scratch array and calls `add`, so the builder alone knows the field roles.
 */
export class SplatCloudBuilder implements SplatSink<SplatCloud> {
  readonly propertyOrder: readonly number[];
  readonly map: SplatFieldMap;
  private capacity: number;
  private count = 0;
  private readonly scaleN: 2 | 3;
  private readonly restN: number;
  private positions: Float32Array;
  private scales: Float32Array;
  private rotations: Float32Array;
  private opacities: Float32Array;
  private colors: Float32Array;
  private shRest: Float32Array | null;
  private reflectance: Float32Array | null;
  private roughness: Float32Array | null;
  private albedo: Float32Array | null;
  readonly dropped: DroppedCounts = { nan: 0, zeroQuaternion: 0 };
  /** Kept splats with an infinite logit (opacity or material exactly 0 or 1). */
  private saturatedLogits = 0;
  /** 1 where propertyOrder[i] is a sigmoid-activated (logit) property. */
  private readonly logitField: Uint8Array;
  /** Destination offset, within a splat's SH block, of each f_rest value in file order. */
  private readonly restOrder: Int32Array;

  /** `exactCapacity` is the header's vertex count when the file size has been checked against it. */
  constructor(map: SplatFieldMap, exactCapacity: number | null) {
    this.map = map;
    this.scaleN = map.scale.length === 3 ? 3 : 2;
    this.restN = map.shRest.length;
    const m = map.material;
    this.propertyOrder = [
      ...map.position,
      ...map.dc,
      map.opacity,
      ...map.scale,
      ...map.rotation,
      ...(m ? [m.reflectance, m.roughness, ...m.albedo] : []),
      ...map.shRest,
    ];
    // File order of f_rest is channel-major (c·K + k); stored order is coefficient-major RGB triplets (k·3 + c).
    const k = this.restN / 3;
    this.restOrder = Int32Array.from({ length: this.restN }, (_, j) => (j % k) * 3 + Math.floor(j / k));
    this.logitField = new Uint8Array(this.propertyOrder.length);
    this.logitField[6] = 1;
    if (m) this.logitField.fill(1, 11 + this.scaleN, 16 + this.scaleN); // after pos, dc, opacity, scales, rotation
    this.capacity = exactCapacity ?? 65536;
    this.positions = new Float32Array(this.capacity * 3);
    this.scales = new Float32Array(this.capacity * this.scaleN);
    this.rotations = new Float32Array(this.capacity * 4);
    this.opacities = new Float32Array(this.capacity);
    this.colors = new Float32Array(this.capacity * 3);
    this.shRest = this.restN > 0 ? new Float32Array(this.capacity * this.restN) : null;
    this.reflectance = m ? new Float32Array(this.capacity) : null;
    this.roughness = m ? new Float32Array(this.capacity) : null;
    this.albedo = m ? new Float32Array(this.capacity * 3) : null;
  }

  get size(): number {
    return this.count;
  }

  /** `v` holds the raw values of `propertyOrder`, in that order. */
  add(v: Float64Array): void {
    const i = this.accept(v, this.propertyOrder.length, false);
    const rest = this.shRest;
    if (i < 0 || !rest) return;
    const base = i * this.restN;
    const perm = this.restOrder;
    const next = this.propertyOrder.length - this.restN;
    for (let j = 0; j < perm.length; j++) rest[base + perm[j]] = v[next + j];
  }

  addActivated(v: Float64Array, rest: Float32Array, at: number): void {
    const n = this.restN;
    const out = this.shRest;
    if (out) {
      // Copied first into the slot the splat would take, then kept only if every value is finite (SH coefficients
      // have no saturated limit); a dropped splat's slot is overwritten by the next.
      if (this.count === this.capacity) this.grow();
      const base = this.count * n;
      let z = 0;
      for (let j = 0; j < n; j++) {
        const x = rest[at + j];
        out![base + j] = x;
        z += x - x; // NaN once any value is NaN or infinite
      }
      if (z !== 0) {
        this.dropped.nan++;
        return;
      }
    }
    this.accept(v, this.propertyOrder.length - n, true);
  }

  /**
   * Checks the first `checked` values (every property but, for addActivated, the f_rest ones), activates them
   * unless `activated`, and stores all but the f_rest block; returns the splat's index, or −1 where it is dropped.
   */
  private accept(v: Float64Array, checked: number, activated: boolean): number {
    let saturated = false;
    for (let i = 0; i < checked; i++) {
      const x = v[i];
      if (x - x === 0) continue; // finite (NaN − NaN and Inf − Inf are NaN)
      // ±Inf in a sigmoid-activated property is its exact limit (0 or 1): real files have it
      // (guitar.ply stores opacity +Inf for fully opaque splats). Anything else non-finite is garbage.
      if (x === x && this.logitField[i] === 1) {
        saturated = true;
        continue;
      }
      this.dropped.nan++;
      return -1;
    }
    // Values stored as they are (centre, colour, SH) must be finite in float32 too: a double such as 1e300 is
    // finite here and Infinity once stored.
    if (!storesAsFloat32(v, 0, 6) || (!activated && !storesAsFloat32(v, checked - this.restN, checked))) {
      this.dropped.nan++;
      return -1;
    }
    const s = this.scaleN;
    const r = 7 + s;
    let qw = v[r],
      qx = v[r + 1],
      qy = v[r + 2],
      qz = v[r + 3];
    let qn2 = qw * qw + qx * qx + qy * qy + qz * qz;
    if (qn2 === Infinity) {
      // Finite components whose squares overflow (doubles past 1e154): normalise by the largest first.
      const m = Math.max(Math.abs(qw), Math.abs(qx), Math.abs(qy), Math.abs(qz));
      qw /= m;
      qx /= m;
      qy /= m;
      qz /= m;
      qn2 = qw * qw + qx * qx + qy * qy + qz * qz;
    }
    if (!(qn2 > 1e-30)) {
      this.dropped.zeroQuaternion++;
      return -1;
    }
    // Activated values must stay finite in float32 (e.g. exp of a huge log-scale overflows). A linear scale gets
    // logScale's floor, so 0 and negatives become the smallest subnormal as they do through the log.
    const scale0 = activated ? Math.max(v[7], MIN_SCALE) : Math.exp(v[7]);
    const scale1 = activated ? Math.max(v[8], MIN_SCALE) : Math.exp(v[8]);
    const scale2 = s === 3 ? (activated ? Math.max(v[9], MIN_SCALE) : Math.exp(v[9])) : 1;
    if (!(scale0 < 3.4e38 && scale1 < 3.4e38 && scale2 < 3.4e38)) {
      this.dropped.nan++;
      return -1;
    }
    if (activated) {
      const m = r + 4;
      if (!(v[6] > 0 && v[6] < 1)) saturated = true;
      if (
        this.reflectance &&
        !(
          v[m] > 0 &&
          v[m] < 1 &&
          v[m + 1] > 0 &&
          v[m + 1] < 1 &&
          v[m + 2] > 0 &&
          v[m + 2] < 1 &&
          v[m + 3] > 0 &&
          v[m + 3] < 1 &&
          v[m + 4] > 0 &&
          v[m + 4] < 1
        )
      )
        saturated = true;
    }
    if (saturated) this.saturatedLogits++;
    if (this.count === this.capacity) this.grow();
    const i = this.count++;
    this.positions[i * 3] = v[0];
    this.positions[i * 3 + 1] = v[1];
    this.positions[i * 3 + 2] = v[2];
    this.colors[i * 3] = 0.5 + SH_C0 * v[3];
    this.colors[i * 3 + 1] = 0.5 + SH_C0 * v[4];
    this.colors[i * 3 + 2] = 0.5 + SH_C0 * v[5];
    this.opacities[i] = activated ? unit(v[6]) : sigmoid(v[6]);
    this.scales[i * s] = scale0;
    this.scales[i * s + 1] = scale1;
    if (s === 3) this.scales[i * 3 + 2] = scale2;
    const inv = 1 / Math.sqrt(qn2);
    this.rotations[i * 4] = qw * inv;
    this.rotations[i * 4 + 1] = qx * inv;
    this.rotations[i * 4 + 2] = qy * inv;
    this.rotations[i * 4 + 3] = qz * inv;
    if (this.reflectance && this.roughness && this.albedo) {
      const m = r + 4;
      const f = activated ? unit : sigmoid;
      this.reflectance[i] = f(v[m]);
      this.roughness[i] = f(v[m + 1]);
      this.albedo[i * 3] = f(v[m + 2]);
      this.albedo[i * 3 + 1] = f(v[m + 3]);
      this.albedo[i * 3 + 2] = f(v[m + 4]);
    }
    return i;
  }

  /** Empties the builder for the next rows, keeping its storage and its running drop and saturation counts. */
  reset(): void {
    this.count = 0;
  }

  private grow(): void {
    const cap = this.capacity * 2;
    const grow = (a: Float32Array, per: number): Float32Array => {
      const b = new Float32Array(cap * per);
      b.set(a);
      return b;
    };
    this.positions = grow(this.positions, 3);
    this.scales = grow(this.scales, this.scaleN);
    this.rotations = grow(this.rotations, 4);
    this.opacities = grow(this.opacities, 1);
    this.colors = grow(this.colors, 3);
    if (this.shRest) this.shRest = grow(this.shRest, this.restN);
    if (this.reflectance) this.reflectance = grow(this.reflectance, 1);
    if (this.roughness) this.roughness = grow(this.roughness, 1);
    if (this.albedo) this.albedo = grow(this.albedo, 3);
    this.capacity = cap;
  }

  build(): SplatCloud {
    const n = this.count;
    const trim = (a: Float32Array, per: number): Float32Array => (a.length === n * per ? a : a.slice(0, n * per));
    return {
      kind: this.map.kind,
      count: n,
      shDegree: this.map.shDegree,
      positions: trim(this.positions, 3),
      scaleComponents: this.scaleN,
      scales: trim(this.scales, this.scaleN),
      rotations: trim(this.rotations, 4),
      opacities: trim(this.opacities, 1),
      colors: trim(this.colors, 3),
      shRest: this.shRest ? trim(this.shRest, this.restN) : null,
      material:
        this.reflectance && this.roughness && this.albedo
          ? { reflectance: trim(this.reflectance, 1), roughness: trim(this.roughness, 1), albedo: trim(this.albedo, 3) }
          : null,
      dropped: { ...this.dropped },
      saturatedLogits: this.saturatedLogits,
    };
  }
}
