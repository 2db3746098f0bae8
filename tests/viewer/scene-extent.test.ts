// getDimensions() / getBoundingBoxCenter()'s box (src/viewer/scene-extent.ts): the scene's bounds along the displayed
// axes, x right, y up, z towards the default camera, for each up axis; and with-credentials' fetch modes.
import { describe, expect, it } from 'vitest';
import { sceneExtent } from '../../src/viewer/scene-extent.ts';
import { environmentCredentials, fetchCredentials } from '../../src/viewer/fetch-credentials.ts';
import { orbitCamera } from '../../src/viewer/camera-orbit.ts';

const bounds = { min: [1, -2, 10], max: [3, 4, 11] }; // size 2 × 6 × 1, centre (2, 1, 10.5)

describe('sceneExtent', () => {
  it('is the box as the page sees it: the up axis becomes y, the side the camera starts on +z', () => {
    expect(sceneExtent(bounds, 'y')).toEqual({ size: [2, 6, 1], center: [2, 1, 10.5], up: 'y' });
    // Z up (Blender): scene z is displayed y, scene −y is displayed z.
    expect(sceneExtent(bounds, 'z')).toEqual({ size: [2, 1, 6], center: [2, 10.5, -1], up: 'z' });
    // −Y up (COLMAP): y and z flip.
    expect(sceneExtent(bounds, '-y')).toEqual({ size: [2, 6, 1], center: [2, -1, -10.5], up: '-y' });
  });

  it("its axes are the camera's: the default orbit (θ = 0, φ = 90°) looks from displayed +z, up is displayed +y", () => {
    for (const up of ['y', '-y', 'z'] as const) {
      const camera = orbitCamera({ theta: 0, phi: Math.PI / 2, radius: 1 }, [0, 0, 0], up, 30, 1, 1);
      // The eye (a unit away from the origin) in displayed axes is (0, 0, 1); the camera's up is (0, 1, 0).
      const eye = sceneExtent({ min: camera.eye, max: camera.eye }, up).center;
      const upward = sceneExtent({ min: camera.up, max: camera.up }, up).center;
      expect(eye.map((v) => Math.round(v * 1e9) / 1e9 + 0)).toEqual([0, 0, 1]);
      expect(upward.map((v) => v + 0)).toEqual([0, 1, 0]);
    }
  });
});

describe('with-credentials fetch modes', () => {
  it("include with it, same-origin without; bundled environments never take the page's credentials", () => {
    expect(fetchCredentials(true)).toBe('include');
    expect(fetchCredentials(false)).toBe('same-origin');
    expect(environmentCredentials('https://shop.example/room.hdr', true)).toBe('include');
    expect(environmentCredentials('studio', true)).toBe('same-origin');
    expect(environmentCredentials('room.hdr', false)).toBe('same-origin');
  });
});
