// Public entry of the relight-viewer library: the DOM-free core. The Viewer (one view: load, environment, options,
// frames) first, then the pieces under it (loaders, HDR decoding, IBL precompute, GPU buffers). The embeddable
// element is the `relight-viewer/element` entry (src/ui).
export { RelightError, isRelightError, type RelightErrorCode } from './errors.ts';
// The Viewer's whole public API (src/viewer/index.ts), one list for the core entry and the element.
export * from './viewer/index.ts';
export { PlyStreamParser, parsePly, type PlyParseOptions, type PlyParseResult } from './loader/ply-parser.ts';
export type { SplatKind } from './format/splat-kind.ts';
export type { SplatCloud, SplatMaterial, DroppedCounts } from './loader/splat-cloud.ts';
export { packSplats, unpackSplat, type DecodedSplat } from './loader/splat-packing.ts';
export type { PackedSplats, SplatStreams, SplatStream } from './loader/packed-splats.ts';
export { RECORD_WORDS, bytesPerSplat, splatLayoutWgsl } from './format/splat-layout.ts';
export { mortonReorder, reorderSplats } from './loader/morton-reorder.ts';
export { DepthSorter, orderErrorFraction, viewDepth, type SortPrecision } from './loader/depth-sort.ts';
export { runLoadPipeline, parseSource } from './loader/load-pipeline.ts';
export type { ByteSource } from './util/byte-source.ts';
export {
  SplatLoader,
  startLoaderWorker,
  type WorkerLike,
  type LoadProgress,
  type LoadResult,
} from './loader/splat-loader.ts';
export { SortScheduler, type DrawOrder } from './loader/sort-scheduler.ts';
export type { LoadedScene, LoadSource } from './loader/messages.ts';
export { guessUpAxis } from './loader/up-axis.ts';
export type { UpAxis } from './format/up-axis.ts';
export { summarizeScene, type SceneSummary } from './loader/inspect.ts';
export { SplatBuffers } from './render/splat-buffers.ts';
export { composeWgsl, type ShaderSources } from './gpu/wgsl-compose.ts';
export { SHADER_SOURCES } from './gpu/shader-sources.ts';
export { RgbeStreamDecoder, decodeRgbe, type RgbeDecodeOptions } from './ibl/rgbe/rgbe-decoder.ts';
export { decodeRgbeSource, fetchRgbe } from './ibl/rgbe/rgbe-source.ts';
export type { HdrImage, RgbeImage } from './ibl/rgbe/rgbe-image.ts';
export { sanitizeRadiance, type SanitizeCounts } from './ibl/rgbe/rgbe-sanitize.ts';
export {
  environmentRotation,
  rotateDirection,
  mat3ToWgsl,
  type Mat3,
  type EnvironmentOrientation,
} from './ibl/environment-rotation.ts';
export { brdfLutFor, createBrdfLut, BRDF_LUT_FORMAT, BRDF_LUT_SIZE } from './ibl/brdf-lut.ts';
export {
  buildReferenceEnvironment,
  buildReferenceEnvironmentFromImage,
  type ReferenceEnvironment,
} from './ibl/reference-env.ts';
export {
  buildStudioEnvironment,
  planStudioEnvironment,
  STUDIO_ENV_FAST_OPTIONS,
  type StudioEnvironment,
  type StudioEnvironmentOptions,
  STUDIO_ENV_ACCURATE_OPTIONS,
} from './ibl/studio-env.ts';
export {
  studioEnvLevels,
  studioEnvLod,
  studioEnvWgslConstants,
  type StudioEnvLevel,
  type StudioEnvLodMapping,
  type StudioEnvSpacing,
  studioEnvLobeSizes,
  type StudioEnvLevelBlend,
  type StudioEnvMirrorSource,
  STUDIO_ENV_MIRROR_MAX_TEXELS,
  STUDIO_ENV_MIRROR_BINDING,
  studioEnvMirrorSources,
} from './ibl/studio-env-levels.ts';
export {
  buildEnvironmentMaps,
  destroyEnvironmentMaps,
  type EnvironmentMaps,
  type ShadingMode,
} from './ibl/environment.ts';
