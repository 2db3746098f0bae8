// Hotspot placement and picking without a DOM or GPU: a scene point's image position and depth, whether it faces
// the camera, whether a G-buffer pixel's depth and coverage hide it, and the surface point under a pixel.
import { describe, expect, it } from 'vitest';
import { mat4, vec4 } from 'gl-matrix';
import { expectCode } from '../helpers/expect-code.ts';
import {
  MIN_COVERAGE,
  expectedDepth,
  facesCamera,
  hotspotVisible,
  occludedAt,
  parseHotspotVector,
  projectPoint,
  surfaceAt,
  unprojectPoint,
} from '../../src/viewer/hotspot-geometry.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import type { GBufferPixel } from '../../src/render/gbuffer-probe.ts';

const camera: PinholeCamera = {
  eye: [0.3, 0.8, 4],
  target: [0, 0, 0],
  up: [0, 1, 0],
  fovyDeg: 35,
  width: 640,
  height: 360,
};

/** The image position by the clip-space route (projection · view, divide, viewport), independent of projectPoint's. */
function referencePixel(c: PinholeCamera, p: readonly number[]): { x: number; y: number; w: number } {
  const view = mat4.lookAt(
    mat4.create(),
    c.eye as [number, number, number],
    c.target as [number, number, number],
    c.up as [number, number, number],
  );
  const proj = mat4.perspectiveZO(mat4.create(), (c.fovyDeg * Math.PI) / 180, c.width / c.height, 0.1, 100);
  const clip = vec4.transformMat4(vec4.create(), [p[0], p[1], p[2], 1], mat4.multiply(mat4.create(), proj, view));
  return { x: ((clip[0] / clip[3] + 1) / 2) * c.width, y: ((1 - clip[1] / clip[3]) / 2) * c.height, w: clip[3] };
}

/** A pixel whose splats cover `alpha` at mean view depth `depth`, normal sum along `n`. */
function pixel(alpha: number, depth: number | null, n: [number, number, number] = [0, 0, alpha]): GBufferPixel {
  return { alpha, depthSum: depth === null ? null : alpha * depth, normalSum: n };
}

describe('hotspot projection', () => {
  it('lands where projection · view puts a point, with its view depth', () => {
    for (const p of [
      [0, 0, 0],
      [0.5, -0.3, 0.7],
      [-1.2, 0.4, -0.9],
    ]) {
      const got = projectPoint(camera, p as [number, number, number]);
      const want = referencePixel(camera, p);
      expect(got.x).toBeCloseTo(want.x, 3);
      expect(got.y).toBeCloseTo(want.y, 3);
      expect(got.depth).toBeCloseTo(want.w, 5); // clip w is the view depth
      expect(got.inFront).toBe(true);
    }
    // The target sits at the image centre.
    const centre = projectPoint(camera, [0, 0, 0]);
    expect([centre.x, centre.y]).toEqual([expect.closeTo(320, 6), expect.closeTo(180, 6)]);
  });

  it('marks a point behind the eye as not in front, and never visible', () => {
    const behind = projectPoint(camera, [0.6, 1.6, 8]);
    expect(behind.inFront).toBe(false);
    expect(behind.depth).toBeLessThan(0);
    expect(hotspotVisible(true, behind, false)).toBe(false);
  });

  it('unprojects a pixel at a depth back onto the point that projected there', () => {
    const p: [number, number, number] = [0.4, -0.2, 0.5];
    const q = projectPoint(camera, p);
    const back = unprojectPoint(camera, q.x, q.y, q.depth);
    for (let k = 0; k < 3; k++) expect(back[k]).toBeCloseTo(p[k], 5);
  });

  it('faces the camera when normal · (eye − point) ≥ 0, away when negative', () => {
    expect(facesCamera(camera, [0, 0, 1], [0, 0, 1])).toBe(true);
    expect(facesCamera(camera, [0, 0, -1], [0, 0, -1])).toBe(false);
    // Edge-on counts as facing (the dot product is exactly 0).
    expect(facesCamera({ ...camera, eye: [0, 0, 4] }, [0, 0, 0], [1, 0, 0])).toBe(true);
  });

  it("parses data-position / data-normal in camera-target's units, and names the attribute in a bad one", () => {
    expect(parseHotspotVector('1m 20cm -5mm', 'data-position')).toEqual([1, 0.2, -0.005]);
    expect(parseHotspotVector(' 0 1 0 ', 'data-normal')).toEqual([0, 1, 0]);
    for (const bad of ['1 2', 'auto', '1 2 x', '']) {
      const error = expectCode(() => parseHotspotVector(bad, 'data-position'), 'bad-attribute');
      expect(error.message).toContain('data-position');
    }
  });
});

describe('occlusion from the G-buffer', () => {
  const tolerance = 0.05;

  it('takes the expected depth Σw·d / α of a covered pixel; none below MIN_COVERAGE or without depth', () => {
    expect(expectedDepth(pixel(0.9, 3.2))).toBeCloseTo(3.2, 6);
    expect(expectedDepth(pixel(MIN_COVERAGE - 0.01, 3.2))).toBeNull();
    expect(expectedDepth(pixel(1, null))).toBeNull();
  });

  it('hides a point more than the tolerance behind the covering surface, not one on it or in front of it', () => {
    const surface = pixel(0.98, 3);
    expect(occludedAt(surface, 3 + 2 * tolerance, tolerance)).toBe(true);
    expect(occludedAt(surface, 3 + 0.5 * tolerance, tolerance)).toBe(false);
    expect(occludedAt(surface, 2.5, tolerance)).toBe(false);
    // Background (little coverage) hides nothing, however deep the point.
    expect(occludedAt(pixel(0.1, 3), 10, tolerance)).toBe(false);
    // A layout without depth cannot tell.
    expect(occludedAt(pixel(1, null), 10, tolerance)).toBeNull();
  });

  it('a hotspot is visible only in front, facing, and not known to be hidden', () => {
    const front = projectPoint(camera, [0, 0, 0]);
    expect(hotspotVisible(true, front, false)).toBe(true);
    expect(hotspotVisible(true, front, null)).toBe(true);
    expect(hotspotVisible(true, front, true)).toBe(false);
    expect(hotspotVisible(false, front, false)).toBe(false);
  });
});

describe('picking', () => {
  it('finds the point of a unit sphere under a pixel from its expected depth, and its normal', () => {
    const eye = camera.eye;
    // The ray through pixel (300, 170) meets the unit sphere at the origin: solve |eye + t·dir| = 1.
    const far = unprojectPoint(camera, 300, 170, 1);
    const dir = [0, 1, 2].map((k) => far[k] - eye[k]);
    const b = dir.reduce((s, d, k) => s + d * eye[k], 0),
      a = dir.reduce((s, d) => s + d * d, 0),
      c = eye.reduce((s, e) => s + e * e, 0) - 1;
    const t = (-b - Math.sqrt(b * b - a * c)) / a;
    const hit = dir.map((d, k) => eye[k] + t * d) as [number, number, number];
    const depth = projectPoint(camera, hit).depth;
    // A G-buffer normal sum: 0.9 coverage along the unnormalised sphere normal.
    const found = surfaceAt(camera, 300, 170, pixel(0.9, depth, [0.9 * hit[0], 0.9 * hit[1], 0.9 * hit[2]]));
    expect(found).not.toBeNull();
    for (let k = 0; k < 3; k++) {
      expect(found!.position[k]).toBeCloseTo(hit[k], 5);
      expect(found!.normal[k]).toBeCloseTo(hit[k], 5);
    }
    expect(Math.hypot(...found!.position)).toBeCloseTo(1, 5);
  });

  it('finds nothing where no splat covers the pixel', () => {
    expect(surfaceAt(camera, 10, 10, pixel(0, 0, [0, 0, 0]))).toBeNull();
    expect(surfaceAt(camera, 10, 10, pixel(0.3, 4))).toBeNull();
  });
});
