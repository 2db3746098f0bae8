import { fixture, cloudSink, rotationAngle } from '../../helpers/format-fixtures.ts';
import type { SplatFieldMap } from '../../../src/loader/splat-kind.ts';
import { describe, expect, it } from 'vitest';
import { looksLikeAntimatterSplat, readAntimatterSplat } from '../../../src/loader/formats/antimatter-splat.ts';
import type { FormatDecodeOptions } from '../../../src/loader/formats/splat-format.ts';
import { findHeaderEnd, parsePlyHeader } from '../../../src/loader/ply-header.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { SplatCloudBuilder, type SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { expectCodeAsync } from '../../helpers/expect-code.ts';
import { encodeSplat, writeSplat, type SplatFileRow } from '../../helpers/splat-writer.ts';

/**
 * Error bounds from the format: positions and scales are float32 (scales linear, so log → exp costs float32
 * rounding only); colour and opacity are bytes of [0, 1] (rounded: half of 1/255; truncated, as convert.py does:
 * under 1/255), colours outside [0, 1] clamp; the quaternion's components are bytes of q·128 + 128, each off by
 * ≤ 1/128 (truncated, or clamped at 255 for a component near 1; ≤ 1/256 rounded), so the quaternion is off by
 * ≤ 2/128 and the rotation by ≤ 2·asin(2/128 / (1 − 2/128)) = 0.0318 rad.
 */
const TOLERANCE = {
  position: 0,
  /** Relative, on the linear scale. */
  scaleRelative: 3e-7,
  colorRounded: 0.5 / 255,
  colorTruncated: 1 / 255,
  rotationRad: 2 * Math.asin(2 / 128 / (1 - 2 / 128)),
  /** float32 rounding of the decoded cloud's colours and opacities. */
  slack: 1e-6,
};

const decode = (bytes: Uint8Array, options: FormatDecodeOptions = {}) => readAntimatterSplat(bytes, cloudSink, options);
const clamp01 = (v: number) => Math.min(1, Math.max(0, v));

interface Errors {
  position: number;
  scaleRelative: number;
  color: number;
  opacity: number;
  rotation: number;
}

/** Largest error per attribute between decoded splat i and source splat order[i]. */
function compare(decoded: SplatCloud, source: SplatCloud, order: ArrayLike<number>): Errors {
  const e: Errors = { position: 0, scaleRelative: 0, color: 0, opacity: 0, rotation: 0 };
  for (let i = 0; i < decoded.count; i++) {
    const j = order[i];
    for (let k = 0; k < 3; k++) {
      e.position = Math.max(e.position, Math.abs(decoded.positions[3 * i + k] - source.positions[3 * j + k]));
      const s = source.scales[3 * j + k];
      e.scaleRelative = Math.max(e.scaleRelative, Math.abs(decoded.scales[3 * i + k] - s) / s);
      e.color = Math.max(e.color, Math.abs(decoded.colors[3 * i + k] - clamp01(source.colors[3 * j + k])));
    }
    e.opacity = Math.max(e.opacity, Math.abs(decoded.opacities[i] - source.opacities[j]));
    e.rotation = Math.max(e.rotation, rotationAngle(decoded.rotations, i, source.rotations, j));
  }
  return e;
}

/** A float-only binary PLY's raw columns by name (the fixtures' sources), for an encoder that works from them. */
function rawColumns(bytes: Uint8Array): { count: number; get: (name: string, i: number) => number } {
  const header = parsePlyHeader(bytes.subarray(0, findHeaderEnd(bytes)));
  const vertex = header.elements.find((e) => e.name === 'vertex')!;
  const names = vertex.properties.map((p) => p.name);
  const view = new DataView(bytes.buffer, bytes.byteOffset + header.byteLength);
  const stride = names.length * 4;
  return { count: vertex.count, get: (name, i) => view.getFloat32(i * stride + 4 * names.indexOf(name), true) };
}

/**
 * A `.splat` as antimatter15's convert.py writes one, from the PLY's raw values with no code shared with the reader
 * or the test writer: rows sorted by −exp(Σ log-scales)·sigmoid(opacity), bytes truncated (numpy astype(uint8)).
 * Returns the file and the source index of each row.
 */
function convertPyStyle(ply: Uint8Array): { bytes: Uint8Array; order: number[] } {
  const { count, get } = rawColumns(ply);
  const sigmoid = (x: number) => 1 / (1 + Math.exp(-x));
  const size = (i: number) => Math.exp(get('scale_0', i) + get('scale_1', i) + get('scale_2', i));
  const key = (i: number) => -size(i) * sigmoid(get('opacity', i));
  const order = Array.from({ length: count }, (_, i) => i).sort((a, b) => key(a) - key(b) || a - b);
  const bytes = new Uint8Array(count * 32);
  const f32 = new Float32Array(bytes.buffer);
  const C0 = 0.28209479177387814;
  const toByte = (v: number) => Math.trunc(Math.min(255, Math.max(0, v)));
  order.forEach((src, row) => {
    f32.set([get('x', src), get('y', src), get('z', src)], row * 8);
    f32.set(
      [0, 1, 2].map((k) => Math.exp(get(`scale_${k}`, src))),
      row * 8 + 3,
    );
    const rgba = [0, 1, 2].map((k) => 0.5 + C0 * get(`f_dc_${k}`, src)).concat(sigmoid(get('opacity', src)));
    rgba.forEach((v, k) => (bytes[row * 32 + 24 + k] = toByte(v * 255)));
    const q = [0, 1, 2, 3].map((k) => get(`rot_${k}`, src));
    const n = Math.hypot(...q);
    q.forEach((v, k) => (bytes[row * 32 + 28 + k] = toByte((v / n) * 128 + 128)));
  });
  return { bytes, order };
}

const row = (overrides: Partial<SplatFileRow> = {}): SplatFileRow => ({
  position: [0.5, -1, 2],
  scale: [0.01, 0.02, 0.03],
  rgba: [0.2, 0.4, 0.6, 0.8],
  rotation: [1, 0, 0, 0],
  ...overrides,
});

describe('.splat: round trips', () => {
  it.each(['guitar-3k', 'sh3-2k'])('decodes %s from the test writer, splat by splat, in bounds', async (name) => {
    const source = parsePly(fixture(`${name}.ply`)).cloud;
    const result = await decode(writeSplat(source));
    expect(result).toMatchObject({ format: 'splat', kind: '3dgs', shDegree: 0, upAxis: null });
    expect(result.declaredCount).toBe(source.count);
    const cloud = result.cloud;
    expect(cloud.count).toBe(source.count);
    expect(cloud.shRest).toBeNull();
    expect(cloud.dropped).toEqual({ nan: 0, zeroQuaternion: 0 });
    const e = compare(
      cloud,
      source,
      Array.from({ length: source.count }, (_, i) => i),
    );
    expect(e.position).toBe(TOLERANCE.position);
    expect(e.scaleRelative).toBeLessThanOrEqual(TOLERANCE.scaleRelative);
    expect(e.color).toBeLessThanOrEqual(TOLERANCE.colorRounded + TOLERANCE.slack);
    expect(e.opacity).toBeLessThanOrEqual(TOLERANCE.colorRounded + TOLERANCE.slack);
    expect(e.rotation).toBeLessThanOrEqual(TOLERANCE.rotationRad);
  });

  it.each(['guitar-3k', 'sh3-2k'])('decodes %s as convert.py writes it (sorted, truncated bytes)', async (name) => {
    const ply = fixture(`${name}.ply`);
    const source = parsePly(ply).cloud;
    const { bytes, order } = convertPyStyle(ply);
    expect(looksLikeAntimatterSplat(bytes)).toBe(true);
    const { cloud } = await decode(bytes);
    expect(cloud.count).toBe(source.count);
    const e = compare(cloud, source, order);
    expect(e.position).toBe(TOLERANCE.position);
    expect(e.scaleRelative).toBeLessThanOrEqual(TOLERANCE.scaleRelative);
    expect(e.color).toBeLessThanOrEqual(TOLERANCE.colorTruncated + TOLERANCE.slack);
    expect(e.opacity).toBeLessThanOrEqual(TOLERANCE.colorTruncated + TOLERANCE.slack);
    expect(e.rotation).toBeLessThanOrEqual(TOLERANCE.rotationRad);
  });

  it('decodes each field at its offset: f32 position, linear scale, RGBA / 255, quaternion (b − 128)/128', async () => {
    const bytes = new Uint8Array(32);
    const view = new DataView(bytes.buffer);
    [1.5, -2.25, 3, 0.5, 0.25, 2].forEach((v, k) => view.setFloat32(4 * k, v, true));
    bytes.set([255, 0, 51, 204, 128 + 64, 128 - 64, 128, 128 + 64], 24);
    const { cloud } = await decode(bytes);
    expect(Array.from(cloud.positions)).toEqual([1.5, -2.25, 3]);
    expect(Array.from(cloud.scales)).toEqual([0.5, 0.25, 2]);
    expect(Array.from(cloud.colors).map((c) => Math.round(c * 255 * 1000) / 1000)).toEqual([255, 0, 51]);
    expect(cloud.opacities[0]).toBeCloseTo(0.8, 6);
    const h = Math.sqrt(3) / 3;
    [h, -h, 0, h].forEach((q, k) => expect(cloud.rotations[k]).toBeCloseTo(q, 6));
  });

  it('reads opacity bytes 0 and 255 as the exact 0 and 1, counted as saturated', async () => {
    const rows = [row({ rgba: [0.5, 0.5, 0.5, 0] }), row({ rgba: [0.5, 0.5, 0.5, 1] }), row()];
    const { cloud } = await decode(encodeSplat(rows));
    expect(Array.from(cloud.opacities.subarray(0, 2))).toEqual([0, 1]);
    expect(cloud.saturatedLogits).toBe(2);
  });

  it('reads a view at any byte offset (no alignment assumed)', async () => {
    const file = encodeSplat([row(), row({ position: [4, 5, 6] })]);
    const shifted = new Uint8Array(file.length + 3);
    shifted.set(file, 3);
    const { cloud } = await decode(shifted.subarray(3));
    expect(Array.from(cloud.positions)).toEqual([0.5, -1, 2, 4, 5, 6]);
  });
});

describe('.splat: content check used for detection', () => {
  it('accepts written .splat files, a single row included', () => {
    expect(looksLikeAntimatterSplat(writeSplat(parsePly(fixture('guitar-3k.ply')).cloud))).toBe(true);
    expect(looksLikeAntimatterSplat(encodeSplat([row()]))).toBe(true);
  });

  it('rejects other formats, noise, text, zeros and lengths that are not whole rows', () => {
    const multipleOf32 = (b: Uint8Array) => b.subarray(0, b.length - (b.length % 32));
    for (const ext of ['ply', 'compressed.ply', 'spz', 'v3.spz', 'sog', 'glb']) {
      expect(looksLikeAntimatterSplat(multipleOf32(fixture(`guitar-3k.${ext}`))), ext).toBe(false);
    }
    let seed = 12345;
    const noise = Uint8Array.from({ length: 32 * 64 }, () => (seed = (seed * 1103515245 + 12345) >>> 0) >>> 24);
    expect(looksLikeAntimatterSplat(noise)).toBe(false);
    const text = (s: string) => new TextEncoder().encode(s.repeat(Math.ceil(512 / s.length)).slice(0, 512));
    expect(looksLikeAntimatterSplat(text('the quick brown fox jumps over the lazy dog. '))).toBe(false);
    expect(looksLikeAntimatterSplat(text('0.125, 4.5, -3.25, 17, 0.0001, 92\n'))).toBe(false);
    expect(looksLikeAntimatterSplat(text(' '))).toBe(false);
    expect(looksLikeAntimatterSplat(new Uint8Array(32 * 16))).toBe(false);
    expect(looksLikeAntimatterSplat(new Uint8Array(32 * 16).fill(128))).toBe(false);
    expect(looksLikeAntimatterSplat(new Uint8Array(0))).toBe(false);
    const file = encodeSplat([row(), row()]);
    expect(looksLikeAntimatterSplat(file.subarray(0, 63))).toBe(false);
  });
});

describe('.splat: hostile input', () => {
  it('rejects zero bytes and lengths that are not whole rows', async () => {
    await expectCodeAsync(() => decode(new Uint8Array(0)), 'format-malformed');
    const file = encodeSplat([row(), row(), row()]);
    for (const length of [1, 31, 33, 95]) {
      const e = await expectCodeAsync(() => decode(file.subarray(0, length)), 'format-truncated');
      expect(e.message).toContain(`${length} bytes`);
    }
  });

  it('refuses more rows than maxSplats before allocating, and bad options', async () => {
    const file = encodeSplat([row(), row(), row()]);
    let made = 0;
    const counting = (m: SplatFieldMap, n: number | null) => {
      made++;
      return new SplatCloudBuilder(m, n);
    };
    await expectCodeAsync(() => readAntimatterSplat(file, counting, { maxSplats: 2 }), 'format-too-many-splats');
    expect(made).toBe(0);
    expect((await decode(file, { maxSplats: 3 })).cloud.count).toBe(3);
    await expectCodeAsync(() => decode(file, { maxSplats: 1.5 }), 'bad-option');
  });

  it('drops and counts rows with NaN or infinite values, negative scales, zero quaternions (as PLY)', async () => {
    const file = encodeSplat([
      row(),
      row({ position: [NaN, 0, 0] }),
      row({ scale: [Infinity, 1, 1] }),
      row({ scale: [0.1, -0.5, 0.1] }),
      row({ rotation: [0, 0, 0, 0] }), // bytes 128 × 4: the zero quaternion
      row({ position: [7, 8, 9] }),
    ]);
    const { cloud, declaredCount } = await decode(file);
    expect(declaredCount).toBe(6);
    expect(cloud.count).toBe(2);
    expect(Array.from(cloud.positions)).toEqual([0.5, -1, 2, 7, 8, 9]);
    expect(cloud.dropped).toEqual({ nan: 3, zeroQuaternion: 1 });
  });

  it('keeps a zero scale as the flat splat it is', async () => {
    const { cloud } = await decode(encodeSplat([row({ scale: [0, 0.5, 0.5] })]));
    expect(cloud.count).toBe(1);
    expect(cloud.scales[0]).toBeLessThan(1e-40);
  });

  it('fails as malformed when no row is usable', async () => {
    const unusable = encodeSplat([row({ position: [NaN, 0, 0] }), row({ rotation: [0, 0, 0, 0] })]);
    const e = await expectCodeAsync(() => decode(unusable), 'format-malformed');
    expect(e.message).toContain('1 non-finite, 1 zero quaternions');
  });

  it('stops when the signal is already aborted', async () => {
    const controller = new AbortController();
    controller.abort();
    await expectCodeAsync(() => decode(encodeSplat([row()]), { signal: controller.signal }), 'aborted');
  });
});
