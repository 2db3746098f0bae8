// A test-only antimatter15 `.splat` encoder (splat-transform reads .splat but does not write it), written from the
// format's description rather than from the reader, so the two cannot share a mistake. It encodes like antimatter15's
// in-browser converter (main.js): bytes rounded to nearest and clamped, the quaternion normalised first.
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';

/** One splat as the format stores it, before quantisation: activated values. */
export interface SplatFileRow {
  readonly position: readonly [number, number, number];
  /** Linear scales (exp of PLY's log scales). */
  readonly scale: readonly [number, number, number];
  /** Degree-0 colour (0.5 + C0·f_dc) and opacity, nominally in [0, 1]. */
  readonly rgba: readonly [number, number, number, number];
  /** w, x, y, z; normalised by the encoder (left as is when zero or non-finite). */
  readonly rotation: readonly [number, number, number, number];
}

const byte = (v: number): number => Math.max(0, Math.min(255, Math.round(v)));

/** 32 bytes per row: 3 × f32 position, 3 × f32 scale, RGBA × 255, quaternion × 128 + 128 (little-endian). */
export function encodeSplat(rows: readonly SplatFileRow[]): Uint8Array {
  const out = new Uint8Array(rows.length * 32);
  const view = new DataView(out.buffer);
  rows.forEach((r, i) => {
    const o = i * 32;
    for (let k = 0; k < 3; k++) {
      view.setFloat32(o + 4 * k, r.position[k], true);
      view.setFloat32(o + 12 + 4 * k, r.scale[k], true);
    }
    for (let k = 0; k < 4; k++) out[o + 24 + k] = byte(r.rgba[k] * 255);
    const [w, x, y, z] = r.rotation;
    const n = Math.hypot(w, x, y, z);
    const q = n > 0 && Number.isFinite(n) ? [w / n, x / n, y / n, z / n] : [w, x, y, z];
    for (let k = 0; k < 4; k++) out[o + 28 + k] = byte(q[k] * 128 + 128);
  });
  return out;
}

/** The rows of an activated SplatCloud (3DGS), in its order. */
export function splatRowsFromCloud(cloud: SplatCloud): SplatFileRow[] {
  if (cloud.scaleComponents !== 3) throw new Error('splat writer: .splat holds 3D Gaussians only');
  const p = cloud.positions,
    s = cloud.scales,
    c = cloud.colors,
    q = cloud.rotations;
  return Array.from({ length: cloud.count }, (_, i) => ({
    position: [p[3 * i], p[3 * i + 1], p[3 * i + 2]],
    scale: [s[3 * i], s[3 * i + 1], s[3 * i + 2]],
    rgba: [c[3 * i], c[3 * i + 1], c[3 * i + 2], cloud.opacities[i]],
    rotation: [q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]],
  }));
}

/** A `.splat` file of a whole cloud, in its order. */
export function writeSplat(cloud: SplatCloud): Uint8Array {
  return encodeSplat(splatRowsFromCloud(cloud));
}
