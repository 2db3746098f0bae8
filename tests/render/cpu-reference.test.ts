// Float64 CPU reference renderer (tests/render/cpu-reference/): each test pins one behaviour of the reference
// (refgaussian.md §2.1–2.5, §5 pitfalls 2, 3, 9) with numbers worked out here from the formulas, independently of
// the renderer's code path where possible.
import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { focalLengthPixels, type PinholeCamera } from '../../src/render/camera.ts';
import {
  type CpuLighting,
  type CpuRenderOptions,
  type CpuRenderResult,
  type Rgb,
  type Vec3,
  SH_C1,
  SH_C3,
  renderReferenceCpu,
} from './cpu-reference/index.ts';
import { colmapCamera } from './cpu-reference/camera-frame.ts';
import { setupSurfels } from './cpu-reference/surfel-setup.ts';
import { type TestSurfel, makeSurfelScene } from './cpu-reference/test-scene.ts';
import { mat4, vec3 } from 'gl-matrix';

// Camera on +Z looking at the origin; odd, non-square image so the optical axis passes through the centre of
// pixel (CX, CY) and x/y mix-ups show.
const W = 41;
const H = 33;
const CX = 20; // (W/2 − ½)
const CY = 16;
const DIST = 5;
const CAMERA: PinholeCamera = { eye: [0, 0, DIST], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 60, width: W, height: H };
const F = focalLengthPixels(CAMERA);

const BLACK: Rgb = [0, 0, 0];
const lighting = (light: CpuLighting['light'], lut: CpuLighting['lut'], background: Rgb = BLACK): CpuLighting => ({
  light,
  lut,
  background,
});
const NO_LIGHT = lighting(
  () => BLACK,
  () => [0, 0],
);

const px = (col: number, row: number): number => row * W + col;
const rgbAt = (a: Float64Array, col: number, row: number, w = W): [number, number, number] => {
  const i = 3 * (row * w + col);
  return [a[i], a[i + 1], a[i + 2]];
};
const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const neg = (a: Vec3): [number, number, number] => [-a[0], -a[1], -a[2]];
const normalize = (a: Vec3): [number, number, number] => {
  const l = Math.hypot(a[0], a[1], a[2]);
  return [a[0] / l, a[1] / l, a[2] / l];
};
/** World-space unit ray through the centre of pixel (col, row) for CAMERA, written out by hand. */
const rayDir = (col: number, row: number): [number, number, number] =>
  normalize([(col + 0.5 - W / 2) / F, -(row + 0.5 - H / 2) / F, -1]);
const expectVec = (got: readonly number[], want: readonly number[], digits = 12): void => {
  expect(got.length).toBe(want.length);
  got.forEach((g, i) => expect(g).toBeCloseTo(want[i], digits));
};
const f32 = Math.fround;
/** Local +Z of splat i's stored (float32) quaternion: the exact normal the renderer sees. */
const storedNormal = (scene: SplatCloud, i: number): [number, number, number] => {
  const [w, x, y, z] = scene.rotations.subarray(4 * i, 4 * i + 4);
  return [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
};

function render(
  surfels: readonly TestSurfel[],
  light: CpuLighting,
  options?: CpuRenderOptions,
  kind?: '2dgs' | 'ref-gaussian',
): CpuRenderResult {
  return renderReferenceCpu(makeSurfelScene(surfels, { kind }), CAMERA, light, options);
}

/**
 * Alpha of a fronto-parallel surfel (normal ±Z) centred at (x0, y0, z0), from first principles: the pixel ray
 * hits the plane z = z0 at t = (DIST − z0); local coordinates in σ; low-pass 2·|projected centre − pixel|².
 */
function frontoAlpha(col: number, row: number, c: Vec3, sx: number, sy: number, opacity: number): number {
  const depth = DIST - c[2];
  const gx = ((col + 0.5 - W / 2) / F) * depth; // world x of the hit
  const gy = (-(row + 0.5 - H / 2) / F) * depth;
  const rho3d = ((gx - c[0]) / sx) ** 2 + ((gy - c[1]) / sy) ** 2;
  const cu = W / 2 + (F * c[0]) / depth; // projected centre, continuous pixel coordinates
  const cv = H / 2 - (F * c[1]) / depth;
  const rho2d = 2 * ((col + 0.5 - cu) ** 2 + (row + 0.5 - cv) ** 2);
  const a = Math.min(0.99, opacity * Math.exp(-0.5 * Math.min(rho3d, rho2d)));
  return a < 1 / 255 ? 0 : a;
}

const COLOR0: Rgb = [0.5, 0.5, 0.5];

describe('surfel footprint (2DGS ray–splat intersection)', () => {
  const S0 = f32(0.6);
  const S1 = f32(0.4);
  const OPA = f32(0.9);
  const sigmaX = (S0 * F) / DIST; // σ in pixels: 3.43
  const sigmaY = (S1 * F) / DIST; // 2.29
  const big: TestSurfel = { position: [0, 0, 0], scale: [S0, S1], opacity: OPA, color: [0.5, 0.5, 0.5] };

  it('has alpha = min(0.99, opacity) at the centre, falls as exp(−ρ/2), and is zero outside the 3σ AABB', () => {
    expect(3 * sigmaX).toBeGreaterThan(10.1); // the pixel 10 columns out is inside 3σ, 11 is outside
    expect(3 * sigmaX).toBeLessThan(10.9);
    expect(3 * sigmaY).toBeGreaterThan(6.1);
    expect(3 * sigmaY).toBeLessThan(6.9);
    const r = render([big], NO_LIGHT);
    expect(r.alpha[px(CX, CY)]).toBeCloseTo(OPA, 14);
    // Known offsets along each axis: ρ = (Δ/σ_px)² (the 3D term wins for σ_px > 1/√2).
    for (const d of [1, 2, 5, 10]) {
      expect(r.alpha[px(CX + d, CY)]).toBeCloseTo(OPA * Math.exp(-0.5 * (d / sigmaX) ** 2), 12);
      expect(r.alpha[px(CX - d, CY)]).toBeCloseTo(OPA * Math.exp(-0.5 * (d / sigmaX) ** 2), 12);
    }
    for (const d of [1, 3, 6])
      expect(r.alpha[px(CX, CY + d)]).toBeCloseTo(OPA * Math.exp(-0.5 * (d / sigmaY) ** 2), 12);
    expect(r.alpha[px(CX + 3, CY - 2)]).toBeCloseTo(OPA * Math.exp(-0.5 * ((3 / sigmaX) ** 2 + (2 / sigmaY) ** 2)), 12);
    // Just outside 3σ the Gaussian is still above 1/255, but the AABB cuts it.
    expect(OPA * Math.exp(-0.5 * (11 / sigmaX) ** 2)).toBeGreaterThan(1 / 255);
    expect(r.alpha[px(CX + 11, CY)]).toBe(0);
    expect(r.alpha[px(CX - 11, CY)]).toBe(0);
    expect(OPA * Math.exp(-0.5 * (7 / sigmaY) ** 2)).toBeGreaterThan(1 / 255);
    expect(r.alpha[px(CX, CY + 7)]).toBe(0);
    // Every pixel against the first-principles formula, with the AABB rule.
    for (let row = 0; row < H; row++) {
      for (let col = 0; col < W; col++) {
        const inside = Math.abs(col - CX) <= 3 * sigmaX && Math.abs(row - CY) <= 3 * sigmaY;
        const want = inside ? frontoAlpha(col, row, [0, 0, 0], S0, S1, OPA) : 0;
        expect(r.alpha[px(col, row)]).toBeCloseTo(want, 12);
      }
    }
    // Depth: the hit lies on the plane 5 units in front of the camera.
    expect(r.depth[px(CX + 4, CY + 2)]).toBeCloseTo(DIST, 12);
    expect(r.depthSum[px(CX + 4, CY + 2)]).toBeCloseTo(DIST * r.alpha[px(CX + 4, CY + 2)], 12);
  });

  it("caps alpha at 0.99; 'tiles' mode evaluates the whole touched 16×16 tile like the CUDA reference", () => {
    expect(render([{ ...big, opacity: 0.999 }], NO_LIGHT).alpha[px(CX, CY)]).toBeCloseTo(0.99, 14);
    const t = render([big], NO_LIGHT, { footprint: 'tiles' });
    // radius = ceil(3σx) = 11 → tiles 0..1 in x (columns 0..31): column 31 (11 px out) is evaluated, 32 is not.
    expect(t.alpha[px(CX + 11, CY)]).toBeCloseTo(OPA * Math.exp(-0.5 * (11 / sigmaX) ** 2), 12);
    expect(t.alpha[px(32, CY)]).toBe(0);
    expect(t.alpha[px(CX, CY)]).toBeCloseTo(OPA, 14);
  });

  it('maps world +x to the right and +y up, and a sub-pixel surfel to the 2-px low-pass blob', () => {
    const c: Vec3 = [1, 0.5, 0];
    const tiny: TestSurfel = { position: c, scale: [f32(0.01), f32(0.01)], opacity: OPA, color: [1, 1, 1] };
    const r = render([tiny], NO_LIGHT);
    const cu = W / 2 + (F * c[0]) / DIST; // 26.21
    const cv = H / 2 - (F * c[1]) / DIST; // 13.64
    let best = 0;
    for (let i = 1; i < W * H; i++) if (r.alpha[i] > r.alpha[best]) best = i;
    expect([best % W, Math.floor(best / W)]).toEqual([Math.floor(cu), Math.floor(cv)]);
    for (let row = 0; row < H; row++) {
      for (let col = 0; col < W; col++) {
        const d2 = (col + 0.5 - cu) ** 2 + (row + 0.5 - cv) ** 2;
        // The AABB is widened to the low-pass reach 3·0.707106 px per axis.
        const inside = Math.abs(col + 0.5 - cu) <= 3 * 0.707106 && Math.abs(row + 0.5 - cv) <= 3 * 0.707106;
        const a = OPA * Math.exp(-d2);
        expect(r.alpha[px(col, row)]).toBeCloseTo(inside && a >= 1 / 255 ? a : 0, 12);
      }
    }
  });

  it('culls splats at view depth ≤ 0.2 and surfels seen exactly edge-on', () => {
    const near = render(
      [
        { ...big, position: [0, 0, DIST - 0.15] },
        { ...big, position: [0, 0, DIST - 0.2] },
      ],
      NO_LIGHT,
    );
    expect(near.stats.culledNear).toBe(2);
    expect(near.alpha.every((a) => a === 0)).toBe(true);
    const side: PinholeCamera = { ...CAMERA, eye: [5, 0, 0] };
    const edge = renderReferenceCpu(makeSurfelScene([big]), side, NO_LIGHT); // normal +Z ⟂ view direction −X
    expect(edge.stats.culledEdgeOn).toBe(1);
    expect(edge.alpha.every((a) => a === 0)).toBe(true);
  });

  it('evaluates SH in world space along normalize(p − campos), adding the higher bands to colors, clamped ≥ 0', () => {
    const rest = new Array<number>(45).fill(0);
    rest[3 * 1 + 0] = 0.2; // SH index 2 (C1·z), red
    rest[3 * 11 + 1] = 0.1; // SH index 12 (C3[3]·z·(2z² − 3x² − 3y²)), green
    rest[3 * 2 + 2] = 0.3; // SH index 3 (−C1·x), blue
    const color: Rgb = [f32(0.6), f32(0.5), f32(0.05)];
    const s: TestSurfel = {
      position: [0, 0, 0],
      scale: [1, 1],
      normal: [1, 0, 1],
      opacity: 0.9,
      color,
      shRest: rest.map(f32),
    };
    const scene = makeSurfelScene([s], { shDegree: 3 });
    const baseAtCentre = (cam: PinholeCamera): number[] => {
      const r = renderReferenceCpu(scene, cam, NO_LIGHT);
      const a = r.alpha[px(CX, CY)];
      return rgbAt(r.base, CX, CY).map((v) => v / a);
    };
    // From +Z: dir = (0, 0, −1).
    expectVec(baseAtCentre(CAMERA), [color[0] - SH_C1 * f32(0.2), color[1] - 2 * SH_C3[3] * f32(0.1), color[2]]);
    // From +X: dir = (−1, 0, 0); blue gains +C1·0.3; from −X it would lose it and clamp at 0.
    expectVec(baseAtCentre({ ...CAMERA, eye: [5, 0, 0] }), [color[0], color[1], color[2] + SH_C1 * f32(0.3)]);
    const fromMinusX = renderReferenceCpu(
      makeSurfelScene([{ ...s, normal: [-1, 0, 0] }], { shDegree: 3 }),
      { ...CAMERA, eye: [-5, 0, 0] },
      NO_LIGHT,
    );
    expect(color[2] - SH_C1 * f32(0.3)).toBeLessThan(0);
    expect(rgbAt(fromMinusX.base, CX, CY)[2]).toBe(0);
    // shDegree 0 option ignores the higher bands.
    const dc = renderReferenceCpu(scene, CAMERA, NO_LIGHT, { shDegree: 0 });
    expectVec(
      rgbAt(dc.base, CX, CY).map((v) => v / dc.alpha[px(CX, CY)]),
      color,
    );
  });

  it('projects like the camera module (gl view/projection) and bounds the 3σ ellipse like a sampled outline', () => {
    // Off-axis camera, tilted anisotropic surfel: compute_aabb must give the bounding box of the projected
    // 3σ ellipse; here the outline is sampled and projected through gl-matrix in float64, independently.
    const cam: PinholeCamera = {
      eye: [1.5, 2, 6],
      target: [0.2, -0.1, 0],
      up: [0.1, 1, 0],
      fovyDeg: 45,
      width: 48,
      height: 36,
    };
    const p: Vec3 = [0.7, -0.4, 0.3];
    const scene = makeSurfelScene([
      { position: p, scale: [0.5, 0.2], normal: [0.5, 0.3, 0.8], opacity: 0.9, color: [1, 1, 1] },
    ]);
    const counts = { culledNear: 0, culledEdgeOn: 0, culledFootprint: 0 };
    const [s] = setupSurfels(scene, colmapCamera(cam), { near: 0.2, shDegree: 0, footprint: 'aabb' }, counts);
    const view = mat4.lookAt(new Float64Array(16), cam.eye as vec3, cam.target as vec3, cam.up as vec3);
    const proj = mat4.perspectiveZO(
      new Float64Array(16),
      (cam.fovyDeg * Math.PI) / 180,
      cam.width / cam.height,
      0.01,
      100,
    );
    const vp = mat4.multiply(new Float64Array(16), proj, view);
    const toPixel = (q: Vec3): [number, number] => {
      const c = vec3.transformMat4(new Float64Array(3), q as vec3, vp); // NDC (perspective divide included)
      return [((c[0] + 1) / 2) * cam.width, ((1 - c[1]) / 2) * cam.height];
    };
    // Local axes by rotating x̂, ŷ with the stored quaternion (v' = v + 2w(q×v) + 2q×(q×v)).
    const [w, qx, qy, qz] = scene.rotations;
    const rotate = (v: Vec3): [number, number, number] => {
      const q: Vec3 = [qx, qy, qz];
      const cross = (a: Vec3, b: Vec3): [number, number, number] => [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
      ];
      const t = cross(q, v);
      const u = cross(q, t);
      return [v[0] + 2 * w * t[0] + 2 * u[0], v[1] + 2 * w * t[1] + 2 * u[1], v[2] + 2 * w * t[2] + 2 * u[2]];
    };
    const ax = rotate([1, 0, 0]);
    const ay = rotate([0, 1, 0]);
    const [s0, s1] = scene.scales;
    let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
    for (let k = 0; k < 20000; k++) {
      const t = (2 * Math.PI * k) / 20000;
      const a = 3 * Math.cos(t) * s0;
      const b = 3 * Math.sin(t) * s1;
      const [u, v] = toPixel([
        p[0] + a * ax[0] + b * ay[0],
        p[1] + a * ax[1] + b * ay[1],
        p[2] + a * ax[2] + b * ay[2],
      ]);
      [x0, x1, y0, y1] = [Math.min(x0, u), Math.max(x1, u), Math.min(y0, v), Math.max(y1, v)];
    }
    expect(s.px).toBeCloseTo((x0 + x1) / 2, 4);
    expect(s.py).toBeCloseTo((y0 + y1) / 2, 4);
    expect(s.ex).toBeCloseTo((x1 - x0) / 2, 4);
    expect(s.ey).toBeCloseTo((y1 - y0) / 2, 4);
    // The AABB centre is not the projected centre under perspective (rho2d uses the former, as the reference).
    const [cu, cv] = toPixel(p);
    expect(Math.hypot(s.px - cu, s.py - cv)).toBeGreaterThan(0.01);
    // View depth = −z of the gl camera.
    const pv = vec3.transformMat4(new Float64Array(3), p as vec3, view);
    expect(s.depth).toBeCloseTo(-pv[2], 6);
  });

  it('shadingRayOffset 0 reproduces sample_camera_rays (integer pixel, cx = W/2)', () => {
    const s: TestSurfel = {
      position: [0, 0, 0],
      scale: [2, 2],
      opacity: 0.9,
      color: COLOR0,
      reflectance: 0.5,
      roughness: 0.5,
      albedo: [1, 1, 1],
    };
    const centre = render(
      [s],
      lighting(
        () => [1, 1, 1],
        () => [1, 0],
      ),
    );
    const shifted = render(
      [s],
      lighting(
        () => [1, 1, 1],
        () => [1, 0],
      ),
      { shadingRayOffset: 0 },
    );
    expect(centre.nDotV[px(CX, CY)]).toBeCloseTo(1, 14);
    // Ray through continuous (20, 16) instead of (20.5, 16.5): half a pixel left and up.
    expect(shifted.nDotV[px(CX, CY)]).toBeCloseTo(1 / Math.sqrt(1 + 0.5 / (F * F)), 14);
    expect(shifted.alpha).toEqual(centre.alpha); // rasterisation is unaffected
  });

  it('refuses 3D Gaussian scenes', () => {
    const cloud: SplatCloud = {
      ...makeSurfelScene([{ position: [0, 0, 0], scale: [1, 1], opacity: 0.5, color: [1, 1, 1] }]),
      kind: '3dgs',
    };
    expect(() => renderReferenceCpu(cloud, CAMERA, NO_LIGHT)).toThrow('not supported by the CPU reference');
  });
});

describe('deferred shading (render_surfel §2.3)', () => {
  const material = { reflectance: f32(0.3), roughness: f32(0.4), albedo: [f32(0.2), f32(0.5), f32(0.8)] as Rgb };
  const COLOR: Rgb = [f32(0.7), f32(0.4), f32(0.2)];
  const BG: Rgb = [0.1, 0.2, 0.3];
  const tilted = normalize([Math.sin(0.45), 0, Math.cos(0.45)]);
  const surfel: TestSurfel = {
    position: [0, 0, 0],
    scale: [f32(0.8), f32(0.6)],
    normal: tilted,
    opacity: f32(0.95),
    color: COLOR,
    ...material,
  };

  it('black environment: shaded = (1 − refl_p)·base_p + bg·(1 − alpha) exactly (pitfall 2)', () => {
    const r = render(
      [surfel],
      lighting(
        () => BLACK,
        () => [0.7, 0.2],
        BG,
      ),
    );
    let covered = 0;
    for (let i = 0; i < W * H; i++) {
      const a = r.alpha[i];
      if (a > 0) covered++;
      expect(r.reflectance[i]).toBeCloseTo(a * material.reflectance, 14);
      for (let c = 0; c < 3; c++) {
        const want = (1 - a * material.reflectance) * a * COLOR[c] + BG[c] * (1 - a);
        expect(r.shaded[3 * i + c]).toBeCloseTo(want, 14);
        expect(r.specular[3 * i + c]).toBe(0);
      }
    }
    expect(covered).toBeGreaterThan(50);
  });

  it('constant environment c: shaded = (1 − refl_p)·base_p + alpha·c·spec_w with the LUT', () => {
    const env: Rgb = [0.6, 0.3, 0.9];
    const lutA = (nov: number, r: number): number => nov * (1 - 0.5 * r);
    const lutB = (nov: number, r: number): number => 0.1 + 0.2 * r * (1 - nov);
    const scene = makeSurfelScene([surfel]);
    const n = storedNormal(scene, 0); // = tilted up to float32 rounding; faces the camera (+z)
    expect(dot(n, tilted)).toBeGreaterThan(1 - 1e-6);
    const r = renderReferenceCpu(
      scene,
      CAMERA,
      lighting(
        () => env,
        (nov, ro) => [lutA(nov, ro), lutB(nov, ro)],
        BG,
      ),
    );
    let covered = 0;
    for (let row = 0; row < H; row++) {
      for (let col = 0; col < W; col++) {
        const i = px(col, row);
        const a = r.alpha[i];
        if (a === 0) continue;
        covered++;
        // One splat: normal_map = w·n / alpha = n; NdotV against the hand-made pixel ray.
        expectVec(rgbAt(r.normal, col, row), n);
        const nov = dot(neg(rayDir(col, row)), n);
        expect(r.nDotV[i]).toBeCloseTo(nov, 12);
        const reflP = a * material.reflectance;
        const roughP = a * material.roughness;
        const A = lutA(Math.min(1, Math.max(0, nov)), roughP);
        const B = lutB(Math.min(1, Math.max(0, nov)), roughP);
        for (let c = 0; c < 3; c++) {
          const specW = (0.04 * (1 - reflP) + a * material.albedo[c] * reflP) * A + B;
          const want = (1 - reflP) * a * COLOR[c] + a * env[c] * specW + BG[c] * (1 - a);
          expect(want).toBeLessThan(1);
          expect(r.shaded[3 * i + c]).toBeCloseTo(want, 12);
        }
      }
    }
    expect(covered).toBeGreaterThan(50);
  });

  // Direction-dependent light and LUT, so the F0 checks cannot pass by accident.
  const dirLight: CpuLighting['light'] = (d) => [0.5 + 0.4 * d[0], 0.5 + 0.4 * d[1], 0.5 + 0.4 * d[2]];
  const lutA = (nov: number, r: number): number => 0.6 + 0.3 * nov - 0.2 * r;
  const lutB = (_nov: number, r: number): number => 0.05 + 0.1 * r;
  const dirLighting = lighting(dirLight, (nov, r) => [lutA(nov, r), lutB(nov, r)]);
  /** Two stacked opaque surfels (alphas 0.99 then 0.95 at the centre): alpha_p = 1 − 0.01·0.05. */
  const stack = (albedo: number, reflectance: number, shift: Partial<TestSurfel> = {}): TestSurfel[] =>
    [0, -0.01].map((z, k) => ({
      position: [0, 0, z] as Vec3,
      scale: [f32(0.8), f32(0.8)] as const,
      normal: tilted,
      opacity: k === 0 ? 0.999 : f32(0.95),
      color: COLOR,
      reflectance,
      roughness: f32(0.3),
      albedo: [albedo, albedo, albedo] as Rgb,
      ...shift,
    }));

  it('F0 uses the learned albedo: albedo 0 → light·B, albedo 1 → light·(A + B) at refl 1 (pitfall 3)', () => {
    for (const albedo of [0, 1]) {
      const r = render(stack(albedo, 1), dirLighting);
      const i = px(CX, CY);
      const a = r.alpha[i];
      expect(a).toBeCloseTo(1 - (1 - 0.99) * (1 - f32(0.95)), 14);
      const light = rgbAt(r.envAtR, CX, CY);
      expectVec(light, dirLight(rgbAt(r.reflDir, CX, CY), 0));
      const A = lutA(Math.min(1, r.nDotV[i]), a * f32(0.3));
      const B = lutB(Math.min(1, r.nDotV[i]), a * f32(0.3));
      for (let c = 0; c < 3; c++) {
        // Exact, premultiplied: refl_p = albedo_p/albedo = alpha.
        const exact = light[c] * a * ((0.04 * (1 - a) + albedo * a * a) * A + B);
        expect(r.specular[3 * i + c]).toBeCloseTo(exact, 12);
        // Interior limit (alpha → 1).
        expect(r.specular[3 * i + c]).toBeCloseTo(light[c] * (albedo * A + B), 2);
      }
    }
    // Albedo changes the specular, the SH colour does not.
    const r0 = render(stack(0, 1), dirLighting);
    const r1 = render(stack(1, 1), dirLighting);
    expect(rgbAt(r1.specular, CX, CY)[0] - rgbAt(r0.specular, CX, CY)[0]).toBeGreaterThan(0.3);
  });

  it('changing the SH colour leaves the specular unchanged and moves shaded by (1 − refl_p)·Δbase_p', () => {
    const a = render(stack(0.6, f32(0.5)), dirLighting);
    const b = render(stack(0.6, f32(0.5), { color: [f32(0.1), f32(0.9), f32(0.3)] }), dirLighting);
    expect(b.specular).toEqual(a.specular);
    expect(b.envAtR).toEqual(a.envAtR);
    const i = px(CX, CY);
    const reflP = a.reflectance[i];
    for (let c = 0; c < 3; c++) {
      expect(Math.abs(b.base[3 * i + c] - a.base[3 * i + c])).toBeGreaterThan(0.05);
      expect(b.shaded[3 * i + c] - a.shaded[3 * i + c]).toBeCloseTo(
        (1 - reflP) * (b.base[3 * i + c] - a.base[3 * i + c]),
        12,
      );
    }
  });

  it('uses premultiplied materials: alpha 0.5 with refl 1 gives refl_p = 0.5 (pitfall 9)', () => {
    const s: TestSurfel = {
      position: [0, 0, 0],
      scale: [1, 1],
      opacity: 0.5,
      color: COLOR,
      reflectance: 1,
      roughness: f32(0.6),
      albedo: [f32(0.8), f32(0.8), f32(0.8)],
    };
    // The light reports the roughness it was given; the LUT is closed-form in (nov, rough).
    const light: CpuLighting['light'] = (_d, rough) => [rough, 0.5, 1 - rough];
    const lA = (nov: number, r: number): number => 0.5 + 0.4 * nov - 0.3 * r;
    const lB = (_nov: number, r: number): number => 0.02 + 0.1 * r;
    const BGW: Rgb = [1, 1, 1];
    const r = render(
      [s],
      lighting(light, (nov, ro) => [lA(nov, ro), lB(nov, ro)], BGW),
    );
    const i = px(CX, CY);
    expect(r.alpha[i]).toBe(0.5);
    expect(r.reflectance[i]).toBe(0.5);
    expect(r.roughness[i]).toBeCloseTo(0.5 * f32(0.6), 14);
    expectVec(
      rgbAt(r.albedo, CX, CY),
      [0, 1, 2].map(() => 0.5 * f32(0.8)),
    );
    expect(r.nDotV[i]).toBeCloseTo(1, 14); // the centre pixel's ray is the optical axis
    const roughP = 0.5 * f32(0.6);
    expectVec(rgbAt(r.envAtR, CX, CY), [roughP, 0.5, 1 - roughP]); // light() got rough_p, not rough
    const A = lA(1, roughP);
    const B = lB(1, roughP);
    const envAt = [roughP, 0.5, 1 - roughP];
    const want = [0, 1, 2].map(
      (c) => (1 - 0.5) * 0.5 * COLOR[c] + envAt[c] * 0.5 * ((0.04 * 0.5 + 0.5 * f32(0.8) * 0.5) * A + B) + BGW[c] * 0.5,
    );
    expectVec(rgbAt(r.shaded, CX, CY), want);
    // "Normalise, shade, ×alpha" would give something else: no diffuse at refl 1, and F0 = albedo.
    const diffuse = [0, 1, 2].map((c) => r.shaded[3 * i + c] - r.specular[3 * i + c] - BGW[c] * 0.5);
    expectVec(
      diffuse,
      [0, 1, 2].map((c) => 0.25 * COLOR[c]),
    );
    const rough = f32(0.6);
    const normalisedSpecular = [rough, 0.5, 1 - rough].map((l) => 0.5 * l * (f32(0.8) * lA(1, rough) + lB(1, rough)));
    expect(Math.abs(r.specular[3 * i + 1] - normalisedSpecular[1])).toBeGreaterThan(0.05);
  });

  it('roughness-0 mirror: R is the reflection of the view ray about the surfel normal, whichever way the normal points', () => {
    const n = normalize([0.3, -0.2, 1]);
    const mirror: TestSurfel = {
      position: [0, 0, 0],
      scale: [3, 3],
      normal: n,
      opacity: 0.9,
      color: COLOR,
      reflectance: 1,
      roughness: 0,
      albedo: [1, 1, 1],
    };
    const seen: number[] = [];
    const light: CpuLighting['light'] = (d, rough) => {
      seen.push(rough);
      return [0.5 + 0.5 * d[0], 0.5 + 0.5 * d[1], 0.5 + 0.5 * d[2]];
    };
    const flipped: TestSurfel = { ...mirror, normal: neg(n) };
    for (const s of [mirror, flipped]) {
      seen.length = 0;
      const scene = makeSurfelScene([s]);
      const stored = storedNormal(scene, 0);
      const facing = stored[2] > 0 ? stored : neg(stored); // the camera is on +z
      expect(dot(facing, n)).toBeGreaterThan(1 - 1e-6);
      const r = renderReferenceCpu(
        scene,
        CAMERA,
        lighting(light, () => [1, 0]),
      );
      expect(seen.every((v) => v === 0)).toBe(true);
      for (const [col, row] of [
        [CX, CY],
        [5, 25],
        [35, 3],
      ]) {
        expect(r.alpha[px(col, row)]).toBeGreaterThan(0.1);
        const d = rayDir(col, row);
        // Mirror reflection d − 2(d·n)n, normalised (the stored normal is unit only to float32 precision).
        const dn = dot(d, facing);
        const want = normalize([d[0] - 2 * dn * facing[0], d[1] - 2 * dn * facing[1], d[2] - 2 * dn * facing[2]]);
        expectVec(rgbAt(r.normal, col, row), facing); // flipped to face the camera
        expectVec(rgbAt(r.reflDir, col, row), want);
        expectVec(
          rgbAt(r.envAtR, col, row),
          want.map((v) => 0.5 + 0.5 * v),
        );
      }
    }
  });
});

describe('front-to-back blending', () => {
  const flat = (z: number, opacity: number, color: Rgb): TestSurfel => ({
    position: [0, 0, z],
    scale: [2, 2],
    opacity,
    color,
  });
  const RED: Rgb = [1, 0, 0];
  const BLUE: Rgb = [0, 0, 1];

  it('sorts by view depth (not file order) and attenuates the back surfel by the front one', () => {
    const i = px(CX, CY);
    // Back splat listed first.
    const r = render([flat(0, 0.5, BLUE), flat(1, f32(0.6), RED)], NO_LIGHT);
    const a1 = f32(0.6);
    expectVec(rgbAt(r.base, CX, CY), [a1, 0, (1 - a1) * 0.5]);
    expect(r.alpha[i]).toBeCloseTo(1 - (1 - a1) * 0.5, 14);
    expect(r.depth[i]).toBeCloseTo((a1 * (DIST - 1) + (1 - a1) * 0.5 * DIST) / r.alpha[i], 12);
    // Swap the depths: same alpha, different colour.
    const s = render([flat(1, 0.5, BLUE), flat(0, f32(0.6), RED)], NO_LIGHT);
    expectVec(rgbAt(s.base, CX, CY), [0.5 * a1, 0, 0.5]);
    expect(s.alpha[i]).toBeCloseTo(r.alpha[i], 14);
    // No material ('2dgs'): shaded = C + bg·(1 − alpha).
    const bg: Rgb = [0.2, 0.4, 0.6];
    const g = render(
      [flat(0, 0.5, BLUE), flat(1, f32(0.6), RED)],
      lighting(
        () => [9, 9, 9],
        () => [9, 9],
        bg,
      ),
      {},
      '2dgs',
    );
    expectVec(
      rgbAt(g.shaded, CX, CY),
      [0, 1, 2].map((c) => g.base[3 * i + c] + bg[c] * (1 - g.alpha[i])),
    );
  });

  it('stops at T·(1 − alpha) < 1e-4 without adding that splat or any later one (earlyOut), and blends all without it', () => {
    const c = [
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
      [0.5, 0.5, 0.5],
    ] as Rgb[];
    const ops = [0.999, f32(0.98), f32(0.6), f32(0.3)];
    const alphas = [0.99, ops[1], ops[2], ops[3]];
    const surfels = [1, 0.5, 0, -0.5].map((z, k) => flat(z, ops[k], c[k]));
    const i = px(CX, CY);
    // T after two: 0.01·0.02 = 2e-4; the third would leave 8e-5 < 1e-4 → stop. Skipping it instead would add the
    // fourth (2e-4·0.7 = 1.4e-4 ≥ 1e-4).
    const weights = (n: number): number[] => {
      let T = 1;
      return alphas.slice(0, n).map((a) => {
        const w = a * T;
        T *= 1 - a;
        return w;
      });
    };
    const sum = (w: number[]): number[] => [0, 1, 2].map((ch) => w.reduce((acc, wk, k) => acc + wk * c[k][ch], 0));
    const on = render(surfels, NO_LIGHT);
    expectVec(rgbAt(on.base, CX, CY), sum(weights(2)));
    expect(on.alpha[i]).toBeCloseTo(1 - (1 - 0.99) * (1 - alphas[1]), 14);
    expect(on.stats.earlyOutPixels).toBeGreaterThan(0);
    const off = render(surfels, NO_LIGHT, { earlyOut: false });
    expectVec(rgbAt(off.base, CX, CY), sum(weights(4)));
    expect(off.alpha[i]).toBeCloseTo(1 - alphas.reduce((T, a) => T * (1 - a), 1), 14);
    expect(off.stats.earlyOutPixels).toBe(0);
  });
});

describe('generated scenes', () => {
  const repo = resolve(import.meta.dirname, '../..');
  const constantLight = lighting(
    () => [0.6, 0.6, 0.6],
    (nov, r) => [Math.max(0, 1 - 0.5 * r - 0.3 * (1 - nov)), 0.05 * r],
    [1, 1, 1],
  );

  it.each(SCENES.map((s) => s.file))('%s loads and renders at 32×32 without NaN/Inf', (file) => {
    // public/scenes/*.ply are git-ignored build outputs (npm run scenes); use the file when present, else the
    // same bytes from the generator in memory.
    const onDisk = resolve(repo, 'public/scenes', file);
    const entry = SCENES.find((s) => s.file === file)!;
    const bytes = existsSync(onDisk) ? new Uint8Array(readFileSync(onDisk)) : encodePly(entry.build());
    const { cloud } = parsePly(bytes);
    expect(cloud.kind).toBe('ref-gaussian');
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < cloud.count; i++) {
      for (let a = 0; a < 3; a++) {
        lo[a] = Math.min(lo[a], cloud.positions[3 * i + a]);
        hi[a] = Math.max(hi[a], cloud.positions[3 * i + a]);
      }
    }
    const center = [0, 1, 2].map((a) => (lo[a] + hi[a]) / 2);
    const radius = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2;
    const fovy = 50;
    const dist = (1.05 * radius) / Math.sin((fovy * Math.PI) / 360);
    const dir = normalize([0.3, 0.4, 1]);
    const camera: PinholeCamera = {
      eye: [center[0] + dist * dir[0], center[1] + dist * dir[1], center[2] + dist * dir[2]],
      target: [center[0], center[1], center[2]],
      up: [0, 1, 0],
      fovyDeg: fovy,
      width: 32,
      height: 32,
    };
    const r = renderReferenceCpu(cloud, camera, constantLight);
    const arrays = [
      r.shaded,
      r.base,
      r.normal,
      r.roughness,
      r.reflectance,
      r.albedo,
      r.envAtR,
      r.specular,
      r.alpha,
      r.depth,
      r.depthSum,
      r.reflDir,
      r.nDotV,
    ];
    const bad = arrays.reduce((n, a) => n + a.filter((v) => !Number.isFinite(v)).length, 0);
    expect(bad).toBe(0);
    expect(Math.max(...r.alpha)).toBeGreaterThan(0.5);
    expect(r.shaded.every((v) => v >= 0 && v <= 1)).toBe(true);
    expect(r.stats.blended).toBeGreaterThan(100);
  });
});
