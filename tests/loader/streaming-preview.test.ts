import { describe, expect, it } from 'vitest';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';
import { parsePly, PlyStreamParser } from '../../src/loader/ply-parser.ts';
import { packSplats } from '../../src/loader/splat-packing.ts';
import { STREAMING_PACK_ROWS, StreamingPackSink, streamingPackSink } from '../../src/loader/streaming-pack.ts';
import {
  PREVIEW_FIRST_MS,
  PREVIEW_LAST_FRACTION,
  PREVIEW_MIN_INTERVAL_MS,
  PreviewSchedule,
} from '../../src/loader/preview-schedule.ts';
import type { PackedSplats } from '../../src/loader/packed-splats.ts';

/**
 * While a PLY streams, the worker draws what has arrived (src/loader/streaming-pack.ts's snapshot,
 * src/loader/preview-schedule.ts): a snapshot must be a complete scene of exactly the rows read so far (what packing
 * those rows alone gives, SH at the stored degree), and taking snapshots must leave the final scene bit for bit as
 * it is without them.
 */

function plyFile(rows: number, shRest: number, seed: number): Uint8Array {
  const names = gaussianProperties({ shRest });
  const random = rng(seed);
  return writePly('binary_little_endian', [
    floatElement(
      names,
      Array.from({ length: rows }, () => randomRow(names, random)),
    ),
  ]);
}

/** Index of the first differing word (-1: none); a loop, since deep equality of 10⁶ numbers is slow. */
function firstDifference(a: Uint32Array | Float32Array | undefined, b: Uint32Array | Float32Array | undefined): number {
  if (!a || !b) return a === b ? -1 : 0;
  const x = new Uint32Array(a.buffer, a.byteOffset, a.length),
    y = new Uint32Array(b.buffer, b.byteOffset, b.length);
  if (x.length !== y.length) return Math.min(x.length, y.length);
  for (let i = 0; i < x.length; i++) if (x[i] !== y[i]) return i;
  return -1;
}

function expectSameStreams(got: PackedSplats, want: PackedSplats): void {
  expect(got.count).toBe(want.count);
  expect(got.quantization).toEqual(want.quantization);
  expect(got.bounds).toEqual(want.bounds);
  expect(firstDifference(got.streams.records.data, want.streams.records.data)).toBe(-1);
  expect(firstDifference(got.streams.centers.data, want.streams.centers.data)).toBe(-1);
  expect(firstDifference(got.streams.shRest?.data, want.streams.shRest?.data)).toBe(-1);
}

describe('StreamingPackSink.snapshot', () => {
  it('is the scene of the rows read so far, mid-block and past a block, and leaves the final scene unchanged', () => {
    const rows = STREAMING_PACK_ROWS + 5000;
    const bytes = plyFile(rows, 45, 3);
    let sink: StreamingPackSink | null = null;
    const make = streamingPackSink();
    const parser = new PlyStreamParser({ totalBytes: bytes.length }, (map, n) => (sink = make(map, n)));
    const snapshots: PackedSplats[] = [];
    for (let i = 0; i < bytes.length; i += 100_000) {
      parser.push(bytes.subarray(i, Math.min(bytes.length, i + 100_000)));
      const s = (sink as StreamingPackSink | null)?.snapshot();
      if (s && !parser.done) snapshots.push(s);
    }
    const final = parser.finish().cloud.packed;
    expect(snapshots.length).toBeGreaterThan(3);
    expect(
      snapshots.some((s) => s.count < STREAMING_PACK_ROWS) && snapshots.some((s) => s.count > STREAMING_PACK_ROWS),
    ).toBe(true);
    // Each snapshot: what packing its first rows alone gives (the scene of a file cut after them).
    const whole = parsePly(bytes).cloud;
    for (const snapshot of [snapshots[0], snapshots.at(-1)!]) {
      const n = snapshot.count;
      const prefix = {
        ...whole,
        count: n,
        positions: whole.positions.slice(0, n * 3),
        scales: whole.scales.slice(0, n * 3),
        rotations: whole.rotations.slice(0, n * 4),
        opacities: whole.opacities.slice(0, n),
        colors: whole.colors.slice(0, n * 3),
        shRest: whole.shRest!.slice(0, n * 45),
      };
      expectSameStreams(snapshot, packSplats(prefix));
      expect(snapshot.shDegree).toBe(3);
    }
    // The final scene is the one the file gives without snapshots.
    expectSameStreams(final, packSplats(whole));
  });

  it('is null before the first kept row', () => {
    expect(new StreamingPackSink(mapOf(), null).snapshot()).toBeNull();
  });
});

function mapOf() {
  // The field map of a standard 3DGS vertex with no SH, from a one-row file.
  let captured: Parameters<ReturnType<typeof streamingPackSink>>[0] | null = null;
  const parser = new PlyStreamParser({}, (map, n) => {
    captured = map;
    return new StreamingPackSink(map, n);
  });
  parser.push(plyFile(1, 0, 2));
  parser.finish();
  return captured!;
}

describe('PreviewSchedule', () => {
  it('sends the first preview after PREVIEW_FIRST_MS, then only at doubled counts and PREVIEW_MIN_INTERVAL_MS apart', () => {
    const s = new PreviewSchedule(0);
    expect(s.take(PREVIEW_FIRST_MS - 1, 1000, 1, 100)).toBe(false);
    expect(s.take(PREVIEW_FIRST_MS, 0, 1, 100)).toBe(false);
    expect(s.take(PREVIEW_FIRST_MS, 1000, 1, 100)).toBe(true);
    expect(s.take(PREVIEW_FIRST_MS + PREVIEW_MIN_INTERVAL_MS, 1999, 2, 100)).toBe(false); // not doubled
    expect(s.take(PREVIEW_FIRST_MS + 10, 4000, 2, 100)).toBe(false); // too soon
    expect(s.take(PREVIEW_FIRST_MS + PREVIEW_MIN_INTERVAL_MS, 2000, 3, 100)).toBe(true);
  });

  it('sends none once the end of a known-size file is near, and keeps sending for an unknown size', () => {
    const s = new PreviewSchedule(0);
    expect(s.take(1000, 1000, PREVIEW_LAST_FRACTION * 100, 100)).toBe(false);
    expect(s.take(1000, 1000, 10_000, null)).toBe(true);
  });
});
