// The element's camera attributes in <model-viewer>'s spelling, and the orbit → pinhole camera mapping per up axis.
import { describe, expect, it } from 'vitest';
import { expectCode } from '../helpers/expect-code.ts';
import {
  clampOrbit,
  defaultLimits,
  framingDistance,
  framingOf,
  orbitCamera,
  parseFieldOfView,
  parseOrbit,
  parseTarget,
  resolveOrbit,
} from '../../src/viewer/camera-orbit.ts';

const framing = framingOf({ min: [-1, -1, -1], max: [1, 1, 1] });
const deg = Math.PI / 180;

describe('camera attributes', () => {
  it('parses camera-orbit terms with units, percentages of the framing distance and auto', () => {
    const o = resolveOrbit(parseOrbit('30deg 1.2rad 105%'), { theta: 0, phi: 0, radius: 7 }, framing, 30);
    expect(o.theta).toBeCloseTo(30 * deg, 12);
    expect(o.phi).toBeCloseTo(1.2, 12);
    expect(o.radius).toBeCloseTo(1.05 * framingDistance(Math.sqrt(3), 30), 12);
    const auto = resolveOrbit(parseOrbit('auto 60deg auto'), { theta: 0.5, phi: 0, radius: 7 }, framing, 30);
    expect([auto.theta, auto.radius]).toEqual([0.5, 7]);
    expect(resolveOrbit(parseOrbit('0 90 2m'), { theta: 0, phi: 0, radius: 1 }, framing, 30).radius).toBe(2);
    expect(
      resolveOrbit(parseOrbit('0deg 90deg 250cm'), { theta: 0, phi: 0, radius: 1 }, framing, 30).radius,
    ).toBeCloseTo(2.5, 12);
  });

  it('refuses malformed values with bad-attribute', () => {
    for (const bad of [
      '',
      '0deg 90deg',
      '0deg 90deg 1m 2m',
      'left 90deg 1m',
      '0deg 90% 1m',
      '0deg 90deg 1parsec',
      'NaNdeg 0 0',
    ]) {
      expectCode(() => parseOrbit(bad), 'bad-attribute');
    }
    expectCode(() => parseTarget('1 2'), 'bad-attribute');
    expectCode(() => parseTarget('1m 2m auto'), 'bad-attribute');
    expectCode(() => parseFieldOfView('500deg'), 'bad-attribute');
    expectCode(() => parseFieldOfView('wide'), 'bad-attribute');
    expect(parseTarget('10cm 0 -2mm')).toEqual([0.1, 0, -0.002]);
    expect(parseFieldOfView('auto')).toBe(30);
    expect(parseFieldOfView('0.5rad')).toBeCloseTo(28.6479, 3);
  });

  it('keeps the orbit inside its limits and off the poles', () => {
    const limits = defaultLimits(framing, 30);
    const o = clampOrbit({ theta: 9, phi: -1, radius: 1e9 }, limits);
    expect(o.theta).toBe(9);
    expect(o.phi).toBeGreaterThan(0);
    expect(o.radius).toBe(limits.max.radius);
    const narrow = { min: { theta: -0.5, phi: 1, radius: 2 }, max: { theta: 0.5, phi: 2, radius: 3 } };
    expect(clampOrbit({ theta: 1, phi: 3, radius: 1 }, narrow)).toEqual({ theta: 0.5, phi: 2, radius: 2 });
  });
});

describe('orbitCamera', () => {
  it('θ = 0, φ = 90° looks from the front of each up axis; θ turns counter-clockwise seen from above', () => {
    const front = (up: 'y' | '-y' | 'z', theta = 0) =>
      orbitCamera({ theta, phi: 90 * deg, radius: 2 }, [0, 0, 0], up, 30, 4, 4).eye.map(
        (v) => Math.round(v * 1e9) / 1e9 + 0,
      );
    expect(front('y')).toEqual([0, 0, 2]);
    expect(front('z')).toEqual([0, -2, 0]);
    expect(front('-y')).toEqual([0, 0, -2]);
    // Y-up, θ = 90°: the camera moves to +X (counter-clockwise seen from +Y, like the environment's yaw).
    expect(front('y', 90 * deg)).toEqual([2, 0, 0]);
    // Z-up, θ = 90°: from −Y to +X, counter-clockwise seen from +Z.
    expect(front('z', 90 * deg)).toEqual([2, 0, 0]);
    // φ = 0 looks down the up axis (kept a hair off it by clampOrbit in the element).
    const top = orbitCamera({ theta: 0, phi: 1e-3, radius: 2 }, [0, 0, 0], 'z', 30, 4, 4);
    expect(top.eye[2]).toBeCloseTo(2, 5);
    expect(top.up).toEqual([0, 0, 1]);
  });
});
