import type { RelightErrorCode } from '../errors.ts';
import type { SortImplementation, SortPrecision } from './depth-sort.ts';
import type { SplatKind } from '../format/splat-kind.ts';
import type { DroppedCounts } from './splat-cloud.ts';
import type { Vec3Tuple } from './packed-splats.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { SplatFormat } from './formats/splat-format.ts';

/**
 * The loader worker's protocol: a discriminated union on `command` (to the worker) and `type` (back).
 * Every buffer crosses as a transferable ArrayBuffer; nothing relies on SharedArrayBuffer, which host shop
 * pages (not cross-origin isolated) do not have.
 */
export type LoadSource =
  | { readonly url: string; readonly credentials?: RequestCredentials }
  | { readonly bytes: ArrayBuffer };

export interface LoadOptions {
  readonly maxSplats?: number;
  readonly maxShDegree?: number;
  /**
   * The largest GPU buffer one stream may fill (the device's limits, src/format/gpu-fit.ts maxStreamBytes): SH bands
   * are dropped until the SH stream fits, and a scene whose records do not fit is refused with 'scene-too-large'.
   */
  readonly maxStreamBytes?: number;
  /** Send `partial` scenes of the splats read so far while a PLY streams in (src/loader/preview-schedule.ts). */
  readonly preview?: boolean;
}

export type ToWorker =
  | { readonly command: 'load'; readonly requestId: number; readonly source: LoadSource; readonly options: LoadOptions }
  | { readonly command: 'cancel'; readonly requestId: number }
  | {
      readonly command: 'sort';
      /** The `sceneId` of the `partial` or `loaded` scene to sort. */
      readonly requestId: number;
      /** Unique per request from one SplatLoader; the result comes back tagged with it. */
      readonly version: number;
      /** Column-major view matrix. */
      readonly view: Float32Array;
      readonly precision: SortPrecision;
      readonly near: number;
      /** Buffer to fill (transferred in, transferred back); at least count × 4 bytes. */
      readonly indices: ArrayBuffer;
    };

/** GPU-ready scene as it crosses from the worker: the uploadable streams only. */
export interface LoadedScene {
  readonly kind: SplatKind;
  /** The container the scene came in (detected from its bytes). */
  readonly format: SplatFormat;
  readonly count: number;
  readonly shDegree: number;
  readonly upAxis: UpAxis;
  /** 'format' where the container defines its axes (glTF, SPZ), 'guess' where src/loader/up-axis.ts chose. */
  readonly upAxisSource: 'format' | 'guess';
  readonly quantization: { readonly min: Vec3Tuple; readonly extent: Vec3Tuple };
  /** The centres' box without stray splats far out (src/loader/robust-bounds.ts); what the framing fits. */
  readonly bounds: { readonly min: Vec3Tuple; readonly max: Vec3Tuple };
  readonly dropped: DroppedCounts;
  readonly saturatedLogits: number;
  /**
   * Ref-Gaussian scenes: an upper bound per channel on any splat's base colour from any direction
   * (src/loader/base-color-bound.ts), which decides whether the compact G-buffer holds the scene; null otherwise.
   */
  readonly baseBound: Vec3Tuple | null;
  /** Packed records, splat-layout.ts. */
  readonly records: ArrayBuffer;
  /** f16 higher-order SH, or null at degree 0. */
  readonly shRest: ArrayBuffer | null;
  readonly sourceBytes: number;
  /** The file's SH degree, where the budget (maxShDegree, maxStreamBytes) kept fewer bands; absent where it kept all. */
  readonly fileShDegree?: number;
}

export type FromWorker =
  | {
      readonly type: 'progress';
      readonly requestId: number;
      readonly loadedBytes: number;
      readonly totalBytes: number | null;
      readonly splats: number;
    }
  | {
      readonly type: 'loaded';
      readonly requestId: number;
      /** What sort requests name this scene by: unique per worker, so a sort never reaches a preview it was not for. */
      readonly sceneId: number;
      readonly scene: LoadedScene;
      readonly timings: LoadTimings;
    }
  /** The splats read so far, complete records only, while the rest of the file streams in. */
  | { readonly type: 'partial'; readonly requestId: number; readonly sceneId: number; readonly scene: LoadedScene }
  | { readonly type: 'error'; readonly requestId: number; readonly code: RelightErrorCode; readonly message: string }
  | {
      readonly type: 'sorted';
      readonly requestId: number;
      readonly version: number;
      readonly indices: ArrayBuffer;
      readonly visible: number;
      readonly milliseconds: number;
      /** Which code sorted: WebAssembly, or JS where it is unavailable (a page's CSP) or the mode is precise. */
      readonly implementation: SortImplementation;
    };

export interface LoadTimings {
  /** Fetch, parse and pack: one streaming pass (src/loader/streaming-pack.ts). */
  readonly fetchParseAndPackMs: number;
  /** The up-axis guess (src/loader/up-axis.ts) on the parsed splats. */
  readonly upAxisMs: number;
  readonly reorderMs: number;
}
