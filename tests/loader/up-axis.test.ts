import { describe, expect, it } from 'vitest';
import { guessUpAxis } from '../../src/loader/up-axis.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { SCENES } from '../../scripts/scenes/index.ts';
import { encodePly } from '../../scripts/scenes/scene.ts';

/**
 * The up-axis guess (src/loader/up-axis.ts) runs on every load: its cues must be the quantities its comment names
 * (quantile extent, opacity-weighted median, band luminance), computed here the slow, obvious way as the oracle.
 */

function cloudOf(
  points: readonly { p: [number, number, number]; opacity: number; lum: number }[],
  kind: SplatCloud['kind'] = '3dgs',
): SplatCloud {
  const n = points.length;
  return {
    kind,
    count: n,
    shDegree: 0,
    scaleComponents: 3,
    positions: Float32Array.from(points.flatMap((q) => q.p)),
    scales: new Float32Array(n * 3),
    rotations: new Float32Array(n * 4),
    opacities: Float32Array.from(points, (q) => q.opacity),
    colors: Float32Array.from(points.flatMap((q) => [q.lum, q.lum, q.lum])),
    shRest: null,
    material: null,
    dropped: { nan: 0, zeroQuaternion: 0 },
    saturatedLogits: 0,
  };
}

/** The cues of one axis by comparator sorts over plain arrays (ties in index order). */
function oracle(cloud: SplatCloud, axis: 1 | 2) {
  const n = cloud.count;
  const values = Array.from({ length: n }, (_, i) => cloud.positions[i * 3 + axis]);
  const order = Array.from({ length: n }, (_, i) => i).sort((a, b) => values[a] - values[b] || a - b);
  const sorted = order.map((i) => values[i]);
  const q = (f: number) => sorted[Math.min(n - 1, Math.max(0, Math.floor(f * (n - 1))))];
  const lo = q(0.02),
    hi = q(0.98),
    range = Math.max(hi - lo, 1e-12);
  const total = order.reduce((s, i) => s + cloud.opacities[i], 0);
  let acc = 0,
    median = lo;
  for (const i of order) {
    acc += cloud.opacities[i];
    if (acc >= total / 2) {
      median = values[i];
      break;
    }
  }
  const lum = (i: number) =>
    Math.max(0, 0.2126 * cloud.colors[i * 3] + 0.7152 * cloud.colors[i * 3 + 1] + 0.0722 * cloud.colors[i * 3 + 2]);
  const bandLo = q(0.15),
    bandHi = q(0.85);
  let lumLo = 0,
    wLo = 0,
    lumHi = 0,
    wHi = 0,
    lumAll = 0;
  for (let i = 0; i < n; i++) {
    const w = cloud.opacities[i];
    lumAll += lum(i) * w;
    if (values[i] <= bandLo) {
      lumLo += lum(i) * w;
      wLo += w;
    }
    if (values[i] >= bandHi) {
      lumHi += lum(i) * w;
      wHi += w;
    }
  }
  const mean = lumAll / Math.max(total, 1e-12);
  return {
    extent: range,
    asymmetry: Math.abs((median - lo) / range - 0.5) * 2,
    darkness: wLo > 0 && wHi > 0 && mean > 0 ? Math.abs(lumHi / wHi - lumLo / wLo) / mean : 0,
  };
}

/** A heavy, dark base at the bottom of `up` (index 1 or 2) with a lighter, wider top: a product standing on a table. */
function standingObject(up: 1 | 2, n: number, seed: number) {
  const random = mulberry32(seed);
  return Array.from({ length: n }, () => {
    const base = random() < 0.6;
    const h = base ? random() * 0.3 : 0.3 + random() * 1.7;
    const p: [number, number, number] = [(random() - 0.5) * 1.2, 0, 0];
    p[up] = h;
    p[up === 1 ? 2 : 1] = (random() - 0.5) * 1.2;
    return { p, opacity: 0.2 + 0.8 * random(), lum: base ? 0.1 : 0.7 };
  });
}

describe('guessUpAxis', () => {
  it('computes each cue as the quantiles and opacity-weighted median of the coordinates (negatives, ±0 and ties included)', () => {
    const random = mulberry32(11);
    const points = Array.from({ length: 3000 }, (_, i) => {
      const pick = (): number => (i % 5 === 0 ? [0, -0, -1.5, 2.25][i % 4] : (random() - 0.4) * 3);
      return { p: [pick(), pick(), pick()] as [number, number, number], opacity: random(), lum: random() };
    });
    const cloud = cloudOf(points);
    const guess = guessUpAxis(cloud);
    for (const [name, axis] of [
      ['y', 1],
      ['z', 2],
    ] as const) {
      const want = oracle(cloud, axis);
      expect(guess.evidence[name].extent).toBeCloseTo(want.extent, 12);
      expect(guess.evidence[name].asymmetry).toBeCloseTo(want.asymmetry, 12);
      expect(guess.evidence[name].darkness).toBeCloseTo(want.darkness, 9);
    }
  });

  it('finds Z up for a Ref-Gaussian object standing along Z, Y up for the same object along Y, and Y for a symmetric blob', () => {
    expect(guessUpAxis(cloudOf(standingObject(2, 20000, 3), 'ref-gaussian')).axis).toBe('z');
    expect(guessUpAxis(cloudOf(standingObject(1, 20000, 3), 'ref-gaussian')).axis).toBe('y');
    const random = mulberry32(5);
    const blob = Array.from({ length: 5000 }, () => ({
      p: [random() - 0.5, random() - 0.5, random() - 0.5] as [number, number, number],
      opacity: 0.5,
      lum: 0.5,
    }));
    expect(guessUpAxis(cloudOf(blob, 'ref-gaussian')).axis).toBe('y');
  });

  it('reads a 3DGS capture upside down (−Y up, COLMAP) from where its mass and shadow sit, and a symmetric capture as −Y', () => {
    // standingObject(1) has its heavy, dark base at low y: +Y up. Mirrored in y it is the same object in COLMAP's frame.
    const upright = standingObject(1, 20000, 7);
    const mirrored = upright.map((q) => ({ ...q, p: [q.p[0], -q.p[1], q.p[2]] as [number, number, number] }));
    expect(guessUpAxis(cloudOf(upright, '3dgs')).axis).toBe('y');
    const flipped = guessUpAxis(cloudOf(mirrored, '3dgs'));
    expect(flipped.axis).toBe('-y');
    expect(flipped.evidence.sign.mass).toBeLessThan(-0.3);
    expect(flipped.evidence.sign.light).toBeLessThan(-0.3);
    // A Ref-Gaussian scene gets no lean to −Y: the same mirrored object still reads −Y from its cues alone.
    expect(guessUpAxis(cloudOf(mirrored, 'ref-gaussian')).axis).toBe('-y');
    const random = mulberry32(9);
    const blob = Array.from({ length: 5000 }, () => ({
      p: [random() - 0.5, random() - 0.5, random() - 0.5] as [number, number, number],
      opacity: 0.5,
      lum: 0.5,
    }));
    expect(guessUpAxis(cloudOf(blob, '3dgs')).axis).toBe('-y');
  });

  it('keeps a capture thin in depth (a flat object standing upright) on Y: Z needs overwhelming evidence for a capture', () => {
    const random = mulberry32(13);
    // 2 wide, 1.5 tall (y), 0.1 deep (z) with a lit front face (the cues of the PlayCanvas logo capture, whose
    // examples turn it upright): shortness and the face's light both speak for Z.
    const board = Array.from({ length: 8000 }, () => {
      const z = (random() - 0.5) * 0.1;
      return {
        p: [(random() - 0.5) * 2, (random() - 0.5) * 1.5, z] as [number, number, number],
        opacity: 0.8,
        lum: z > 0.03 ? 0.8 : 0.4,
      };
    });
    const cues = guessUpAxis(cloudOf(board, '3dgs')).evidence;
    expect(cues.z.score - (cues.y.score - 2.5)).toBeGreaterThan(0.5);
    expect(guessUpAxis(cloudOf(board, '3dgs')).axis).not.toBe('z');
    expect(guessUpAxis(cloudOf(board, 'ref-gaussian')).axis).toBe('z');
  });

  it('is right on the real capture in the repo (guitar subset: −Y), the synthetic SH3 jar (+Y) and every generated scene', () => {
    const fixture = (name: string) =>
      parsePly(new Uint8Array(readFileSync(resolve(import.meta.dirname, '../fixtures/formats', name)))).cloud;
    expect(guessUpAxis(fixture('guitar-3k.ply')).axis).toBe('-y');
    expect(guessUpAxis(fixture('sh3-2k.ply')).axis).toBe('y');
    for (const scene of SCENES) {
      const built = scene.build();
      expect(guessUpAxis(parsePly(encodePly(built)).cloud).axis, scene.name).toBe(built.description.upAxis);
    }
  });

  it('leans to the axis a format names (SPZ: +Y) where the cues are weak, and follows clear cues against it', async () => {
    const random = mulberry32(21);
    const blob = Array.from({ length: 5000 }, () => ({
      p: [random() - 0.5, random() - 0.5, random() - 0.5] as [number, number, number],
      opacity: 0.5,
      lum: 0.5,
    }));
    expect(guessUpAxis(cloudOf(blob, '3dgs'), { lean: 'y' }).axis).toBe('y');
    const mirrored = standingObject(1, 20000, 7).map((q) => ({
      ...q,
      p: [q.p[0], -q.p[1], q.p[2]] as [number, number, number],
    }));
    expect(guessUpAxis(cloudOf(mirrored, '3dgs'), { lean: 'y' }).axis).toBe('-y');
  });
});
