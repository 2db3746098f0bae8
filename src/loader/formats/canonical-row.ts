import type { SplatFieldMap } from '../splat-kind.ts';
import type { SplatKind } from '../../format/splat-kind.ts';

/**
 * Every reader other than PLY hands its splats to the same sinks as the PLY parser (SplatCloudBuilder,
 * StreamingPackSink), one row at a time, in PLY's pre-activation convention. So there is one activation, one
 * packer and one render path whatever the container. The row's fields are laid out in exactly the order the
 * sinks read them (`propertyOrder` is then 0, 1, 2, …), so a reader fills `row` and calls `sink.add(row)`.
 *
 * Row values (PLY convention, refgaussian.md §1):
 * - position x, y, z;
 * - f_dc_0..2: degree-0 SH coefficients (colour = 0.5 + C0·f_dc);
 * - opacity as a logit (`logit(alpha)`; ±Infinity is the exact 0 or 1 and is kept);
 * - scales as natural logs (`Math.log(sigma)`), 3 for 3DGS, 2 for surfels;
 * - rotation w, x, y, z, any non-zero length (normalised by the sink);
 * - Ref-Gaussian only: refl_strength, roughness, ori_color_0..2 as logits;
 * - f_rest: channel-major, `shRest[c·K + k]` with K = (degree + 1)² − 1 (PLY's order).
 */
export interface CanonicalRowLayout {
  readonly kind: SplatKind;
  readonly shDegree: number;
  /** The field map the sinks are made with (indices into the row). */
  readonly map: SplatFieldMap;
  /** Values per row. */
  readonly width: number;
  readonly position: number;
  readonly dc: number;
  readonly opacity: number;
  readonly scale: number;
  readonly rotation: number;
  /** Offset of refl_strength (then roughness, ori_color_0..2), or -1 without material. */
  readonly material: number;
  /** Offset of f_rest_0, or -1 at degree 0. */
  readonly shRest: number;
  /** (degree + 1)² − 1. */
  readonly shRestPerChannel: number;
}

const range = (start: number, n: number): number[] => Array.from({ length: n }, (_, i) => start + i);

/** The row layout for a kind and SH degree (0–3). */
export function canonicalRowLayout(kind: SplatKind, shDegree: number): CanonicalRowLayout {
  const scaleN = kind === '3dgs' ? 3 : 2;
  const perChannel = (shDegree + 1) * (shDegree + 1) - 1;
  const rotation = 7 + scaleN;
  const material = kind === 'ref-gaussian' ? rotation + 4 : -1;
  const rest = material >= 0 ? material + 5 : rotation + 4;
  const width = rest + 3 * perChannel;
  const map: SplatFieldMap = {
    kind,
    shDegree,
    shRestPerChannel: perChannel,
    position: [0, 1, 2],
    dc: [3, 4, 5],
    opacity: 6,
    scale: range(7, scaleN),
    rotation: [rotation, rotation + 1, rotation + 2, rotation + 3],
    material:
      material >= 0
        ? { reflectance: material, roughness: material + 1, albedo: [material + 2, material + 3, material + 4] }
        : null,
    shRest: range(rest, 3 * perChannel),
  };
  return {
    kind,
    shDegree,
    map,
    width,
    position: 0,
    dc: 3,
    opacity: 6,
    scale: 7,
    rotation,
    material,
    shRest: perChannel > 0 ? rest : -1,
    shRestPerChannel: perChannel,
  };
}

/** SH band-0 constant Y_0^0 = 1/(2√π); f_dc = (colour − 0.5)/C0 for formats that store the colour itself. */
export const SH_C0 = 0.28209479177387814;

/** Inverse sigmoid; 0 and 1 map to ∓Infinity, which the sinks keep as the exact limits. */
export function logit(p: number): number {
  if (p <= 0) return -Infinity;
  if (p >= 1) return Infinity;
  return Math.log(p / (1 - p));
}

/** f_dc for a stored degree-0 colour c (0.5 + C0·f_dc = c). */
export function dcFromColor(c: number): number {
  return (c - 0.5) / SH_C0;
}

/**
 * Natural log of a linear scale. A scale of exactly 0 (a degenerate axis some writers store) becomes the
 * smallest positive float32's log, not −Infinity, so the splat is kept as the flat splat it is.
 */
export function logScale(s: number): number {
  return Math.log(Math.max(s, 1.401298464324817e-45));
}
