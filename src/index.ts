// Public entry of the relight-viewer library: the DOM-free core (PLY loader, HDR loader, IBL precompute, GPU buffers).
// The embeddable element (src/ui) is added by a later module on top of this.
export { RelightError, isRelightError, type RelightErrorCode } from './errors.ts';
export { PlyStreamParser, parsePly, type PlyParseOptions, type PlyParseResult } from './loader/ply-parser.ts';
export type { SplatKind } from './loader/splat-kind.ts';
export type { SplatCloud, SplatMaterial, DroppedCounts } from './loader/splat-cloud.ts';
export { packSplats, unpackSplat, type DecodedSplat } from './loader/splat-packing.ts';
export type { PackedSplats, SplatStreams, SplatStream } from './loader/packed-splats.ts';
export { RECORD_WORDS, bytesPerSplat, splatLayoutWgsl } from './loader/splat-layout.ts';
export { mortonReorder, reorderSplats } from './loader/morton-reorder.ts';
export { DepthSorter, orderErrorFraction, viewDepth, type SortPrecision } from './loader/depth-sort.ts';
export { runLoadPipeline, parseSource, type ByteSource } from './loader/load-pipeline.ts';
export { SplatLoader, startLoaderWorker, type WorkerLike, type LoadProgress, type LoadResult } from './loader/splat-loader.ts';
export { SortScheduler, type DrawOrder } from './loader/sort-scheduler.ts';
export type { LoadedScene, LoadSource } from './loader/messages.ts';
export { guessUpAxis, type UpAxis } from './loader/up-axis.ts';
export { summarizeScene, type SceneSummary } from './loader/inspect.ts';
export { SplatBuffers } from './render/splat-buffers.ts';
export { composeWgsl, type ShaderSources } from './gpu/wgsl-compose.ts';
export { SHADER_SOURCES } from './gpu/shader-sources.ts';
export { RgbeStreamDecoder, decodeRgbe, type RgbeDecodeOptions } from './ibl/rgbe-decoder.ts';
export { decodeRgbeSource, fetchRgbe } from './ibl/rgbe-source.ts';
export type { HdrImage, RgbeImage } from './ibl/rgbe-image.ts';
export { sanitizeRadiance, type SanitizeCounts } from './ibl/rgbe-sanitize.ts';
export { environmentRotation, rotateDirection, mat3ToWgsl, type Mat3, type EnvironmentOrientation } from './ibl/environment-rotation.ts';
export { brdfLutFor, createBrdfLut, BRDF_LUT_FORMAT, BRDF_LUT_SIZE } from './ibl/brdf-lut.ts';
export { buildReferenceEnvironment, buildReferenceEnvironmentFromImage, createReferenceEnvSampler, type ReferenceEnvironment } from './ibl/reference-env.ts';
export { buildStudioEnvironment, planStudioEnvironment, createStudioEnvSampler, type StudioEnvironment, type StudioEnvironmentOptions } from './ibl/studio-env.ts';
export { studioEnvLevels, studioEnvLod, studioEnvWgslConstants, type StudioEnvLevel } from './ibl/studio-env-levels.ts';
