import type { SplatSinkFactory } from '../ply-parser.ts';
import type { SplatKind } from '../../format/splat-kind.ts';
import type { UpAxis } from '../../format/up-axis.ts';

/** Every container the loader reads, as `detectSplatFormat` names it. */
export type SplatFormat = 'ply' | 'compressed-ply' | 'spz' | 'splat' | 'sog' | 'gltf';

/** Human names, for messages and `relight inspect`. */
export const SPLAT_FORMAT_NAMES: Readonly<Record<SplatFormat, string>> = {
  ply: 'PLY (3DGS, 2DGS or Ref-Gaussian)',
  'compressed-ply': 'PlayCanvas compressed PLY',
  spz: 'SPZ (Niantic)',
  splat: '.splat (antimatter15)',
  sog: 'SOG (PlayCanvas)',
  gltf: 'glTF 2.0 with KHR_gaussian_splatting',
};

/**
 * Formats whose reader always returns the up axis (FormatDecodeResult.upAxis): the loader never guesses it for them,
 * so it keeps none of the values the guess reads.
 */
export const FORMAT_NAMES_UP_AXIS: Readonly<Record<SplatFormat, boolean>> = {
  ply: false,
  'compressed-ply': false,
  spz: false,
  splat: false,
  sog: false,
  gltf: true,
};

/**
 * Fetches a file that a multi-file asset names (an unzipped SOG's WebP images, a .gltf's buffers), relative to
 * the asset. Absent where the asset came as bytes alone: then such a reference is a typed error.
 */
export type ResourceResolver = (uri: string) => Promise<Uint8Array>;

export interface FormatDecodeOptions {
  /** Refuse scenes with more splats than this (default DEFAULT_MAX_SPLATS); checked before allocating. */
  readonly maxSplats?: number;
  readonly resolve?: ResourceResolver;
  readonly signal?: AbortSignal;
}

/** What a non-PLY reader returns: the sink's scene plus what the container itself says. */
export interface FormatDecodeResult<R> {
  readonly format: SplatFormat;
  /** The sink's result (SplatCloud or StreamPacked). */
  readonly cloud: R;
  readonly kind: SplatKind;
  /** Splats the container declares, kept or not. */
  readonly declaredCount: number;
  readonly shDegree: number;
  /**
   * The up axis where the format defines one (glTF: +Y; SPZ: RUB, +Y up), so no guess is needed; null where
   * the format is silent (compressed PLY, SOG, .splat) and the loader guesses.
   */
  readonly upAxis: UpAxis | null;
  /**
   * Where `upAxis` is null: the axis the format's convention names but its writers do not all follow (SPZ: RUB),
   * which the up-axis guess leans to in place of COLMAP's −Y.
   */
  readonly upAxisLean?: 'y' | '-y';
}

/** A whole-file reader: the containers other than PLY are attribute-major or compressed, so rows end together. */
export type SplatFormatReader = <R>(
  bytes: Uint8Array,
  makeSink: SplatSinkFactory<R>,
  options: FormatDecodeOptions,
) => Promise<FormatDecodeResult<R>>;
