import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { expect } from 'vitest';
import { SplatCloudBuilder, type SplatCloud, type SplatSink } from '../../src/loader/splat-cloud.ts';
import type { SplatFieldMap } from '../../src/loader/splat-kind.ts';

/** What the format readers' tests share: the fixtures splat-transform wrote, the default sink, and comparisons. */
export const FORMAT_FIXTURES = resolve(import.meta.dirname, '../fixtures/formats');

export const fixture = (name: string): Uint8Array => new Uint8Array(readFileSync(resolve(FORMAT_FIXTURES, name)));

/** The float-array sink (activated values), what parsePly gives for the PLY sources. */
export const cloudSink = (map: SplatFieldMap, n: number | null): SplatCloudBuilder => new SplatCloudBuilder(map, n);

/** The same builder with `addActivated` hidden, so a reader takes the row path (logits, log scales, permuted SH). */
export function rowsOnlySink(map: SplatFieldMap, n: number | null): SplatSink<SplatCloud> {
  const b = new SplatCloudBuilder(map, n);
  return {
    propertyOrder: b.propertyOrder,
    dropped: b.dropped,
    get size() {
      return b.size;
    },
    add: (v) => b.add(v),
    build: () => b.build(),
  };
}

/** Angle between rotations i of `a` and j of `b` (unit quaternions w, x, y, z, either sign), accurate when small. */
export function rotationAngle(a: ArrayLike<number>, i: number, b: ArrayLike<number>, j: number): number {
  const [aw, ax, ay, az] = [a[4 * i], a[4 * i + 1], a[4 * i + 2], a[4 * i + 3]];
  const [bw, bx, by, bz] = [b[4 * j], b[4 * j + 1], b[4 * j + 2], b[4 * j + 3]];
  // r = conj(a)·b; the angle is 2·atan2(|r.xyz|, |r.w|).
  const w = aw * bw + ax * bx + ay * by + az * bz;
  const x = aw * bx - ax * bw - ay * bz + az * by;
  const y = aw * by + ax * bz - ay * bw - az * bx;
  const z = aw * bz - ax * by + ay * bx - az * bw;
  return 2 * Math.atan2(Math.hypot(x, y, z), Math.abs(w));
}

/**
 * For each decoded splat, the source splat nearest in position (the writers reorder along a Morton curve), checked
 * to be a permutation; with `noNearTies`, also that the second nearest is at least 10× farther, so the pairing
 * cannot be an accident of quantisation.
 */
export function matchByPosition(
  decoded: SplatCloud,
  source: SplatCloud,
  options: { noNearTies?: boolean } = {},
): Int32Array {
  const match = new Int32Array(decoded.count);
  const used = new Uint8Array(source.count);
  const p = decoded.positions,
    q = source.positions;
  for (let i = 0; i < decoded.count; i++) {
    let best = -1,
      bestD = Infinity,
      secondD = Infinity;
    for (let j = 0; j < source.count; j++) {
      const dx = p[3 * i] - q[3 * j],
        dy = p[3 * i + 1] - q[3 * j + 1],
        dz = p[3 * i + 2] - q[3 * j + 2];
      const d = dx * dx + dy * dy + dz * dz;
      if (d < bestD) {
        secondD = bestD;
        bestD = d;
        best = j;
      } else if (d < secondD) secondD = d;
    }
    if (options.noNearTies) expect(Math.sqrt(secondD)).toBeGreaterThan(10 * Math.sqrt(bestD));
    match[i] = best;
    used[best]++;
  }
  expect(used.every((u) => u === 1)).toBe(true);
  return match;
}
