/**
 * Per-splat preprocessing of the 2DGS surfel rasterizer (refgaussian.md §2.1–2.2), in float64, re-derived from the
 * formulas rather than from any GPU code:
 *
 * - near cull: view depth p_view.z ≤ near → dropped (in_frustum);
 * - splat → pixel homography M (compute_transmat): a point (u, v) of the splat plane, in units of σ, is
 *   p + u·s0·R[:,0] + v·s1·R[:,1] in world space; in camera space with pixel projection
 *   [x·w, y·w, w]ᵀ = M·(u, v, 1)ᵀ, M = K·[Rc·L0 | Rc·L1 | p_view], K = [f 0 cx; 0 f cy; 0 0 1].
 *   Rows Tu, Tv, Tw of M are what the per-pixel intersection uses;
 * - normal = R(q)·ẑ, flipped to face the camera from the centre (DUAL_VISIABLE: cos = −p_view·n_view,
 *   dropped if 0, flipped if < 0);
 * - compute_aabb at cutoff 3 (TIGHTBBOX 0): the bounding box of the projected 3σ ellipse, from the dual conic
 *   M·diag(9, 9, −1)·Mᵀ; point_image is its centre (used by the low-pass term), extent its half-size
 *   (sqrt floored at 1e-4 under the root);
 * - base colour from SH.
 */
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { type ColmapCamera, rotateToCamera, worldToCamera } from './camera-frame.ts';
import { baseColor, shRestPerChannel } from './sh.ts';
import type { FootprintMode } from './types.ts';

/** 3σ cutoff of compute_aabb with TIGHTBBOX 0. */
export const CUTOFF = 3;
/** The reference's FilterSize (√2/2, as written in the CUDA source); its low-pass reach is CUTOFF·FilterSize px. */
export const FILTER_SIZE = 0.707106;
/** rho2d = FilterInvSquare · |point_image − pix|². */
export const FILTER_INV_SQUARE = 2;
/** Reference tile size (BLOCK_X = BLOCK_Y). */
export const TILE = 16;

export interface PreparedSplat {
  readonly index: number;
  /** View depth of the centre (sort key). */
  readonly depth: number;
  /** Rows of M. */
  readonly tu: Float64Array;
  readonly tv: Float64Array;
  readonly tw: Float64Array;
  /** compute_aabb centre, continuous pixel coordinates. */
  readonly px: number;
  readonly py: number;
  /** compute_aabb half-size of the 3σ ellipse, pixels (before widening to the low-pass reach). */
  readonly ex: number;
  readonly ey: number;
  /** Inclusive pixel rectangle (col/row) the splat is evaluated at, clipped to the image. */
  readonly col0: number;
  readonly col1: number;
  readonly row0: number;
  readonly row1: number;
  readonly opacity: number;
  /** Camera-facing normal, world space. */
  readonly normal: readonly [number, number, number];
  readonly base: readonly [number, number, number];
  /** [reflectance, roughness, albedo r, g, b]; zeros when the scene has no material. */
  readonly feature: readonly [number, number, number, number, number];
}

export interface SetupCounts {
  culledNear: number;
  culledEdgeOn: number;
  culledFootprint: number;
}

export interface SetupOptions {
  readonly near: number;
  readonly shDegree: number;
  readonly footprint: FootprintMode;
}

/** Local axes of a (w, x, y, z) quaternion, used as given (SplatCloud stores them L2-normalised). */
function quatAxes(w: number, x: number, y: number, z: number): [number[], number[], number[]] {
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)],
    [2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)],
    [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)],
  ];
}

interface Aabb {
  readonly px: number;
  readonly py: number;
  readonly ex: number;
  readonly ey: number;
}

/** compute_aabb: bounding box of the conic u² + v² = c² mapped by M (rows tu, tv, tw). Null when d = 0. */
function computeAabb(tu: Float64Array, tv: Float64Array, tw: Float64Array, cutoff: number): Aabb | null {
  const c2 = cutoff * cutoff;
  const t = [c2, c2, -1];
  const d = t[0] * tw[0] * tw[0] + t[1] * tw[1] * tw[1] + t[2] * tw[2] * tw[2];
  if (d === 0) return null;
  const f = [t[0] / d, t[1] / d, t[2] / d];
  const dot3 = (a: Float64Array, b: Float64Array): number =>
    f[0] * a[0] * b[0] + f[1] * a[1] * b[1] + f[2] * a[2] * b[2];
  const px = dot3(tu, tw);
  const py = dot3(tv, tw);
  const ex = Math.sqrt(Math.max(1e-4, px * px - dot3(tu, tu)));
  const ey = Math.sqrt(Math.max(1e-4, py * py - dot3(tv, tv)));
  return { px, py, ex, ey };
}

/** Inclusive pixel rectangle for a footprint mode; null when the reference would drop the splat ('tiles', empty rect). */
function footprintRect(
  box: Aabb,
  mode: FootprintMode,
  width: number,
  height: number,
): { col0: number; col1: number; row0: number; row1: number } | null {
  const reach = CUTOFF * FILTER_SIZE;
  if (mode === 'aabb') {
    const hx = Math.max(box.ex, reach);
    const hy = Math.max(box.ey, reach);
    // Pixel centre col + ½ within [px − hx, px + hx].
    return {
      col0: Math.max(0, Math.ceil(box.px - hx - 0.5)),
      col1: Math.min(width - 1, Math.floor(box.px + hx - 0.5)),
      row0: Math.max(0, Math.ceil(box.py - hy - 0.5)),
      row1: Math.min(height - 1, Math.floor(box.py + hy - 0.5)),
    };
  }
  // getRect in the reference's integer pixel coordinates (continuous − ½), C-style truncating int casts.
  const radius = Math.ceil(Math.max(box.ex, box.ey, reach));
  const gx = Math.ceil(width / TILE);
  const gy = Math.ceil(height / TILE);
  const x = box.px - 0.5;
  const y = box.py - 0.5;
  const clampTile = (v: number, g: number): number => Math.min(g, Math.max(0, Math.trunc(v)));
  const tx0 = clampTile((x - radius) / TILE, gx);
  const ty0 = clampTile((y - radius) / TILE, gy);
  const tx1 = clampTile((x + radius + TILE - 1) / TILE, gx);
  const ty1 = clampTile((y + radius + TILE - 1) / TILE, gy);
  if ((tx1 - tx0) * (ty1 - ty0) === 0) return null;
  return {
    col0: tx0 * TILE,
    col1: Math.min(width, tx1 * TILE) - 1,
    row0: ty0 * TILE,
    row1: Math.min(height, ty1 * TILE) - 1,
  };
}

/** Prepares every splat that survives the culls, sorted by view depth of the centre (ties: file order). */
export function setupSurfels(
  scene: SplatCloud,
  cam: ColmapCamera,
  options: SetupOptions,
  counts: SetupCounts,
): PreparedSplat[] {
  const out: PreparedSplat[] = [];
  const restStride = 3 * shRestPerChannel(scene.shDegree);
  if (scene.shRest && scene.shRest.length !== restStride * scene.count) {
    throw new Error(`shRest holds ${scene.shRest.length} values, expected ${restStride * scene.count}`);
  }
  const basis = new Float64Array(15);
  const { positions: pos, scales, rotations: rot, material } = scene;
  const f = cam.focal;
  for (let i = 0; i < scene.count; i++) {
    const p: [number, number, number] = [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]];
    const pv = worldToCamera(cam, p);
    if (pv[2] <= options.near) {
      counts.culledNear++;
      continue;
    }
    const [ax, ay, az] = quatAxes(rot[4 * i], rot[4 * i + 1], rot[4 * i + 2], rot[4 * i + 3]);
    const s0 = scales[2 * i];
    const s1 = scales[2 * i + 1];
    const a = rotateToCamera(cam, [ax[0] * s0, ax[1] * s0, ax[2] * s0]);
    const b = rotateToCamera(cam, [ay[0] * s1, ay[1] * s1, ay[2] * s1]);
    const nv = rotateToCamera(cam, [az[0], az[1], az[2]]);
    const tw = Float64Array.of(a[2], b[2], pv[2]);
    const tu = Float64Array.of(f * a[0] + cam.cx * a[2], f * b[0] + cam.cx * b[2], f * pv[0] + cam.cx * pv[2]);
    const tv = Float64Array.of(f * a[1] + cam.cy * a[2], f * b[1] + cam.cy * b[2], f * pv[1] + cam.cy * pv[2]);
    const cos = -(pv[0] * nv[0] + pv[1] * nv[1] + pv[2] * nv[2]);
    if (cos === 0) {
      counts.culledEdgeOn++;
      continue;
    }
    const sign = cos > 0 ? 1 : -1;
    const box = computeAabb(tu, tv, tw, CUTOFF);
    const rect = box ? footprintRect(box, options.footprint, cam.width, cam.height) : null;
    if (!box || !rect) {
      counts.culledFootprint++;
      continue;
    }
    const dx = p[0] - cam.center[0];
    const dy = p[1] - cam.center[1];
    const dz = p[2] - cam.center[2];
    const inv = 1 / Math.hypot(dx, dy, dz);
    const base = baseColor(
      scene.colors,
      scene.shRest,
      restStride,
      i,
      [dx * inv, dy * inv, dz * inv],
      options.shDegree,
      basis,
    );
    const feature: [number, number, number, number, number] = material
      ? [
          material.reflectance[i],
          material.roughness[i],
          material.albedo[3 * i],
          material.albedo[3 * i + 1],
          material.albedo[3 * i + 2],
        ]
      : [0, 0, 0, 0, 0];
    out.push({
      index: i,
      depth: pv[2],
      tu,
      tv,
      tw,
      px: box.px,
      py: box.py,
      ex: box.ex,
      ey: box.ey,
      ...rect,
      opacity: scene.opacities[i],
      normal: [sign * az[0], sign * az[1], sign * az[2]],
      base,
      feature,
    });
  }
  out.sort((s, t) => s.depth - t.depth || s.index - t.index);
  return out;
}
