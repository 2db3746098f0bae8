import { fixture, cloudSink, matchByPosition, rotationAngle } from '../../helpers/format-fixtures.ts';
import type { SplatFieldMap } from '../../../src/loader/splat-kind.ts';
import { describe, expect, it } from 'vitest';
import { isCompressedPlyHeader, readCompressedPly } from '../../../src/loader/formats/compressed-ply.ts';
import type { FormatDecodeOptions } from '../../../src/loader/formats/splat-format.ts';
import { findHeaderEnd, parsePlyHeader } from '../../../src/loader/ply-header.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { SplatCloudBuilder, type SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { expectCodeAsync } from '../../helpers/expect-code.ts';

/**
 * Error bounds, from how splat-transform quantises (CompressedChunk.pack): each value is a fraction of its chunk's
 * [min, max] (256 splats a chunk) rounded to the nearest of 2^bits − 1 steps, so the error is at most half a step of
 * that chunk's extent (0 steps when the extent is under 1e-5: then it is stored as the minimum). `slack` covers the
 * float32 rounding of the stored bounds and of the decoded cloud, relative to the value's magnitude.
 */
const TOLERANCE = {
  /** Position x and z: 11 bits, y: 10 bits; in steps of the chunk extent. */
  positionSteps: [2047, 1023, 2047],
  /** Log-scale, same packing as position (the writer clamps the chunk's range to [−20, 20]). */
  logScaleSteps: [2047, 1023, 2047],
  /** Degree-0 colour (0.5 + C0·f_dc): 8 bits in the chunk's colour range. */
  colorSteps: 255,
  /** Opacity after sigmoid, 8 bits over [0, 1]: half of 1/255. */
  opacity: 0.5 / 255,
  /**
   * Rotation, as the angle between the rotations: smallest-three, 10 bits over [−1/√2, 1/√2], so each stored
   * component is off by ≤ √2/2046 = 6.9e-4 and the rebuilt largest (≥ 1/2) by ≤ 2.1e-3; the quaternion by ≤ 2.4e-3,
   * an angle of ≤ 4.8e-3 rad.
   */
  rotationRad: 4.8e-3,
  /** f_rest: trunc((v/8 + 0.5)·256) read back at the bin's middle, so ≤ half a bin of 8/256 while |v| < 4 − 1/32. */
  sh: 0.5 * (8 / 256),
  slack: 2e-6,
};

const decode = (bytes: Uint8Array, options: FormatDecodeOptions = {}) => readCompressedPly(bytes, cloudSink, options);

interface Errors {
  position: number;
  logScale: number;
  color: number;
  opacity: number;
  rotation: number;
  sh: number;
  /** Largest error as a fraction of its bound (≤ 1 passes). */
  worstOfBound: number;
}

/**
 * Compares a decoded cloud with its source splat by splat (through `match`), each error against its bound from the
 * chunk's extent; the extents come from the source splats that share the decoded splat's chunk, not from the file.
 */
function compare(decoded: SplatCloud, source: SplatCloud, match: Int32Array): Errors {
  const e: Errors = { position: 0, logScale: 0, color: 0, opacity: 0, rotation: 0, sh: 0, worstOfBound: 0 };
  const within = (error: number, bound: number, magnitude: number) => {
    e.worstOfBound = Math.max(e.worstOfBound, error / (bound + TOLERANCE.slack * Math.max(1, Math.abs(magnitude))));
  };
  const clampLog = (v: number) => Math.min(20, Math.max(-20, v));
  const halfStep = (extent: number, steps: number) => (extent < 1e-5 ? extent : extent / (2 * steps));
  for (let c = 0; c * 256 < decoded.count; c++) {
    const members = Array.from(match.subarray(c * 256, Math.min(decoded.count, (c + 1) * 256)));
    const extent = (values: ArrayLike<number>, stride: number, k: number, f = (v: number) => v) => {
      const v = members.map((j) => f(values[stride * j + k]));
      return Math.max(...v) - Math.min(...v);
    };
    const posBound = [0, 1, 2].map((k) => halfStep(extent(source.positions, 3, k), TOLERANCE.positionSteps[k]));
    const scaleBound = [0, 1, 2].map((k) =>
      halfStep(
        extent(source.scales, 3, k, (s) => clampLog(Math.log(s))),
        TOLERANCE.logScaleSteps[k],
      ),
    );
    const colorBound = [0, 1, 2].map((k) => halfStep(extent(source.colors, 3, k), TOLERANCE.colorSteps));
    members.forEach((j, m) => {
      const i = c * 256 + m;
      for (let k = 0; k < 3; k++) {
        const dp = Math.abs(decoded.positions[3 * i + k] - source.positions[3 * j + k]);
        e.position = Math.max(e.position, dp);
        within(dp, posBound[k], source.positions[3 * j + k]);
        const sourceLog = clampLog(Math.log(source.scales[3 * j + k]));
        const ds = Math.abs(Math.log(decoded.scales[3 * i + k]) - sourceLog);
        e.logScale = Math.max(e.logScale, ds);
        within(ds, scaleBound[k], sourceLog);
        const dc = Math.abs(decoded.colors[3 * i + k] - source.colors[3 * j + k]);
        e.color = Math.max(e.color, dc);
        within(dc, colorBound[k], 1);
      }
      const dop = Math.abs(decoded.opacities[i] - source.opacities[j]);
      e.opacity = Math.max(e.opacity, dop);
      within(dop, TOLERANCE.opacity, 1);
      const angle = rotationAngle(decoded.rotations, i, source.rotations, j);
      e.rotation = Math.max(e.rotation, angle);
      within(angle, TOLERANCE.rotationRad, 1);
      if (decoded.shRest && source.shRest) {
        const n = decoded.shRest.length / decoded.count;
        for (let k = 0; k < n; k++) {
          const dsh = Math.abs(decoded.shRest[n * i + k] - source.shRest[n * j + k]);
          e.sh = Math.max(e.sh, dsh);
          within(dsh, TOLERANCE.sh, source.shRest[n * j + k]);
        }
      }
    });
  }
  return e;
}

const headerLength = (bytes: Uint8Array): number => findHeaderEnd(bytes);

/** The file with its header text edited (the body kept byte for byte). */
function withHeader(bytes: Uint8Array, edit: (header: string) => string): Uint8Array {
  const end = headerLength(bytes);
  const header = new TextEncoder().encode(edit(new TextDecoder('latin1').decode(bytes.subarray(0, end))));
  const out = new Uint8Array(header.length + bytes.length - end);
  out.set(header);
  out.set(bytes.subarray(end), header.length);
  return out;
}

/** Decodes the file with one edit to its header text. */
const decodeEdited = (bytes: Uint8Array, from: string, to: string) =>
  decode(withHeader(bytes, (h) => h.replace(from, to)));
const expectEdited = (bytes: Uint8Array, from: string, to: string, code: string) =>
  expectCodeAsync(() => decodeEdited(bytes, from, to), code);

/** Byte offsets of the elements' data: [header end, after chunk, after vertex, after sh]. */
function boundaries(bytes: Uint8Array): number[] {
  const header = parsePlyHeader(bytes.subarray(0, headerLength(bytes)));
  const out = [header.byteLength];
  for (const e of header.elements) out.push(out[out.length - 1] + e.count * e.binaryStride!);
  return out;
}

describe('compressed PLY: splat-transform fixtures', () => {
  it.each([
    ['guitar-3k', 0],
    ['sh3-2k', 3],
  ])('decodes %s within the chunk quantisation bounds of its PLY source', async (name, degree) => {
    const source = parsePly(fixture(`${name}.ply`)).cloud;
    const result = await decode(fixture(`${name}.compressed.ply`));
    expect(result.format).toBe('compressed-ply');
    expect(result.kind).toBe('3dgs');
    expect(result.shDegree).toBe(degree);
    expect(result.declaredCount).toBe(source.count);
    expect(result.upAxis).toBeNull();
    const cloud = result.cloud;
    expect(cloud.count).toBe(source.count);
    expect(cloud.dropped).toEqual({ nan: 0, zeroQuaternion: 0 });
    // Opacity +Inf in the source (guitar) is stored as alpha 255 and read back as the exact 1.
    expect(cloud.saturatedLogits).toBe(source.saturatedLogits);
    // The writer reorders into Morton order; positions (≤ half a step of a 256-splat chunk off) find their source.
    const errors = compare(cloud, source, matchByPosition(cloud, source));
    expect(errors.worstOfBound).toBeLessThanOrEqual(1);
    if (degree === 0) expect(cloud.shRest).toBeNull();
    else expect(errors.sh).toBeGreaterThan(0);
  });

  it('keeps the PLY axes: the writer bakes nothing (decoded bounds equal the source bounds to a step)', async () => {
    for (const name of ['guitar-3k', 'sh3-2k']) {
      const source = parsePly(fixture(`${name}.ply`)).cloud;
      const { cloud } = await decode(fixture(`${name}.compressed.ply`));
      for (let k = 0; k < 3; k++) {
        const axis = (c: SplatCloud) => Array.from({ length: c.count }, (_, i) => c.positions[3 * i + k]);
        const [s, d] = [axis(source), axis(cloud)];
        const extent = Math.max(...s) - Math.min(...s);
        expect(Math.abs(Math.min(...d) - Math.min(...s))).toBeLessThan(extent / 1000);
        expect(Math.abs(Math.max(...d) - Math.max(...s))).toBeLessThan(extent / 1000);
      }
    }
  });

  it("finds the splats in the writer's Morton order (splat-transform's sortMortonColumns)", async () => {
    const { sortMortonColumns } = await import('@playcanvas/splat-transform');
    const source = parsePly(fixture('guitar-3k.ply')).cloud;
    const { cloud } = await decode(fixture('guitar-3k.compressed.ply'));
    const axis = (k: number) => Float32Array.from({ length: source.count }, (_, i) => source.positions[3 * i + k]);
    const order = Uint32Array.from({ length: source.count }, (_, i) => i);
    sortMortonColumns(axis(0), axis(1), axis(2), order);
    expect(Array.from(matchByPosition(cloud, source))).toEqual(Array.from(order));
  });

  it('identifies compressed PLY from the header alone, and not the plain PLY sources', () => {
    const header = (bytes: Uint8Array) => parsePlyHeader(bytes.subarray(0, headerLength(bytes)));
    expect(isCompressedPlyHeader(header(fixture('guitar-3k.compressed.ply')))).toBe(true);
    expect(isCompressedPlyHeader(header(fixture('sh3-2k.compressed.ply')))).toBe(true);
    expect(isCompressedPlyHeader(header(fixture('guitar-3k.ply')))).toBe(false);
    expect(isCompressedPlyHeader(header(fixture('sh3-2k.ply')))).toBe(false);
    const text = (...lines: string[]) =>
      header(new TextEncoder().encode(`ply\nformat binary_little_endian 1.0\n${lines.join('\n')}\nend_header\n`));
    // A chunk element next to an ordinary vertex element (x present, nothing packed) is not this format.
    const plain = text('element chunk 1', 'property float a', 'element vertex 1', 'property float x');
    expect(isCompressedPlyHeader(plain)).toBe(false);
    // Without packed_position it is still recognised, so reading it can say what is missing.
    const partial = text('element chunk 1', 'property float min_x', 'element vertex 1', 'property uint packed_color');
    expect(isCompressedPlyHeader(partial)).toBe(true);
    expect(isCompressedPlyHeader(text('element vertex 1', 'property uint packed_position'))).toBe(false);
  });

  it('reads Brush\'s "SplatRenderMode: 2dgs" comment (which splat-transform writes) as 2DGS, two scales', async () => {
    const mode = 'comment SplatRenderMode: 2dgs\ncomment ';
    const result = await decodeEdited(fixture('guitar-3k.compressed.ply'), 'comment ', mode);
    expect(result.kind).toBe('2dgs');
    expect(result.cloud.scaleComponents).toBe(2);
    const three = (await decode(fixture('guitar-3k.compressed.ply'))).cloud;
    expect(Array.from(result.cloud.positions)).toEqual(Array.from(three.positions));
    expect(result.cloud.scales[2]).toBe(three.scales[3]);
  });

  it('reads files without chunk colour bounds (older SuperSplat): the packed colour is the colour itself', async () => {
    // Rewrite guitar: drop min_r…max_b from each chunk record and store each splat's colour directly in 8 bits.
    const bytes = fixture('guitar-3k.compressed.ply');
    const [head, chunkEnd, vertexEnd] = boundaries(bytes);
    const chunks = (chunkEnd - head) / 72;
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const header = new TextDecoder('latin1')
      .decode(bytes.subarray(0, head))
      .replace(/property float (min|max)_[rgb]\n/g, '');
    const headerBytes = new TextEncoder().encode(header);
    const out = new Uint8Array(headerBytes.length + chunks * 48 + (vertexEnd - chunkEnd));
    const outView = new DataView(out.buffer);
    out.set(headerBytes);
    let o = headerBytes.length;
    for (let c = 0; c < chunks; c++, o += 48) out.set(bytes.subarray(head + 72 * c, head + 72 * c + 48), o);
    for (let i = 0; i < (vertexEnd - chunkEnd) / 16; i++, o += 16) {
      out.set(bytes.subarray(chunkEnd + 16 * i, chunkEnd + 16 * i + 16), o);
      const chunk = head + 72 * Math.floor(i / 256);
      const packed = view.getUint32(chunkEnd + 16 * i + 12, true);
      let recoded = packed & 255;
      for (let k = 0; k < 3; k++) {
        const t = ((packed >>> (24 - 8 * k)) & 255) / 255;
        const min = view.getFloat32(chunk + 48 + 4 * k, true),
          max = view.getFloat32(chunk + 60 + 4 * k, true);
        const colour = Math.min(1, Math.max(0, min + (max - min) * t));
        recoded |= Math.round(colour * 255) << (24 - 8 * k);
      }
      outView.setUint32(o + 12, recoded >>> 0, true);
    }
    const old = (await decode(out)).cloud;
    const current = (await decode(bytes)).cloud;
    expect(old.count).toBe(current.count);
    let worst = 0;
    for (let i = 0; i < old.colors.length; i++) {
      worst = Math.max(worst, Math.abs(old.colors[i] - Math.min(1, Math.max(0, current.colors[i]))));
    }
    // One more 8-bit rounding, over [0, 1].
    expect(worst).toBeLessThanOrEqual(0.5 / 255 + 1e-6);
    expect(Array.from(old.opacities)).toEqual(Array.from(current.opacities));
  });
});

describe('compressed PLY: hostile input', () => {
  const guitar = () => fixture('guitar-3k.compressed.ply');
  const sh3 = () => fixture('sh3-2k.compressed.ply');

  it('rejects empty, non-PLY and header-truncated bytes', async () => {
    await expectCodeAsync(() => decode(new Uint8Array(0)), 'format-malformed');
    await expectCodeAsync(() => decode(new TextEncoder().encode('not a ply file at all\n')), 'format-malformed');
    await expectCodeAsync(() => decode(guitar().subarray(0, 100)), 'format-truncated');
  });

  it('fails as truncated at every structural boundary and one byte short, before allocating', async () => {
    for (const bytes of [guitar(), sh3()]) {
      const cuts = boundaries(bytes);
      const ends = new Set<number>();
      for (let b = 0; b < cuts.length - 1; b++) {
        ends.add(cuts[b]);
        ends.add(cuts[b] + 1);
        ends.add(Math.floor((cuts[b] + cuts[b + 1]) / 2));
        ends.add(cuts[b + 1] - 1);
      }
      for (const end of ends) {
        let made = 0;
        const counting = (m: SplatFieldMap, n: number | null) => {
          made++;
          return new SplatCloudBuilder(m, n);
        };
        await expectCodeAsync(() => readCompressedPly(bytes.subarray(0, end), counting, {}), 'format-truncated');
        expect(made).toBe(0);
      }
    }
  });

  it('rejects a chunk count that does not match ceil(vertices / 256)', async () => {
    for (const chunks of [11, 13, 0]) {
      const e = await expectEdited(guitar(), 'element chunk 12', `element chunk ${chunks}`, 'format-malformed');
      expect(e.message).toContain('12 chunks');
    }
  });

  it('refuses huge declared counts from the header, before allocating', async () => {
    const huge = withHeader(guitar(), (h) =>
      h
        .replace('element chunk 12', 'element chunk 8388608')
        .replace('element vertex 3029', `element vertex ${2 ** 31}`),
    );
    const start = performance.now();
    await expectCodeAsync(() => decode(huge), 'format-too-many-splats');
    // Under the cap but beyond the bytes: truncated, still before any allocation.
    await expectCodeAsync(() => decode(huge, { maxSplats: 2 ** 31 }), 'format-truncated');
    expect(performance.now() - start).toBeLessThan(1000);
    await expectCodeAsync(() => decode(guitar(), { maxSplats: 3028 }), 'format-too-many-splats');
    expect((await decode(guitar(), { maxSplats: 3029 })).cloud.count).toBe(3029);
    await expectCodeAsync(() => decode(guitar(), { maxSplats: 0 }), 'bad-option');
  });

  it.each([
    ['packed_rotation', 'uint packed_rotation', 'uint packed_rot'],
    ['packed_color', 'uint packed_color', 'float packed_color'],
    ['packed_position', 'uint packed_position', 'int packed_position'],
    ['min_scale_y', 'float min_scale_y', 'float min_scale_q'],
    ['max_b', 'float max_b', 'float max_blue'],
    ['max_x', 'float max_x', 'double max_x'],
  ])('names a missing or mistyped property (%s)', async (name, from, to) => {
    const e = await expectEdited(guitar(), from, to, 'format-malformed');
    expect(e.message).toContain(name);
  });

  it('rejects a malformed sh element: wrong count of records or of coefficients, wrong type', async () => {
    await expectEdited(sh3(), 'element sh 2048', 'element sh 2047', 'format-malformed');
    const fewer = await expectEdited(sh3(), 'property uchar f_rest_44\n', '', 'format-malformed');
    expect(fewer.message).toContain('44 properties');
    const renamed = await expectEdited(sh3(), 'uchar f_rest_7\n', 'uchar f_rest_x\n', 'format-malformed');
    expect(renamed.message).toContain('f_rest_7');
    await expectEdited(sh3(), 'uchar f_rest_7\n', 'char f_rest_7\n', 'format-malformed');
  });

  it('rejects other encodings and a missing element', async () => {
    await expectEdited(guitar(), 'binary_little_endian', 'binary_big_endian', 'format-unsupported');
    await expectEdited(guitar(), 'binary_little_endian', 'ascii', 'format-unsupported');
    const e = await expectEdited(guitar(), 'element chunk', 'element block', 'format-malformed');
    expect(e.message).toContain('"chunk"');
  });

  it('drops and counts splats whose chunk bounds are NaN, and fails when none are left', async () => {
    const bytes = guitar().slice();
    const [head] = boundaries(bytes);
    const view = new DataView(bytes.buffer);
    view.setFloat32(head, NaN, true); // chunk 0: min_x
    const { cloud, declaredCount } = await decode(bytes);
    expect(declaredCount).toBe(3029);
    expect(cloud.count).toBe(3029 - 256);
    expect(cloud.dropped.nan).toBe(256);
    for (let c = 0; c < 12; c++) view.setFloat32(head + 72 * c + 16, NaN, true); // every chunk: max_y
    const e = await expectCodeAsync(() => decode(bytes), 'format-malformed');
    expect(e.message).toContain('3029 non-finite');
  });

  it('stops when the signal is already aborted', async () => {
    const controller = new AbortController();
    controller.abort();
    await expectCodeAsync(() => decode(guitar(), { signal: controller.signal }), 'aborted');
  });
});
