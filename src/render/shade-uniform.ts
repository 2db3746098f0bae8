import type { Mat3 } from '../ibl/environment-rotation.ts';

/**
 * "Use trained material" off: every splat shades with these (each in [0, 1]); the G-buffer is unchanged, the shading
 * pass reads value·α in place of the blended sums (shaders/render/shade-inputs.wgsl, material_sums).
 */
export interface MaterialOverride {
  readonly reflectance: number;
  readonly roughness: number;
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
  for (let k = 0; k < 3; k++) writeVec4(u, 4 * k, v[k], v[4 + k], v[8 + k], 0);
  const p = frame.cameraPosition;
  writeVec4(u, 12, p[0], p[1], p[2], 0);
  const m = frame.environmentRotation;
  for (let c = 0; c < 3; c++) writeVec4(u, 16 + 4 * c, m[3 * c], m[3 * c + 1], m[3 * c + 2], 0);
  writeVec4(u, 32, frame.width, frame.height, frame.focal, 0);
  const material = frame.materialOverride;
  if (material) checkMaterialOverride(material);
  writeVec4(u, 36, material ? material.reflectance : 0, material ? material.roughness : 0, 0, 0);
}

/**
 * Writes vec4f 7 of a shading uniform: rgb = the solid colour (display sRGB), w = 1 when a background (solid or the
 * sky) is drawn, 0 for transparent.
 */
export function writeBackground(u: Float32Array, background: readonly [number, number, number] | 'environment' | null): void {
  if (background === null) writeVec4(u, 28, 0, 0, 0, 0);
  else if (background === 'environment') writeVec4(u, 28, 0, 0, 0, 1);
  else writeVec4(u, 28, background[0], background[1], background[2], 1);
}

/** u[at..at+3] = (x, y, z, w): the uniforms are written in place, frame after frame, with no temporary arrays. */
export function writeVec4(u: Float32Array, at: number, x: number, y: number, z: number, w: number): void {
  u[at] = x;
  u[at + 1] = y;
  u[at + 2] = z;
  u[at + 3] = w;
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
