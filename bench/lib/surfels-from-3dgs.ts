import type { SplatCloud } from '../../src/loader/splat-cloud.ts';

export interface SurfelMaterial {
  readonly reflectance: number;
  readonly roughness: number;
}

/**
 * A 3DGS capture as Ref-Gaussian surfels, so the relit path can be timed on a real capture's geometry: each
 * Gaussian keeps its centre, opacity and two largest axes, its smallest axis becomes the surfel normal, its degree-0
 * colour is the diffuse colour and the F0 tint, and every splat gets the same reflectance and roughness. The result
 * draws the same pixels as the capture would as surfels; its lighting means nothing, its cost is what is measured.
 */
export function surfelsFrom3dgs(cloud: SplatCloud, material: SurfelMaterial): SplatCloud {
  if (cloud.scaleComponents !== 3) throw new Error(`surfelsFrom3dgs: expected 3D Gaussians, got ${cloud.kind}`);
  const n = cloud.count;
  const scales = new Float32Array(n * 2),
    rotations = new Float32Array(n * 4),
    albedo = new Float32Array(n * 3);
  const m = new Float64Array(9),
    p = new Float64Array(9);
  for (let i = 0; i < n; i++) {
    const s = cloud.scales.subarray(3 * i, 3 * i + 3);
    const k = s[0] <= s[1] && s[0] <= s[2] ? 0 : s[1] <= s[2] ? 1 : 2;
    // Columns in cyclic order ending with the smallest axis keep the frame right-handed.
    const a = (k + 1) % 3,
      b = (k + 2) % 3;
    scales[2 * i] = s[a];
    scales[2 * i + 1] = s[b];
    rotationMatrix(cloud.rotations, i, m);
    for (let r = 0; r < 3; r++) {
      p[r * 3] = m[r * 3 + a];
      p[r * 3 + 1] = m[r * 3 + b];
      p[r * 3 + 2] = m[r * 3 + k];
    }
    matrixToQuaternion(p, rotations, i);
    for (let c = 0; c < 3; c++) albedo[3 * i + c] = Math.min(1, Math.max(0, cloud.colors[3 * i + c]));
  }
  return {
    ...cloud,
    kind: 'ref-gaussian',
    shDegree: 0,
    shRest: null,
    scaleComponents: 2,
    scales,
    rotations,
    material: {
      reflectance: new Float32Array(n).fill(material.reflectance),
      roughness: new Float32Array(n).fill(material.roughness),
      albedo,
    },
  };
}

/** Row-major rotation matrix of unit quaternion (w, x, y, z) number `i`. */
function rotationMatrix(q: Float32Array, i: number, out: Float64Array): void {
  const w = q[4 * i],
    x = q[4 * i + 1],
    y = q[4 * i + 2],
    z = q[4 * i + 3];
  out[0] = 1 - 2 * (y * y + z * z);
  out[1] = 2 * (x * y - w * z);
  out[2] = 2 * (x * z + w * y);
  out[3] = 2 * (x * y + w * z);
  out[4] = 1 - 2 * (x * x + z * z);
  out[5] = 2 * (y * z - w * x);
  out[6] = 2 * (x * z - w * y);
  out[7] = 2 * (y * z + w * x);
  out[8] = 1 - 2 * (x * x + y * y);
}

/** Unit quaternion (w, x, y, z) of a row-major rotation matrix, by the largest diagonal term (no cancellation). */
function matrixToQuaternion(m: Float64Array, out: Float32Array, i: number): void {
  const trace = m[0] + m[4] + m[8];
  let w: number, x: number, y: number, z: number;
  if (trace > 0) {
    const s = 2 * Math.sqrt(1 + trace);
    w = s / 4;
    x = (m[7] - m[5]) / s;
    y = (m[2] - m[6]) / s;
    z = (m[3] - m[1]) / s;
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const s = 2 * Math.sqrt(1 + m[0] - m[4] - m[8]);
    w = (m[7] - m[5]) / s;
    x = s / 4;
    y = (m[1] + m[3]) / s;
    z = (m[2] + m[6]) / s;
  } else if (m[4] > m[8]) {
    const s = 2 * Math.sqrt(1 + m[4] - m[0] - m[8]);
    w = (m[2] - m[6]) / s;
    x = (m[1] + m[3]) / s;
    y = s / 4;
    z = (m[5] + m[7]) / s;
  } else {
    const s = 2 * Math.sqrt(1 + m[8] - m[0] - m[4]);
    w = (m[3] - m[1]) / s;
    x = (m[2] + m[6]) / s;
    y = (m[5] + m[7]) / s;
    z = s / 4;
  }
  const len = Math.hypot(w, x, y, z);
  out[4 * i] = w / len;
  out[4 * i + 1] = x / len;
  out[4 * i + 2] = y / len;
  out[4 * i + 3] = z / len;
}
