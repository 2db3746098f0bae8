// bench/lib/surfels-from-3dgs.ts turns a 3DGS capture into surfels for the relit draw bench: the surfel must be the
// Gaussian with its smallest axis flattened away, whatever axis that is and however the quaternion is signed.
import { describe, expect, it } from 'vitest';
import { surfelsFrom3dgs } from '../../bench/lib/surfels-from-3dgs.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';

/** Σ = R diag(s²) Rᵀ from a (w, x, y, z) quaternion, with the axes' scales given. */
function covariance(q: ArrayLike<number>, s: readonly number[]): number[] {
  const [w, x, y, z] = [q[0], q[1], q[2], q[3]];
  const r = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
  const out: number[] = [];
  for (let i = 0; i < 3; i++)
    for (let j = 0; j < 3; j++) out.push(s.reduce((acc, sk, k) => acc + r[i][k] * sk * sk * r[j][k], 0));
  return out;
}

function cloudOf(rotations: number[][], scales: number[][]): SplatCloud {
  const n = rotations.length;
  const unit = rotations.map((q) => q.map((c) => c / Math.hypot(...q)));
  return {
    kind: '3dgs',
    count: n,
    shDegree: 0,
    positions: new Float32Array(3 * n),
    scaleComponents: 3,
    scales: Float32Array.from(scales.flat()),
    rotations: Float32Array.from(unit.flat()),
    opacities: new Float32Array(n).fill(0.5),
    colors: new Float32Array(3 * n).fill(1.2),
    shRest: null,
    material: null,
    dropped: { nan: 0, zeroQuaternion: 0 },
    saturatedLogits: 0,
  };
}

describe('surfelsFrom3dgs', () => {
  it('keeps the two largest axes of every Gaussian, in place, whichever axis is the smallest', () => {
    const rotations = [
      [1, 0, 0, 0],
      [0.3, -0.5, 0.7, 0.2],
      [-0.1, 0.9, 0.2, -0.4],
      [0, 0, 0, 1],
      [0.5, 0.5, -0.5, 0.5],
      [0.2, 0.1, -0.9, 0.3],
    ];
    const scales = [
      [0.3, 0.2, 0.01],
      [0.01, 0.3, 0.2],
      [0.3, 0.01, 0.2],
      [0.05, 0.4, 0.6],
      [0.2, 0.2, 0.2],
      [1e-6, 2e-3, 5e-4],
    ];
    const cloud = cloudOf(rotations, scales);
    const surfels = surfelsFrom3dgs(cloud, { reflectance: 0.3, roughness: 0.4 });
    expect(surfels.kind).toBe('ref-gaussian');
    expect(surfels.scaleComponents).toBe(2);
    for (let i = 0; i < cloud.count; i++) {
      const s = scales[i];
      const k = s.indexOf(Math.min(...s));
      const flattened = covariance(
        cloud.rotations.subarray(4 * i, 4 * i + 4),
        s.map((v, j) => (j === k ? 0 : v)),
      );
      const q = surfels.rotations.subarray(4 * i, 4 * i + 4);
      expect(Math.hypot(...q)).toBeCloseTo(1, 6);
      const surfel = covariance(q, [surfels.scales[2 * i], surfels.scales[2 * i + 1], 0]);
      const scale = Math.max(...s) ** 2;
      for (let e = 0; e < 9; e++) expect(Math.abs(surfel[e] - flattened[e]) / scale).toBeLessThan(1e-5);
    }
    // Material: the capture's colour (clamped to [0, 1]) as the tint, the given constants elsewhere.
    expect([...surfels.material!.albedo.slice(0, 3)]).toEqual([1, 1, 1]);
    expect(surfels.material!.reflectance[2]).toBeCloseTo(0.3, 6);
    expect(surfels.material!.roughness[5]).toBeCloseTo(0.4, 6);
  });

  it('refuses a cloud that is already flat', () => {
    const flat = { ...cloudOf([[1, 0, 0, 0]], [[1, 1, 1]]), scaleComponents: 2 as const, scales: new Float32Array(2) };
    expect(() => surfelsFrom3dgs(flat, { reflectance: 0, roughness: 0 })).toThrow(/3D Gaussians/);
  });
});
