import type { Mat3 } from '../ibl/environment-rotation.ts';
import { writeUniform, type UniformLayout } from '../gpu/uniform-layout.ts';

type ShadeFrameField =
  | 'cameraX'
  | 'cameraY'
  | 'cameraZ'
  | 'cameraPos'
  | 'envX'
  | 'envY'
  | 'envZ'
  | 'background'
  | 'viewport'
  | 'material';
const vec4 = (slot: number) => ({ offset: 16 * slot, type: 'vec4f' as const });

/** ShadeFrame (shaders/render/shade-frame.wgsl): the reference shading and the colour composite pass's uniform. */
export const SHADE_FRAME_LAYOUT: UniformLayout<ShadeFrameField> = {
  struct: 'ShadeFrame',
  shader: 'render/shade-frame.wgsl',
  size: 160,
  fields: {
    cameraX: vec4(0),
    cameraY: vec4(1),
    cameraZ: vec4(2),
    cameraPos: vec4(3),
    envX: vec4(4),
    envY: vec4(5),
    envZ: vec4(6),
    background: vec4(7),
    viewport: vec4(8),
    material: vec4(9),
  },
};

/** StudioShade (shaders/render/shade-studio.wgsl): ShadeFrame's fields at the same offsets, then `light`. */
export const STUDIO_SHADE_LAYOUT: UniformLayout<ShadeFrameField | 'light'> = {
  struct: 'StudioShade',
  shader: 'render/shade-studio.wgsl',
  size: 176,
  fields: { ...SHADE_FRAME_LAYOUT.fields, light: vec4(10) },
};

/**
 * "Use trained material" off: every splat shades with these (each in [0, 1]); the G-buffer is unchanged, the shading
 * pass reads value·α in place of the blended sums (shaders/render/shade-inputs.wgsl, material_sums).
 */
export interface MaterialOverride {
  readonly reflectance: number;
  readonly roughness: number;
}

/**
 * The `background` of every shading uniform: rgb = the solid colour (display sRGB), w = 1 when a background (solid
 * or the sky) is drawn, 0 for transparent.
 */
export function backgroundVec4(
  background: readonly [number, number, number] | 'environment' | null,
): [number, number, number, number] {
  if (background === null) return [0, 0, 0, 0];
  if (background === 'environment') return [0, 0, 0, 1];
  return [background[0], background[1], background[2], 1];
}

/** Throws on a value outside [0, 1] (NaN included). */
export function checkMaterialOverride(m: MaterialOverride): void {
  for (const [name, v] of [
    ['reflectance', m.reflectance],
    ['roughness', m.roughness],
  ] as const) {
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
 * Writes ShadeFrame's camera, environment rotation, viewport and material override into a shading uniform (either
 * layout: StudioShade starts with the same fields); the background and any later field are the pass's own.
 */
export function writeShadeFrameHead(u: ArrayBufferLike, frame: ShadeFrameHead): void {
  const v = frame.view;
  const m = frame.environmentRotation;
  const material = frame.materialOverride;
  if (material) checkMaterialOverride(material);
  writeUniform(SHADE_FRAME_LAYOUT, u, {
    // The camera → world rotation is the transpose of the view matrix's rotation (column-major: row k = v[k], v[4+k], v[8+k]).
    cameraX: [v[0], v[4], v[8], 0],
    cameraY: [v[1], v[5], v[9], 0],
    cameraZ: [v[2], v[6], v[10], 0],
    cameraPos: [...frame.cameraPosition, 0],
    envX: [m[0], m[1], m[2], 0],
    envY: [m[3], m[4], m[5], 0],
    envZ: [m[6], m[7], m[8], 0],
    viewport: [frame.width, frame.height, frame.focal, 0],
    material: material ? [material.reflectance, material.roughness, 0, 0] : [0, 0, 0, 0],
  });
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
