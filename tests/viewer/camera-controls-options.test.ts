// The camera options model-viewer has beside orbit-sensitivity, and its default orbit limits: zoom-sensitivity and
// pan-sensitivity are factors from 0 (default 1), and the default polar range is 22.5°–157.5°, so the camera never
// reaches the poles where a turn spins the picture.
import { describe, expect, it } from 'vitest';
import { checkOptions, DEFAULT_OPTIONS, parseOption } from '../../src/viewer/options.ts';
import { clampOrbit, defaultLimits, framingOf } from '../../src/viewer/camera-orbit.ts';
import { expectCode } from '../helpers/expect-code.ts';

describe('zoom-sensitivity and pan-sensitivity', () => {
  it('default to 1 and take factors from 0 to 100; anything else is bad-attribute (or bad-option from code)', () => {
    expect(DEFAULT_OPTIONS.zoomSensitivity).toBe(1);
    expect(DEFAULT_OPTIONS.panSensitivity).toBe(1);
    expect(parseOption('zoomSensitivity', '2.5')).toBe(2.5);
    expect(parseOption('panSensitivity', '0')).toBe(0);
    expect(parseOption('panSensitivity', null)).toBe(1);
    expectCode(() => parseOption('zoomSensitivity', 'fast'), 'bad-attribute');
    expectCode(() => parseOption('panSensitivity', '-1'), 'bad-attribute');
    expectCode(() => checkOptions({ zoomSensitivity: Number.NaN }), 'bad-option');
    expect(() => checkOptions({ zoomSensitivity: 3, panSensitivity: 0.5 })).not.toThrow();
  });
});

describe('default orbit limits', () => {
  const framing = framingOf({ min: [-1, -1, -1], max: [1, 1, 1] });

  it("keep the polar angle in model-viewer's 22.5°–157.5°, any azimuth", () => {
    const limits = defaultLimits(framing, 30);
    expect((limits.min.phi * 180) / Math.PI).toBeCloseTo(22.5, 12);
    expect((limits.max.phi * 180) / Math.PI).toBeCloseTo(157.5, 12);
    expect(limits.min.theta).toBe(-Infinity);
    expect(limits.max.theta).toBe(Infinity);
    const top = clampOrbit({ theta: 0, phi: 0.01, radius: 5 }, limits);
    const bottom = clampOrbit({ theta: 0, phi: Math.PI - 0.01, radius: 5 }, limits);
    expect(top.phi).toBeCloseTo(Math.PI / 8, 12);
    expect(bottom.phi).toBeCloseTo(Math.PI - Math.PI / 8, 12);
    // Inside the range an orbit is untouched.
    expect(clampOrbit({ theta: 2, phi: 1, radius: 5 }, limits)).toEqual({ theta: 2, phi: 1, radius: 5 });
  });
});
