import { describe, expect, it } from 'vitest';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { packSplats, quaternionNormal, unpackSplat } from '../../src/loader/splat-packing.ts';
import { mortonCodes, mortonReorder, reorderSplats } from '../../src/loader/morton-reorder.ts';
import type { PackedSplats } from '../../src/loader/packed-splats.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';

/**
 * A scene where every splat's material encodes its own normal (albedo = n·0.5 + 0.5) and its SH encodes
 * its file row, so a splat that picked up another splat's stream is caught.
 */
function selfDescribingCloud(n: number): SplatCloud {
  const names = gaussianProperties({ scales: 2, material: true, shRest: 9 });
  const r = rng(11);
  const rows = Array.from({ length: n }, (_, i) => {
    const row = randomRow(names, r);
    const q = [
      row[names.indexOf('rot_0')],
      row[names.indexOf('rot_1')],
      row[names.indexOf('rot_2')],
      row[names.indexOf('rot_3')],
    ];
    const len = Math.hypot(...q);
    const nrm = quaternionNormal(q[0] / len, q[1] / len, q[2] / len, q[3] / len);
    const logit = (p: number) => Math.log(p / (1 - p));
    for (let c = 0; c < 3; c++)
      row[names.indexOf(`ori_color_${c}`)] = logit(Math.min(0.999, Math.max(0.001, nrm[c] * 0.5 + 0.5)));
    row[names.indexOf('f_rest_0')] = i % 64; // row id, in two parts that f16 holds exactly
    row[names.indexOf('f_rest_1')] = Math.floor(i / 64);
    return row;
  });
  return parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud;
}

/** Checks every splat of a reordered scene against its source row; returns the number of mismatches. */
function countMismatches(cloud: SplatCloud, before: PackedSplats, after: PackedSplats): number {
  let bad = 0;
  for (let i = 0; i < after.count; i++) {
    const src = after.streams.sourceIndex.data[i];
    const d = unpackSplat(after, i);
    const nrm = quaternionNormal(...d.rotation);
    const fromAlbedo = d.material!.albedo.map((a) => a * 2 - 1);
    const len = Math.hypot(...fromAlbedo);
    const dot = Math.abs((nrm[0] * fromAlbedo[0] + nrm[1] * fromAlbedo[1] + nrm[2] * fromAlbedo[2]) / len);
    // f_rest_0 and f_rest_1 are coefficient 0 of channel 0 and coefficient 1 of channel 0: triplets 0 and 1.
    const rowOk = d.shRest[0] === src % 64 && d.shRest[3] === Math.floor(src / 64);
    const centerOk = after.streams.centers.data[i * 3] === cloud.positions[src * 3];
    const recordOk = after.streams.records.data
      .subarray(i * 8, i * 8 + 8)
      .every((w, k) => w === before.streams.records.data[src * 8 + k]);
    if (dot < 0.99 || !rowOk || !centerOk || !recordOk) bad++;
  }
  return bad;
}

describe('Morton reorder', () => {
  it('moves every per-splat stream with one permutation: each splat keeps its own normal, material and SH', () => {
    const cloud = selfDescribingCloud(3000);
    const packed = packSplats(cloud);
    const reordered = mortonReorder(packed);
    expect(Array.from(reordered.streams.sourceIndex.data).sort((a, b) => a - b)).toEqual(
      Array.from({ length: 3000 }, (_, i) => i),
    );
    expect(reordered.streams.sourceIndex.data.some((v, i) => v !== i)).toBe(true);
    expect(countMismatches(cloud, packed, reordered)).toBe(0);
  });

  it('catches the classic bug of reordering geometry but not the material ("rainbow noise")', () => {
    const cloud = selfDescribingCloud(500);
    const packed = packSplats(cloud);
    const reordered = mortonReorder(packed);
    // Simulate a reorder that forgot the SH stream: keep it in file order.
    const broken: PackedSplats = { ...reordered, streams: { ...reordered.streams, shRest: packed.streams.shRest! } };
    expect(countMismatches(cloud, packed, broken)).toBeGreaterThan(400);
  });

  it('orders splats along a Z-order curve so neighbours in memory are neighbours in space', () => {
    const cloud = selfDescribingCloud(4000);
    const reordered = mortonReorder(packSplats(cloud));
    const codes = mortonCodes(reordered.streams.centers.data, reordered.count);
    for (let i = 1; i < codes.length; i++) expect(codes[i]).toBeGreaterThanOrEqual(codes[i - 1]);
    const step = (c: Float32Array) => {
      let s = 0;
      for (let i = 1; i < c.length / 3; i++)
        s += Math.hypot(c[i * 3] - c[i * 3 - 3], c[i * 3 + 1] - c[i * 3 - 2], c[i * 3 + 2] - c[i * 3 - 1]);
      return s;
    };
    expect(step(reordered.streams.centers.data)).toBeLessThan(step(cloud.positions) / 5);
  });

  it('refuses a permutation or stream of the wrong length', () => {
    const packed = packSplats(selfDescribingCloud(10));
    expect(() => reorderSplats(packed, new Uint32Array(9))).toThrow();
    const bad: PackedSplats = {
      ...packed,
      streams: { ...packed.streams, centers: { data: new Float32Array(5), stride: 3 } },
    };
    expect(() => reorderSplats(bad, new Uint32Array(10))).toThrow(/centers/);
  });
});
