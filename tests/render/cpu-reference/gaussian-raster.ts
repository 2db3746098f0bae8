/**
 * Float64 CPU reference for standard 3DGS scenes (refgaussian.md §6, the 3DGS rasteriser), written from the EWA
 * formulas in COLMAP camera space (x right, y down, z forward; camera-frame.ts), not from the GPU code:
 *
 * - cull centres with z ≤ near (0.2);
 * - Σ = R(q)·diag(s²)·R(q)ᵀ in world space, Σc = Rc·Σ·Rcᵀ in camera space;
 * - the affine approximation of the projection u = f·x/z + cx, v = f·y/z + cy at the centre, with x/z and y/z first
 *   clamped to ±1.3·(W/2)/f and ±1.3·(H/2)/f: J = [[f/z, 0, −f·x/z²], [0, f/z, −f·y/z²]];
 * - Σ2D = J·Σc·Jᵀ + 0.3·I, its inverse the conic; the centre projects exactly (unclamped);
 * - per pixel centre p (continuous coordinates, +½): d = centre − p, power = −½·dᵀ·Σ2D⁻¹·d; the splat counts where
 *   power ≥ −4.5 (inside its 3σ ellipse) and α = min(0.99, o·e^power) ≥ 1/255;
 * - front-to-back by z (no early-out: the GPU composites back to front), w = α·T, C += w·colour, T ·= 1 − α,
 *   colour = max(SH colour, 0) seen from the camera centre.
 */
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import type { PinholeCamera } from '../../../src/render/camera.ts';
import { colmapCamera, rotateToCamera, worldToCamera } from './camera-frame.ts';
import { baseColor, shRestPerChannel } from './sh.ts';
import { ALPHA_MAX, ALPHA_MIN } from './surfel-raster.ts';

const DILATION = 0.3;
const GUARD = 1.3;
const CUTOFF_POWER = -4.5;

export interface GaussianCpuResult {
  readonly width: number;
  readonly height: number;
  /** Σ w·colour (3 per pixel), premultiplied. */
  readonly color: Float64Array;
  /** 1 − T (1 per pixel). */
  readonly alpha: Float64Array;
  /** Splats left after the near cull. */
  readonly drawn: number;
}

interface Prepared {
  readonly z: number;
  readonly cx: number;
  readonly cy: number;
  /** Conic a, b, c: power = −½(a·dx² + 2b·dx·dy + c·dy²). */
  readonly a: number;
  readonly b: number;
  readonly c: number;
  readonly hx: number;
  readonly hy: number;
  readonly opacity: number;
  readonly color: readonly [number, number, number];
}

/** Row-major 3×3 rotation of a unit quaternion (w, x, y, z). */
function rotation(w: number, x: number, y: number, z: number): number[] {
  return [
    1 - 2 * (y * y + z * z),
    2 * (x * y - w * z),
    2 * (x * z + w * y),
    2 * (x * y + w * z),
    1 - 2 * (x * x + z * z),
    2 * (y * z - w * x),
    2 * (x * z - w * y),
    2 * (y * z + w * x),
    1 - 2 * (x * x + y * y),
  ];
}

export function renderGaussiansCpu(scene: SplatCloud, camera: PinholeCamera, near = 0.2): GaussianCpuResult {
  if (scene.kind !== '3dgs' || scene.scaleComponents !== 3) throw new Error('renderGaussiansCpu takes 3DGS scenes');
  const cam = colmapCamera(camera);
  const { width, height, focal: f } = cam;
  const limX = (GUARD * width) / 2 / f,
    limY = (GUARD * height) / 2 / f;
  const restStride = 3 * shRestPerChannel(scene.shDegree);
  const basis = new Float64Array(16);
  const prepared: Prepared[] = [];
  for (let i = 0; i < scene.count; i++) {
    const p: [number, number, number] = [
      scene.positions[3 * i],
      scene.positions[3 * i + 1],
      scene.positions[3 * i + 2],
    ];
    const [x, y, z] = worldToCamera(cam, p);
    if (!(z > near)) continue;
    const q = scene.rotations.subarray(4 * i, 4 * i + 4);
    const r = rotation(q[0], q[1], q[2], q[3]);
    const s = [scene.scales[3 * i], scene.scales[3 * i + 1], scene.scales[3 * i + 2]];
    // Columns of M = Rc·R·S in camera space (Σc = M·Mᵀ).
    const cols = [0, 1, 2].map((k) => rotateToCamera(cam, [r[k] * s[k], r[3 + k] * s[k], r[6 + k] * s[k]]));
    const tx = Math.min(limX, Math.max(-limX, x / z)) * z;
    const ty = Math.min(limY, Math.max(-limY, y / z)) * z;
    const j0 = [f / z, 0, (-f * tx) / (z * z)];
    const j1 = [0, f / z, (-f * ty) / (z * z)];
    const ja = cols.map((m) => j0[0] * m[0] + j0[1] * m[1] + j0[2] * m[2]);
    const jb = cols.map((m) => j1[0] * m[0] + j1[1] * m[1] + j1[2] * m[2]);
    const sxx = ja[0] ** 2 + ja[1] ** 2 + ja[2] ** 2 + DILATION;
    const sxy = ja[0] * jb[0] + ja[1] * jb[1] + ja[2] * jb[2];
    const syy = jb[0] ** 2 + jb[1] ** 2 + jb[2] ** 2 + DILATION;
    const det = sxx * syy - sxy * sxy;
    if (!(det > 0)) continue;
    const dir = [p[0] - cam.center[0], p[1] - cam.center[1], p[2] - cam.center[2]];
    const len = Math.hypot(dir[0], dir[1], dir[2]);
    const color = baseColor(
      scene.colors,
      scene.shRest,
      restStride,
      i,
      [dir[0] / len, dir[1] / len, dir[2] / len],
      scene.shDegree,
      basis,
    );
    prepared.push({
      z,
      cx: (f * x) / z + cam.cx,
      cy: (f * y) / z + cam.cy,
      a: syy / det,
      b: -sxy / det,
      c: sxx / det,
      hx: 3 * Math.sqrt(sxx),
      hy: 3 * Math.sqrt(syy),
      opacity: scene.opacities[i],
      color,
    });
  }
  prepared.sort((u, v) => u.z - v.z);
  const n = width * height;
  const color = new Float64Array(3 * n);
  const alpha = new Float64Array(n);
  const T = new Float64Array(n).fill(1);
  for (const g of prepared) {
    // Every pixel whose centre lies in the 3σ ellipse's box (the ellipse test below is what decides).
    const c0 = Math.max(0, Math.ceil(g.cx - g.hx - 0.5)),
      c1 = Math.min(width - 1, Math.floor(g.cx + g.hx - 0.5));
    const r0 = Math.max(0, Math.ceil(g.cy - g.hy - 0.5)),
      r1 = Math.min(height - 1, Math.floor(g.cy + g.hy - 0.5));
    for (let row = r0; row <= r1; row++) {
      for (let col = c0; col <= c1; col++) {
        const dx = g.cx - (col + 0.5),
          dy = g.cy - (row + 0.5);
        const power = -0.5 * (g.a * dx * dx + 2 * g.b * dx * dy + g.c * dy * dy);
        if (power < CUTOFF_POWER) continue;
        const a = Math.min(ALPHA_MAX, g.opacity * Math.exp(power));
        if (a < ALPHA_MIN) continue;
        const pix = row * width + col;
        const w = a * T[pix];
        for (let k = 0; k < 3; k++) color[3 * pix + k] += w * g.color[k];
        T[pix] *= 1 - a;
      }
    }
  }
  for (let i = 0; i < n; i++) alpha[i] = 1 - T[i];
  return { width, height, color, alpha, drawn: prepared.length };
}
