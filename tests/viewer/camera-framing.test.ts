// The default framing fits the scene's bounds in both axes of the view: portrait embeds (phone product pages) must
// not clip the object, and landscape ones keep the framing they had (a fit of the vertical field of view).
import { describe, expect, it } from 'vitest';
import {
  clampFieldOfView,
  framingDistance,
  framingOf,
  orbitCamera,
  parseFieldOfViewOrAuto,
  parseRotationPerSecond,
  resolveOrbit,
  parseOrbit,
} from '../../src/viewer/camera-orbit.ts';
import { expectCode } from '../helpers/expect-code.ts';
import { describeView } from '../../src/viewer/view-name.ts';
import { checkOptions, parseOption } from '../../src/viewer/options.ts';

type V = readonly [number, number, number];
const sub = (a: V, b: V): V => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: V, b: V) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: V, b: V): V => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a: V): V => {
  const l = Math.hypot(...a);
  return [a[0] / l, a[1] / l, a[2] / l];
};

/** The largest |NDC x| and |NDC y| of the bounds' corners, seen by a pinhole camera (derived here on its own). */
function extent(bounds: { min: V; max: V }, orbitText: string, width: number, height: number): [number, number] {
  const framing = framingOf(bounds);
  const aspect = width / height;
  const orbit = resolveOrbit(parseOrbit(orbitText), { theta: 0, phi: 0, radius: 1 }, framing, 30, aspect);
  const cam = orbitCamera(orbit, framing.center, 'y', 30, width, height);
  const forward = norm(sub(cam.target, cam.eye));
  const right = norm(cross(forward, cam.up));
  const up = cross(right, forward);
  const t = Math.tan((cam.fovyDeg * Math.PI) / 360);
  let x = 0,
    y = 0;
  for (let i = 0; i < 8; i++) {
    const p: V = [0, 1, 2].map((a) => ((i >> a) & 1 ? bounds.max[a] : bounds.min[a])) as unknown as V;
    const d = sub(p, cam.eye);
    const z = dot(d, forward);
    x = Math.max(x, Math.abs(dot(d, right) / (z * t * aspect)));
    y = Math.max(y, Math.abs(dot(d, up) / (z * t)));
  }
  return [x, y];
}

const box = { min: [-0.3, -1, -0.3] as V, max: [0.3, 1, 0.3] as V };
const wide = { min: [-1, -0.2, -0.4] as V, max: [1, 0.2, 0.4] as V };

describe('framing in both axes', () => {
  it('a portrait view keeps the whole object inside its width and height', () => {
    for (const bounds of [box, wide]) {
      for (const [w, h] of [
        [390, 844],
        [300, 600],
        [150, 600],
      ]) {
        const [x, y] = extent(bounds, '0deg 75deg 100%', w, h);
        expect(x).toBeLessThanOrEqual(1 + 1e-9);
        expect(y).toBeLessThanOrEqual(1 + 1e-9);
      }
    }
    // The vertical-only fit (what a square view gets) clips the wide object in a 1:4 portrait view.
    const framing = framingOf(wide);
    expect(framingDistance(framing.sphereRadius, 30, 0.25)).toBeGreaterThan(
      3 * framingDistance(framing.sphereRadius, 30),
    );
  });

  it('at 100 % the bounding sphere just touches the narrower side of the view', () => {
    const r = 1.5;
    for (const aspect of [0.4, 0.75, 1, 1.78]) {
      const d = framingDistance(r, 30, aspect);
      const vertical = (15 * Math.PI) / 180;
      const horizontal = Math.atan(Math.tan(vertical) * aspect);
      expect(Math.asin(r / d)).toBeCloseTo(Math.min(vertical, horizontal), 12);
    }
  });

  it('landscape and square views keep the vertical fit (the existing framing)', () => {
    for (const aspect of [1, 4 / 3, 16 / 9, 3]) {
      expect(framingDistance(2, 30, aspect)).toBeCloseTo(2 / Math.sin((15 * Math.PI) / 180), 12);
    }
  });
});

describe('camera option parsers', () => {
  it('min-/max-field-of-view take angles or auto, and clamp the field of view', () => {
    expect(parseFieldOfViewOrAuto('25deg', 'min-field-of-view')).toBeCloseTo(25, 12);
    expect(parseFieldOfViewOrAuto('0.5rad', 'max-field-of-view')).toBeCloseTo((0.5 * 180) / Math.PI, 12);
    expect(parseFieldOfViewOrAuto('auto', 'max-field-of-view')).toBeNull();
    expectCode(() => parseFieldOfViewOrAuto('200deg', 'max-field-of-view'), 'bad-attribute');
    expectCode(() => parseFieldOfViewOrAuto('wide', 'min-field-of-view'), 'bad-attribute');
    // Default min 25°: a narrower field of view is widened to it; auto max is the field of view itself.
    expect(clampFieldOfView(10, null, null)).toBe(25);
    expect(clampFieldOfView(45, null, null)).toBe(45);
    expect(clampFieldOfView(45, 20, 40)).toBe(40);
    expect(clampFieldOfView(30, 35, 32)).toBe(35);
  });

  it("rotation-per-second: angles per second, % of model-viewer's π/32 rad, auto", () => {
    expect(parseRotationPerSecond('auto')).toBeCloseTo(Math.PI / 32, 15);
    expect(parseRotationPerSecond('30deg')).toBeCloseTo(Math.PI / 6, 12);
    expect(parseRotationPerSecond('0.5rad')).toBe(0.5);
    expect(parseRotationPerSecond('-100%')).toBeCloseTo(-Math.PI / 32, 15);
    expectCode(() => parseRotationPerSecond('fast'), 'bad-attribute');
  });

  it('the new options parse from their attributes and are checked as values', () => {
    expect(parseOption('interpolationDecay', null)).toBe(50);
    expect(parseOption('interpolationDecay', '200')).toBe(200);
    expect(parseOption('autoRotateDelay', null)).toBe(3000);
    expect(parseOption('orbitSensitivity', '0.5')).toBe(0.5);
    expect(parseOption('disableZoom', '')).toBe(true);
    expect(parseOption('disablePan', null)).toBe(false);
    expect(parseOption('minFieldOfView', null)).toBe('25deg');
    expect(parseOption('maxFieldOfView', null)).toBe('auto');
    expect(parseOption('rotationPerSecond', null)).toBe('auto');
    expectCode(() => parseOption('interpolationDecay', '-1'), 'bad-attribute');
    expectCode(() => parseOption('orbitSensitivity', 'fast'), 'bad-attribute');
    expectCode(() => parseOption('rotationPerSecond', '3 rpm'), 'bad-attribute');
    expectCode(() => checkOptions({ disableZoom: 'yes' as unknown as boolean }), 'bad-option');
    expectCode(() => checkOptions({ maxFieldOfView: '400deg' }), 'bad-option');
    checkOptions({ interpolationDecay: 0, disablePan: true, rotationPerSecond: '10deg' });
  });
});

describe('view names for the live region', () => {
  const deg = Math.PI / 180;
  it('names the side the camera looks at, from θ and φ', () => {
    expect(describeView(0, 90 * deg)).toBe('front');
    expect(describeView(180 * deg, 90 * deg)).toBe('back');
    expect(describeView(-180 * deg, 80 * deg)).toBe('back');
    expect(describeView(90 * deg, 90 * deg)).toBe('right side');
    expect(describeView(-90 * deg, 90 * deg)).toBe('left side');
    expect(describeView(270 * deg, 90 * deg)).toBe('left side');
    expect(describeView(10 * deg, 45 * deg)).toBe('front, from above');
    expect(describeView(100 * deg, 130 * deg)).toBe('right side, from below');
    expect(describeView(0, 10 * deg)).toBe('top');
    expect(describeView(0, 170 * deg)).toBe('bottom');
  });
});
