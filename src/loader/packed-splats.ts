import type { SplatKind } from '../format/splat-kind.ts';
import type { DroppedCounts } from './splat-cloud.ts';

export type Vec3Tuple = [number, number, number];

/** One per-splat array: `stride` 32-bit words per splat. Every per-splat array of a scene is one of these. */
export interface SplatStream<T extends Uint32Array | Float32Array = Uint32Array | Float32Array> {
  readonly data: T;
  readonly stride: number;
}

/**
 * Every per-splat stream of a packed scene. Reordering applies one permutation to each entry of this
 * object, so a stream added here can never be left behind by a reorder.
 */
export interface SplatStreams {
  /** GPU record, layout in splat-layout.ts. */
  records: SplatStream<Uint32Array>;
  /** GPU higher-order SH (f16 pairs); absent at degree 0. */
  shRest?: SplatStream<Uint32Array>;
  /** float32 centres for the CPU depth sort (not uploaded). */
  centers: SplatStream<Float32Array>;
  /** Row of each splat in the source file (not uploaded). */
  sourceIndex: SplatStream<Uint32Array>;
}

export interface PackedSplats {
  readonly kind: SplatKind;
  readonly count: number;
  readonly shDegree: number;
  /** Box that the fixed-point positions are relative to. */
  readonly quantization: { readonly min: Vec3Tuple; readonly extent: Vec3Tuple };
  /** Axis-aligned bounds of the splat centres. */
  readonly bounds: { readonly min: Vec3Tuple; readonly max: Vec3Tuple };
  readonly dropped: DroppedCounts;
  /** Kept splats with an infinite logit (opacity or material exactly 0 or 1). */
  readonly saturatedLogits: number;
  /** The file's SH degree, where the pack options' budget kept fewer bands (StreamingPackSink); absent otherwise. */
  readonly fileShDegree?: number;
  streams: SplatStreams;
}
