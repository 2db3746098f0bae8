/**
 * Float64 CPU reference renderer for Ref-Gaussian / 2DGS surfel scenes (refgaussian.md §2.1–2.5, §6): the oracle
 * the GPU renderer is compared against. Written from the reference formulas only; see the module headers for
 * each step and camera-frame.ts for the camera-space and pixel conventions.
 *
 *   renderReferenceCpu(scene, camera, lighting, options?) → CpuRenderResult
 *
 * Pipeline: surfel-setup.ts (per splat: near cull, homography, facing normal, compute_aabb, SH base colour, depth
 * sort) → surfel-raster.ts (per pixel: ray–splat intersection, front-to-back blending into premultiplied sums) →
 * shade.ts (per pixel: deferred split-sum IBL shading).
 */
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import type { PinholeCamera } from '../../../src/render/camera.ts';
import { colmapCamera } from './camera-frame.ts';
import { shadePixels } from './shade.ts';
import { rasterizeSurfels } from './surfel-raster.ts';
import { type SetupCounts, setupSurfels } from './surfel-setup.ts';
import type { CpuLighting, CpuRenderOptions, CpuRenderResult } from './types.ts';

export type * from './types.ts';
export { colmapCamera, pixelRayWorld, type ColmapCamera } from './camera-frame.ts';
export { SH_C1, SH_C2, SH_C3, shBasis } from './sh.ts';

export const DEFAULT_NEAR = 0.2;

export function renderReferenceCpu(
  scene: SplatCloud,
  camera: PinholeCamera,
  lighting: CpuLighting,
  options: CpuRenderOptions = {},
): CpuRenderResult {
  if (scene.kind === '3dgs' || scene.scaleComponents !== 2) throw new Error('not supported by the CPU reference');
  const near = options.near ?? DEFAULT_NEAR;
  const shDegree = Math.min(scene.shDegree, options.shDegree ?? scene.shDegree);
  const cam = colmapCamera(camera);
  const counts: SetupCounts = { culledNear: 0, culledEdgeOn: 0, culledFootprint: 0 };
  const splats = setupSurfels(scene, cam, { near, shDegree, footprint: options.footprint ?? 'aabb' }, counts);
  const g = rasterizeSurfels(splats, cam.width, cam.height, { near, earlyOut: options.earlyOut ?? true });
  const s = shadePixels(g, cam, lighting, scene.material !== null, options.shadingRayOffset ?? 0.5);
  const n = cam.width * cam.height;
  const roughness = new Float64Array(n);
  const reflectance = new Float64Array(n);
  const albedo = new Float64Array(3 * n);
  const depth = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    reflectance[i] = g.feature[5 * i];
    roughness[i] = g.feature[5 * i + 1];
    for (let c = 0; c < 3; c++) albedo[3 * i + c] = g.feature[5 * i + 2 + c];
    depth[i] = g.alpha[i] > 0 ? g.depth[i] / g.alpha[i] : 0;
  }
  return {
    width: cam.width,
    height: cam.height,
    shaded: s.shaded,
    base: g.color,
    normal: s.normal,
    roughness,
    reflectance,
    albedo,
    envAtR: s.envAtR,
    specular: s.specular,
    alpha: g.alpha,
    depth,
    depthSum: g.depth,
    reflDir: s.reflDir,
    nDotV: s.nDotV,
    stats: { splats: scene.count, ...counts, blended: g.blended, earlyOutPixels: g.earlyOutPixels },
  };
}
