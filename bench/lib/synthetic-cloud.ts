// An activated Ref-Gaussian SplatCloud built directly (no PLY bytes: 1M splats of the 281-float layout would be a
// 1.1 GB file): surfels tangent to a noisy sphere shell, as an object capture, with varied materials.
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

export function syntheticSurfelCloud(n: number, seed = 1): SplatCloud {
  const random = mulberry32(seed);
  const positions = new Float32Array(n * 3),
    scales = new Float32Array(n * 2),
    rotations = new Float32Array(n * 4);
  const opacities = new Float32Array(n),
    colors = new Float32Array(n * 3);
  const reflectance = new Float32Array(n),
    roughness = new Float32Array(n),
    albedo = new Float32Array(n * 3);
  // Surfel size so that the shell (area 4π) is covered about 3 times over.
  const sigma = Math.sqrt((3 * 4 * Math.PI) / n / Math.PI) / 2;
  for (let i = 0; i < n; i++) {
    const u = random() * 2 - 1,
      phi = random() * 2 * Math.PI,
      s = Math.sqrt(1 - u * u);
    const r = 1 + 0.01 * (random() - 0.5);
    const nx = s * Math.cos(phi),
      ny = u,
      nz = s * Math.sin(phi);
    positions.set([r * nx, r * ny, r * nz], i * 3);
    // Quaternion turning +Z onto the normal: axis z × n, half angle.
    const w = Math.sqrt(Math.max(0, (1 + nz) / 2)),
      k = w > 1e-6 ? 1 / (2 * w) : 0;
    rotations.set(w > 1e-6 ? [w, -ny * k, nx * k, 0] : [0, 1, 0, 0], i * 4);
    scales.set([sigma * (0.6 + 0.8 * random()), sigma * (0.6 + 0.8 * random())], i * 2);
    opacities[i] = 0.5 + 0.5 * random();
    colors.set([0.3 + 0.4 * random(), 0.3 + 0.4 * random(), 0.3 + 0.4 * random()], i * 3);
    reflectance[i] = random();
    roughness[i] = random();
    albedo.set([random(), random(), random()], i * 3);
  }
  return {
    kind: 'ref-gaussian',
    count: n,
    shDegree: 0,
    positions,
    scaleComponents: 2,
    scales,
    rotations,
    opacities,
    colors,
    shRest: null,
    material: { reflectance, roughness, albedo },
    dropped: { nan: 0, zeroQuaternion: 0 },
    saturatedLogits: 0,
  };
}

/** The same shell as 3D Gaussians (standard 3DGS, no material): each surfel with a thin third axis (σ/10 along its normal). */
export function syntheticGaussianCloud(n: number, seed = 1): SplatCloud {
  const s = syntheticSurfelCloud(n, seed);
  const scales = new Float32Array(n * 3);
  for (let i = 0; i < n; i++)
    scales.set([s.scales[2 * i], s.scales[2 * i + 1], 0.1 * Math.min(s.scales[2 * i], s.scales[2 * i + 1])], i * 3);
  return { ...s, kind: '3dgs', scaleComponents: 3, scales, material: null };
}
