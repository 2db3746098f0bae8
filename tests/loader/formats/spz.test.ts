import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { gzipSync } from 'fflate';
import { describe, expect, it } from 'vitest';
import { canonicalRowLayout } from '../../../src/loader/formats/canonical-row.ts';
import { readSpz } from '../../../src/loader/formats/spz.ts';
import { sniffContainer, SNIFF_BYTES } from '../../../src/loader/formats/detect.ts';
import type { FormatDecodeOptions, FormatDecodeResult } from '../../../src/loader/formats/splat-format.ts';
import { parsePly, type SplatSinkFactory } from '../../../src/loader/ply-parser.ts';
import { SH_C0, SplatCloudBuilder, type SplatCloud } from '../../../src/loader/splat-cloud.ts';
import type { UpAxis } from '../../../src/format/up-axis.ts';
import { expectCodeAsync } from '../../helpers/expect-code.ts';
import {
  gzipBomb,
  randomSplats,
  writeSpz,
  zstdRawFrame,
  zstdRleBomb,
  type SpzSplats,
  type SpzWriteOptions,
} from '../../helpers/spz-writer.ts';

/**
 * Largest error allowed per attribute, from SPZ's quantisation (nianticlabs/spz load-spz.cc packs each value to
 * the nearest step), plus float32 rounding. Rotation is the angle between the rotations, 2·acos|q₁·q₂|.
 */
const TOLERANCE = {
  /** Half a step of 12 fractional bits (the writer's choice). */
  position: 2 ** -13 + 1e-6,
  /** Alpha byte: half of 1/255. */
  opacity: 0.5 / 255 + 1e-6,
  /** Colour byte = 127.5 + 0.15·255·f_dc: half a step in f_dc, times C0 for the activated colour 0.5 + C0·f_dc. */
  color: (SH_C0 * 0.5) / (0.15 * 255) + 1e-6,
  /** Log-scale byte = 16·(ln s + 10): half of 1/16. */
  logScale: 1 / 32 + 1e-5,
  /** v3/v4 smallest three: three 9-bit magnitudes over [0, 1/√2] (error ≤ √3·½·(1/√2)/511), divided by the
   * largest component (≥ ½) for the angle on the sphere, doubled for the rotation angle. */
  rotation: (4 * Math.sqrt(3) * 0.5 * Math.SQRT1_2) / 511 + 1e-5,
  /** v2: x, y, z bytes over [−1, 1] (error ≤ √3·½/127.5), same argument, for quaternions with |w| ≥ ½. */
  rotationV2: (4 * Math.sqrt(3) * 0.5) / 127.5 + 1e-5,
  /** SH band 1 keeps 5 bits: a bucket of 8/128, plus the 1/128 rounding before bucketing. */
  sh1: 4.5 / 128 + 1e-4,
  /** Bands 2 and 3 keep 4 bits: a bucket of 16/128. */
  shRest: 8.5 / 128 + 1e-4,
} as const;

/** Saturation limits of the log-scale byte: a source beyond them decodes to the limit. */
const LOG_SCALE_RANGE = [-10, 255 / 16 - 10] as const;
/** Saturation limit of the colour byte in f_dc. */
const DC_LIMIT = 127.5 / (0.15 * 255);

const fixtures = resolve(__dirname, '../../fixtures/formats');
const fixture = (name: string): Uint8Array => new Uint8Array(readFileSync(resolve(fixtures, name)));

interface SinkLog {
  calls: number;
}

function cloudSink(log?: SinkLog): SplatSinkFactory<SplatCloud> {
  return (map, n) => {
    if (log) log.calls++;
    return new SplatCloudBuilder(map, n);
  };
}

const decode = (bytes: Uint8Array, options: FormatDecodeOptions = {}): Promise<FormatDecodeResult<SplatCloud>> =>
  readSpz(bytes, cloudSink(), options);

/** The writer's input as the PLY parser would activate it, through the same builder as the reader's. */
function expectedCloud(s: SpzSplats): SplatCloud {
  const layout = canonicalRowLayout('3dgs', s.shDegree);
  const sink = new SplatCloudBuilder(layout.map, s.count);
  const row = new Float64Array(layout.width);
  const k = layout.shRestPerChannel;
  for (let i = 0; i < s.count; i++) {
    for (let a = 0; a < 3; a++) {
      row[a] = s.positions[3 * i + a];
      row[layout.dc + a] = s.dc[3 * i + a];
      row[layout.scale + a] = s.scales[3 * i + a];
    }
    row[layout.opacity] = s.opacities[i];
    for (let a = 0; a < 4; a++) row[layout.rotation + a] = s.rotations[4 * i + a];
    for (let j = 0; j < 3 * k; j++) row[layout.shRest + j] = s.shRest?.[3 * k * i + j] ?? 0;
    sink.add(row);
  }
  return sink.build();
}

interface Errors {
  position: number;
  opacity: number;
  color: number;
  logScale: number;
  rotation: number;
  sh1: number;
  shRest: number;
  /** Components whose source lay beyond the byte's range (checked to decode to the limit instead). */
  saturated: number;
}

/** Per-attribute maximum errors of `got` against `want`, splat by splat in the same order. */
function compare(got: SplatCloud, want: SplatCloud): Errors {
  expect(got.count).toBe(want.count);
  expect(got.shDegree).toBe(want.shDegree);
  const e: Errors = { position: 0, opacity: 0, color: 0, logScale: 0, rotation: 0, sh1: 0, shRest: 0, saturated: 0 };
  const k = (got.shDegree + 1) ** 2 - 1;
  for (let i = 0; i < got.count; i++) {
    for (let a = 0; a < 3; a++) {
      const j = 3 * i + a;
      e.position = Math.max(e.position, Math.abs(got.positions[j] - want.positions[j]));
      const dc = (want.colors[j] - 0.5) / SH_C0;
      if (Math.abs(dc) > DC_LIMIT) {
        e.saturated++;
        expect(Math.abs((got.colors[j] - 0.5) / SH_C0)).toBeCloseTo(DC_LIMIT, 4);
      } else {
        e.color = Math.max(e.color, Math.abs(got.colors[j] - want.colors[j]));
      }
      const ls = Math.log(want.scales[j]);
      const clamped = Math.min(LOG_SCALE_RANGE[1], Math.max(LOG_SCALE_RANGE[0], ls));
      if (clamped !== ls) e.saturated++;
      e.logScale = Math.max(e.logScale, Math.abs(Math.log(got.scales[j]) - clamped));
    }
    e.opacity = Math.max(e.opacity, Math.abs(got.opacities[i] - want.opacities[i]));
    let dot = 0;
    for (let a = 0; a < 4; a++) dot += got.rotations[4 * i + a] * want.rotations[4 * i + a];
    e.rotation = Math.max(e.rotation, 2 * Math.acos(Math.min(1, Math.abs(dot))));
    for (let j = 0; j < 3 * k; j++) {
      const d = Math.abs(got.shRest![3 * k * i + j] - want.shRest![3 * k * i + j]);
      if (j < 9) e.sh1 = Math.max(e.sh1, d);
      else e.shRest = Math.max(e.shRest, d);
    }
  }
  return e;
}

function expectWithin(e: Errors, rotationTolerance: number = TOLERANCE.rotation): void {
  expect(e.position).toBeLessThanOrEqual(TOLERANCE.position);
  expect(e.opacity).toBeLessThanOrEqual(TOLERANCE.opacity);
  expect(e.color).toBeLessThanOrEqual(TOLERANCE.color);
  expect(e.logScale).toBeLessThanOrEqual(TOLERANCE.logScale);
  expect(e.rotation).toBeLessThanOrEqual(rotationTolerance);
  expect(e.sh1).toBeLessThanOrEqual(TOLERANCE.sh1);
  expect(e.shRest).toBeLessThanOrEqual(TOLERANCE.shRest);
}

/** Index of the first element that differs (or the shorter length), −1 when the arrays are equal. */
function firstDifference(a: Float32Array | null, b: Float32Array | null): number {
  if (a === null || b === null) return a === b ? -1 : 0;
  for (let i = 0; i < Math.min(a.length, b.length); i++) if (!Object.is(a[i], b[i])) return i;
  return a.length === b.length ? -1 : Math.min(a.length, b.length);
}

/** Random splats whose quaternions have |w| as the largest component (≥ ½ once normalised), for v2's bound. */
function wDominant(s: SpzSplats): SpzSplats {
  const rotations = Float64Array.from(s.rotations);
  for (let i = 0; i < s.count; i++) rotations[4 * i] = i % 2 === 0 ? 2 : -2; // −q is the same rotation
  return { ...s, rotations };
}

describe('SPZ fixtures (written by splat-transform 3.10.2 from the PLY sources)', () => {
  // splat-transform writes SPZ with `from: UNSPECIFIED` (no axis conversion): decoded positions equal the PLY's
  // as they are, no y/z flip, so guitar-3k.spz holds the capture's COLMAP frame (−Y up). The reader still reports
  // the format's own frame, RUB (+Y up): nothing in these files says otherwise.
  const cases = [
    { spz: 'guitar-3k.spz', ply: 'guitar-3k.ply', version: 4 },
    { spz: 'guitar-3k.v3.spz', ply: 'guitar-3k.ply', version: 3 },
    { spz: 'sh3-2k.spz', ply: 'sh3-2k.ply', version: 4 },
    { spz: 'sh3-2k.v3.spz', ply: 'sh3-2k.ply', version: 3 },
  ];
  for (const c of cases) {
    it(`${c.spz} (version ${c.version}) matches ${c.ply} splat by splat, in file order, within its steps`, async () => {
      const source = parsePly(fixture(c.ply)).cloud;
      const log: SinkLog = { calls: 0 };
      const result = await readSpz(fixture(c.spz), cloudSink(log), {});
      expect(log.calls).toBe(1);
      expect(result.format).toBe('spz');
      expect(result.kind).toBe('3dgs');
      expect(result.declaredCount).toBe(source.count);
      expect(result.shDegree).toBe(source.shDegree);
      // splat-transform stores the PLY's axes (no conversion to RUB): no record, so the guess decides, leaning to +Y.
      expect(result.upAxis).toBeNull();
      expect(result.upAxisLean).toBe('y');
      expect(result.cloud.dropped).toEqual({ nan: 0, zeroQuaternion: 0 });
      const e = compare(result.cloud, source);
      expectWithin(e);
      // guitar-3k has log scales below −10 (the byte's floor); they decode to the floor (checked in compare).
      expect(e.saturated).toBe(c.ply === 'guitar-3k.ply' ? 194 : 0);
    });
  }

  it('versions 3 and 4 of the same scene decode to identical values (same quantisation, other container)', async () => {
    for (const name of ['guitar-3k', 'sh3-2k']) {
      const v4 = (await decode(fixture(`${name}.spz`))).cloud;
      const v3 = (await decode(fixture(`${name}.v3.spz`))).cloud;
      for (const key of ['positions', 'rotations', 'scales', 'colors', 'opacities', 'shRest'] as const) {
        expect(firstDifference(v4[key], v3[key]), key).toBe(-1);
      }
    }
  });

  it('recognises both containers by content, from the sniffed prefix alone (a gzip that is not SPZ: the reader refuses it, below)', () => {
    expect(sniffContainer(fixture('guitar-3k.spz').subarray(0, SNIFF_BYTES))).toEqual({ container: 'spz-raw' });
    expect(sniffContainer(fixture('guitar-3k.spz').subarray(0, 4))).toEqual({ container: 'spz-raw' });
    expect(sniffContainer(fixture('guitar-3k.v3.spz').subarray(0, SNIFF_BYTES))).toEqual({ container: 'gzip' });
    expect(sniffContainer(fixture('guitar-3k.ply').subarray(0, SNIFF_BYTES))).toEqual({ container: 'ply' });
    expect(sniffContainer(new Uint8Array(0))).toEqual({ container: 'other' });
  });
});

describe('SPZ written by the test writer round-trips within the quantisation steps', () => {
  for (const version of [2, 3, 4]) {
    for (const degree of [0, 1, 2, 3]) {
      it(`version ${version}, SH degree ${degree}`, async () => {
        const base = randomSplats(300, degree, 10 * version + degree);
        const splats = version === 2 ? wDominant(base) : base;
        const result = await decode(writeSpz(splats, { version }));
        expect(result.shDegree).toBe(degree);
        expect(result.declaredCount).toBe(300);
        expectWithin(compare(result.cloud, expectedCloud(splats)), version === 2 ? TOLERANCE.rotationV2 : undefined);
      });
    }
  }

  it('version 2 rebuilds w ≥ 0 from x, y, z: a quaternion with w < 0 comes back as the same rotation', async () => {
    const splats = wDominant(randomSplats(2, 0, 5)); // splat 1 has w < 0
    const cloud = (await decode(writeSpz(splats, { version: 2 }))).cloud;
    expect(cloud.rotations[4]).toBeGreaterThan(0);
    expectWithin(compare(cloud, expectedCloud(splats)), TOLERANCE.rotationV2);
  });

  it("positions use the header's fractional bits and a signed 24-bit range", async () => {
    // With 8 fractional bits the range is [−2¹⁵, 2¹⁵) in steps of 1/256.
    const positions = [-32768, 32767.99, 0, 1 / 256, -1 / 256, 100.3, -0.5, 0.5, 7, -1000.001, 1000, -1999];
    const splats: SpzSplats = { ...randomSplats(4, 0, 3), positions };
    for (const version of [2, 3, 4]) {
      const cloud = (await decode(writeSpz(splats, { version, fractionalBits: 8 }))).cloud;
      expect(Array.from(cloud.positions)).toEqual(positions.map((p) => Math.fround(Math.round(p * 256) / 256)));
    }
  });

  it('reads plaintext version 3 (as splat-transform does) and version 4 in gzip (as the reference does)', async () => {
    const splats = randomSplats(50, 1, 8);
    for (const bytes of [
      writeSpz(splats, { version: 3, gzip: false }),
      gzipSync(writeSpz(splats, { version: 3, gzip: false, header: { version: 4 } })),
    ]) {
      expectWithin(compare((await decode(bytes)).cloud, expectedCloud(splats)));
    }
  });

  it('accepts the antialiased flag (it changes no layout)', async () => {
    const splats = randomSplats(10, 0, 4);
    for (const version of [3, 4]) {
      const { cloud } = await decode(writeSpz(splats, { version, antialiased: true }));
      expectWithin(compare(cloud, expectedCloud(splats)));
    }
  });

  it('reports the up axis an SPZ_ADOBE_coordinate_system record names, skipping unknown records', async () => {
    const frame = (value: number) => ({ type: 0xadbe0003, payload: new Uint8Array(Uint32Array.of(value).buffer) });
    const other = { type: 0x12340001, payload: new Uint8Array(24).fill(7) };
    const splats = randomSplats(10, 0, 6);
    // RUB, RDF, RDB, RFU, RFD (−Z up: no UpAxis), 0 (unspecified: left to the guess).
    const cases: [number, UpAxis | null][] = [
      [4, 'y'],
      [6, '-y'],
      [2, '-y'],
      [12, 'z'],
      [10, null],
      [0, null],
    ];
    for (const version of [3, 4]) {
      for (const [value, axis] of cases) {
        const result = await decode(writeSpz(splats, { version, extensions: [other, frame(value)] }));
        expect(result.upAxis).toBe(axis);
        expectWithin(compare(result.cloud, expectedCloud(splats)));
      }
      expect((await decode(writeSpz(splats, { version, extensions: [other] }))).upAxis).toBeNull();
    }
  });
});

describe('hostile SPZ input gives a typed error, quickly, before any sink is made', () => {
  const splats = randomSplats(200, 1, 99);

  /** Expects `code` and that the reader never asked for a sink (no allocation for the declared count). */
  async function rejects(bytes: Uint8Array, code: string, options: FormatDecodeOptions = {}): Promise<string> {
    const log: SinkLog = { calls: 0 };
    const start = performance.now();
    const error = await expectCodeAsync(() => readSpz(bytes, cloudSink(log), options), code);
    expect(performance.now() - start).toBeLessThan(2000);
    expect(log.calls).toBe(0);
    return error.message;
  }

  const v3 = (options: SpzWriteOptions = {}): Uint8Array => writeSpz(splats, { version: 3, ...options });
  const v4 = (options: SpzWriteOptions = {}): Uint8Array => writeSpz(splats, { version: 4, ...options });

  it('zero bytes, garbage and a gzip stream that is not SPZ', async () => {
    await rejects(new Uint8Array(0), 'format-truncated');
    await rejects(new TextEncoder().encode('hello, this is not a splat file'), 'format-unknown');
    await rejects(gzipSync(new TextEncoder().encode('a gzip stream of something else entirely')), 'format-unknown');
  });

  it('unknown versions (1, 5, 2³²−1) in either container', async () => {
    for (const version of [1, 5, 0xffffffff]) {
      for (const bytes of [v3({ header: { version } }), v4({ header: { version } })]) {
        expect(await rejects(bytes, 'format-unsupported-version')).toContain(`version ${version}`);
      }
    }
  });

  it('SH degree 4 (valid SPZ, beyond the viewer) and 5 (invalid)', async () => {
    await rejects(v3({ header: { shDegree: 4 } }), 'format-unsupported');
    await rejects(v4({ header: { shDegree: 4 } }), 'format-unsupported');
    await rejects(v3({ header: { shDegree: 5 } }), 'format-malformed');
  });

  it('flag bits other than antialiased and extensions', async () => {
    await rejects(v3({ header: { flags: 0x4 } }), 'format-unsupported');
    await rejects(v4({ header: { flags: 0x81 } }), 'format-unsupported');
  });

  it('a header declaring no splats', async () => {
    await rejects(v3({ header: { count: 0 } }), 'format-malformed');
    await rejects(v4({ header: { count: 0 } }), 'format-malformed');
  });

  it('more splats than maxSplats, and a bad maxSplats', async () => {
    expect(await rejects(v3(), 'format-too-many-splats', { maxSplats: 199 })).toContain('200');
    await rejects(v4(), 'format-too-many-splats', { maxSplats: 10 });
    await rejects(v4(), 'bad-option', { maxSplats: 0 });
  });

  it('an aborted signal', async () => {
    const controller = new AbortController();
    controller.abort();
    await rejects(v4(), 'aborted', { signal: controller.signal });
  });

  it('gzip (v2/v3) truncated inside its header, inside the deflate data and without its trailer', async () => {
    const file = v3();
    for (const length of [2, 10, 19]) await rejects(file.subarray(0, length), 'archive-corrupt');
    for (const length of [file.length >> 1, file.length - 8, file.length - 1]) {
      await rejects(file.subarray(0, length), 'archive-corrupt');
    }
  });

  it('gzip (v2/v3) whose header declares more splats than the stream holds', async () => {
    // Far more than any deflate stream of this size can inflate to: refused before inflating it.
    expect(await rejects(v3({ header: { count: 5_000_000 } }), 'format-truncated')).toMatch(/5,000,000 splats/);
    // One more than the blocks hold: found once inflated.
    expect(await rejects(v3({ header: { count: 201 } }), 'format-truncated')).toMatch(/room for 200/);
    expect(await rejects(v3({ version: 2, header: { count: 201 } }), 'format-truncated')).toMatch(/room for 200/);
  });

  it('a gzip bomb (a small header, then 256 MB of zeros) is refused from its trailer, before inflating', async () => {
    const header = writeSpz(randomSplats(1, 0, 1), { version: 3, gzip: false }).subarray(0, 16);
    // The trailer's 256 MB is far over what one splat needs (plus the extension slack): refused up front.
    await rejects(gzipBomb(header, 256 * 1024 * 1024), 'archive-corrupt');
  });

  it('plaintext legacy stream shorter than its count needs', async () => {
    const file = v3({ gzip: false });
    await rejects(file.subarray(0, 8), 'format-truncated');
    await rejects(file.subarray(0, file.length - 1), 'format-truncated');
  });

  it('version 4 truncated at every structural boundary', async () => {
    const file = v4();
    // Header (32), TOC (6 × 16), then six streams.
    const toc = new DataView(file.buffer, file.byteOffset + 32, 96);
    const ends = [1, 4, 15, 16, 31, 32, 33, 32 + 95];
    let at = 128;
    for (let s = 0; s < 6; s++) {
      ends.push(at, at + 1);
      at += Number(toc.getBigUint64(16 * s, true));
    }
    ends.push(file.length - 1);
    for (const end of ends) {
      const code = end < 4 ? 'format-unknown' : 'format-truncated';
      await rejects(file.subarray(0, end), code);
    }
  });

  it('version 4 whose fields contradict each other', async () => {
    await rejects(v4({ header: { numStreams: 5 } }), 'format-malformed');
    await rejects(v4({ header: { tocOffset: 16 } }), 'format-malformed');
    // Header count against the TOC's stream sizes.
    expect(await rejects(v4({ header: { count: 5_000_000 } }), 'format-malformed')).toMatch(/5,000,000 splats/);
    await rejects(v4({ toc: [{ uncompressed: 9 * 201 }] }), 'format-malformed');
    await rejects(v4({ trailing: new Uint8Array(3) }), 'format-malformed');
    await rejects(v4({ toc: [{ uncompressed: 2 ** 32 }] }), 'format-malformed');
  });

  it('version 4 whose header and TOC declare more splats than its streams hold', async () => {
    const n = 5_000_000;
    const lie = { count: n };
    const toc = [9, 1, 3, 3, 4, 9].map((per) => ({ uncompressed: per * n }));
    expect(await rejects(v4({ header: lie, toc }), 'format-truncated')).toMatch(/5,000,000 splats.*room for 200/);
  });

  it("version 4 with a broken zstd stream inside the file's bounds", async () => {
    const positions = zstdRawFrame(new Uint8Array(9 * 200));
    // The frame cut short, the TOC agreeing with the cut: the block runs past the stream.
    await rejects(v4({ streams: [positions.subarray(0, positions.length - 10)] }), 'archive-corrupt');
    // Not zstd at all.
    await rejects(v4({ streams: [new Uint8Array(positions.length).fill(0x55)] }), 'archive-corrupt');
    // A frame that declares the right size but holds fewer bytes.
    await rejects(v4({ streams: [zstdRawFrame(new Uint8Array(9 * 199), 9 * 200)] }), 'archive-corrupt');
  });

  it('version 4 zstd bombs stop at the stream size the count sets', async () => {
    // 8192 RLE blocks of 128 kB: 1 GB from 32 kB, undeclared and declared.
    await rejects(v4({ streams: [zstdRleBomb(8192)] }), 'archive-too-large');
    await rejects(v4({ streams: [zstdRleBomb(8192, 8192 * 128 * 1024)] }), 'archive-too-large');
    // A 2 GB window request.
    await rejects(v4({ streams: [zstdRleBomb(1, false, 31)] }), 'archive-too-large');
  });
});
