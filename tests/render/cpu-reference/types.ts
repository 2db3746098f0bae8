/**
 * Boundary types of the float64 CPU reference renderer (refgaussian.md §2.1–2.5, §6).
 *
 * Image layout of every output array: row-major, row 0 at the top, `width` pixels per row; RGB / XYZ images
 * interleave 3 values per pixel (index 3·(row·width + col) + channel), scalar images hold 1 value per pixel.
 */

export type Vec3 = readonly [number, number, number];
export type Rgb = readonly [number, number, number];

/** Environment and BRDF look-ups supplied by the caller (the oracle does not know how they are stored). */
export interface CpuLighting {
  /**
   * Environment radiance along world direction `dir` for the premultiplied pixel roughness `roughness`
   * (used as-is, not clamped), after the sigmoid, in the reference's sRGB-encoded domain (§2.3, §3).
   * `dir` is R = normalize(2·n·(n·w_o) − w_o), a unit vector unless R degenerates to ~0 (|R|² < 1e-20).
   */
  readonly light: (dir: Vec3, roughness: number) => Rgb;
  /** Split-sum BRDF LUT: (NdotV, roughness), both already clamped to [0, 1] → [A (scale on F0), B (bias)]. */
  readonly lut: (nov: number, roughness: number) => readonly [number, number];
  /** Background colour, composited as bg·(1 − alpha). */
  readonly background: Rgb;
}

/**
 * Which pixels a splat is evaluated at (after which the alpha ≥ 1/255 rule applies everywhere).
 * - 'aabb' (default): pixels whose centre lies in the rectangle point_image ± h per axis, with
 *   h = max(extent_axis, 3·FilterSize) — the 3σ AABB of compute_aabb, widened to the reach of the
 *   2-px low-pass term (FilterSize = 0.707106, as the reference's `radius` does). This is what a GPU quad
 *   should cover.
 * - 'tiles': the reference's own rule — every pixel of every 16×16 tile touched by getRect with the square
 *   radius ceil(max(extent.x, extent.y, 3·FilterSize)). Pixels between 3σ and the tile edge can then get
 *   alpha up to 0.99·e^−4.5 ≈ 0.011 in the reference; 'aabb' drops them.
 */
export type FootprintMode = 'aabb' | 'tiles';

export interface CpuRenderOptions {
  /** Near cull: splats with view depth ≤ near are dropped, intersections with depth < near skipped. Default 0.2. */
  readonly near?: number;
  /**
   * Apply the reference's "if T·(1−alpha) < 1e-4: stop, without adding that splat" rule. Default true.
   * The GPU composites back-to-front and cannot replicate it; pass false to compare with that.
   */
  readonly earlyOut?: boolean;
  /** SH degree to evaluate, at most the scene's (default: the scene's). */
  readonly shDegree?: number;
  /** Default 'aabb'. */
  readonly footprint?: FootprintMode;
  /**
   * Sub-pixel position of the per-pixel shading ray (w_o): 0.5 (default) = the pixel centre, as the camera
   * module and the rasterizer use; 0 = the reference's `sample_camera_rays`, which puts pixel (i, j) at integer
   * (i, j) with cx = W/2 (a half-pixel offset inside the reference, refgaussian.md §2.3).
   */
  readonly shadingRayOffset?: number;
}

export interface CpuRenderStats {
  readonly splats: number;
  /** Dropped by the near cull (view depth ≤ near). */
  readonly culledNear: number;
  /** Dropped because the centre sees the surfel exactly edge-on (cos = 0). */
  readonly culledEdgeOn: number;
  /** Dropped by compute_aabb (d = 0) or, in 'tiles' mode, by an empty tile rectangle. */
  readonly culledFootprint: number;
  /** Splat-pixel pairs that were blended (added with weight w = alpha·T). */
  readonly blended: number;
  /** Pixels that stopped at the T·(1−alpha) < 1e-4 rule. */
  readonly earlyOutPixels: number;
}

export interface CpuRenderResult {
  readonly width: number;
  readonly height: number;
  /** Final colour, clamped to [0, 1] (3 per pixel). */
  readonly shaded: Float64Array;
  /** C = Σ w·base, premultiplied, bg = 0 (3 per pixel). */
  readonly base: Float64Array;
  /** normal_map = N_world / max(alpha, 1e-6), not renormalised (3 per pixel). Zero where nothing was blended. */
  readonly normal: Float64Array;
  /** Σ w·roughness, premultiplied (1 per pixel). */
  readonly roughness: Float64Array;
  /** Σ w·reflectance, premultiplied (1 per pixel). */
  readonly reflectance: Float64Array;
  /** Σ w·albedo, premultiplied (3 per pixel). */
  readonly albedo: Float64Array;
  /** light(R, rough_p) as returned by the callback (3 per pixel); zero for scenes without material. */
  readonly envAtR: Float64Array;
  /** light·alpha·spec_w, the specular term before clamping (3 per pixel); zero without material. */
  readonly specular: Float64Array;
  /** 1 − T_final (1 per pixel). */
  readonly alpha: Float64Array;
  /** D / alpha: expected intersection depth along the camera's forward axis; 0 where alpha = 0 (1 per pixel). */
  readonly depth: Float64Array;
  /** D = Σ w·depth, raw premultiplied sum (1 per pixel). */
  readonly depthSum: Float64Array;
  /** R = normalize(2·normal_map·NdotV − w_o), world space (3 per pixel); computed for every pixel. */
  readonly reflDir: Float64Array;
  /** NdotV = dot(w_o, normal_map), unclamped (1 per pixel). */
  readonly nDotV: Float64Array;
  readonly stats: CpuRenderStats;
}
