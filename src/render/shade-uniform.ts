import type { Mat3 } from '../ibl/environment-rotation.ts';

/**
 * "Use trained material" off: every splat shades with these (each in [0, 1]); the G-buffer is unchanged, the shading
 * pass reads value·α in place of the blended sums (shaders/render/shade-inputs.wgsl, material_sums).
 */
export interface MaterialOverride {
  readonly reflectance: number;
  readonly roughness: number;
}

/**
 * vec4f 7 of every shading uniform: rgb = the solid colour (display sRGB), w = 1 when a background (solid or the
 * sky) is drawn, 0 for transparent.
 */
export function backgroundVec4(background: readonly [number, number, number] | 'environment' | null): [number, number, number, number] {
  if (background === null) return [0, 0, 0, 0];
  if (background === 'environment') return [0, 0, 0, 1];
  return [background[0], background[1], background[2], 1];
}

/** Throws on a value outside [0, 1] (NaN included). */
export function checkMaterialOverride(m: MaterialOverride): void {
  for (const [name, v] of [['reflectance', m.reflectance], ['roughness', m.roughness]] as const) {
    if (!(v >= 0 && v <= 1)) throw new RangeError(`material override: ${name} must be in [0, 1], got ${v}`);
  }
}

/** What both shading passes' uniforms start with (shaders/render/shade-inputs.wgsl documents the layout). */
export interface ShadeFrameHead {
  /** World → camera (gl-matrix lookAt, column-major). */
  readonly view: Float32Array;
  readonly cameraPosition: readonly [number, number, number];
  readonly focal: number;
  readonly width: number;
  readonly height: number;
  /** World → environment directions (environmentRotation). */
  readonly environmentRotation: Mat3;
  /** Uniform reflectance and roughness in place of the trained ones; absent or null = the trained material. */
  readonly materialOverride?: MaterialOverride | null;
}

/**
 * Writes vec4f 0–3 (camera → world rotation columns, camera position), 4–6 (environment rotation columns), 8
 * (viewport: width, height, focal) and 9 (material override: reflectance, roughness) of a shading uniform; vec4f 7
 * (background) and those after 9 are the pass's own.
 */
export function writeShadeFrameHead(u: Float32Array, frame: ShadeFrameHead): void {
  const v = frame.view;
  // The camera → world rotation is the transpose of the view matrix's rotation (column-major: row k = v[k], v[4+k], v[8+k]).
  u.set([v[0], v[4], v[8], 0], 0);
  u.set([v[1], v[5], v[9], 0], 4);
  u.set([v[2], v[6], v[10], 0], 8);
  u.set([...frame.cameraPosition, 0], 12);
  const m = frame.environmentRotation;
  u.set([m[0], m[1], m[2], 0], 16);
  u.set([m[3], m[4], m[5], 0], 20);
  u.set([m[6], m[7], m[8], 0], 24);
  u.set([frame.width, frame.height, frame.focal, 0], 32);
  const material = frame.materialOverride;
  if (material) checkMaterialOverride(material);
  u.set(material ? [material.reflectance, material.roughness, 0, 0] : [0, 0, 0, 0], 36);
}

/**
 * The bind-group entries of shaders/render/shade-inputs.wgsl (both shading passes): the four G-buffer targets at 0–3,
 * the environment's 2d-array view at 4, the BRDF LUT and its sampler at 5–6, the pass's uniform at 7 and, when the
 * sky is the background, the equirect at 8.
 */
export function shadeInputEntries(
  gbuffer: readonly GPUTextureView[],
  environment: GPUTextureView,
  brdfLut: GPUTexture,
  lutSampler: GPUSampler,
  uniform: GPUBuffer,
  sky: GPUTextureView | null,
): GPUBindGroupEntry[] {
  const [base, normal, albedo, surface] = gbuffer;
  return [
    { binding: 0, resource: base },
    { binding: 1, resource: normal },
    { binding: 2, resource: albedo },
    { binding: 3, resource: surface },
    { binding: 4, resource: environment },
    { binding: 5, resource: brdfLut.createView({ label: 'shade.lut' }) },
    { binding: 6, resource: lutSampler },
    { binding: 7, resource: { buffer: uniform } },
    ...(sky ? [{ binding: 8, resource: sky }] : []),
  ];
}
