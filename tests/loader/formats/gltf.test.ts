import { rowsOnlySink } from '../../helpers/format-fixtures.ts';
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { readGltf } from '../../../src/loader/formats/gltf.ts';
import { readSpz } from '../../../src/loader/formats/spz.ts';
import type { FormatDecodeOptions } from '../../../src/loader/formats/splat-format.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { SH_C0, SplatCloudBuilder, type SplatCloud } from '../../../src/loader/splat-cloud.ts';
import type { SplatFieldMap } from '../../../src/loader/splat-kind.ts';
import { expectCodeAsync } from '../../helpers/expect-code.ts';
import { GL, GltfBuilder, meshoptEncoderReady, randomSplats, type GltfSplats } from '../../helpers/gltf-writer.ts';

/**
 * Largest allowed error per attribute. Position: absolute; scale: relative (|s/s₀ − 1|) or absolute for
 * quantised linear scales; rotation: angle in radians; colour (0.5 + C0·f_dc) and opacity: absolute;
 * SH: the largest absolute difference of the higher bands' colour over 26 view directions.
 */
const TOLERANCE = {
  // splat-transform's .glb keeps float32 for everything: positions and SH are copied (turned by a half turn
  // about Z), scale is stored as exp(log) and opacity as sigmoid(logit); measured: all 0 but rotation (1e-16).
  fixture: { position: 1e-7, scaleRelative: 1e-7, rotation: 1e-7, color: 1e-7, opacity: 1e-7, sh: 1e-7 },
  // Writer-built float32 accessors against the float64 values written: float32 rounding (measured ≤ 9e-8).
  float: { position: 2e-7, scaleRelative: 2e-7, rotation: 2e-7, color: 2e-7, opacity: 2e-7, sh: 2e-7 },
  // Normalised integers: half a quantisation step of the stored value (rotation: the angle that half a step
  // in each of the 4 components can turn, 2·√4·step/2). Measured: i8 0.012 rad, i16 5.1e-5 rad, u8 0.00196.
  i8Rotation: ((2 * 0.5) / 127) * 2,
  i16Rotation: ((2 * 0.5) / 32767) * 2,
  u8: 0.5 / 255 + 1e-7,
  u16: 0.5 / 65535 + 1e-7,
  // A node transform applied in float64 to float32 data (positions up to 10 units away), SH bands turned by a
  // numerical Wigner matrix. Measured: position 5.4e-7, rotation 1.2e-7, SH 5.5e-8.
  transformed: { position: 2e-6, scaleRelative: 2e-7, rotation: 5e-7, color: 2e-7, opacity: 2e-7, sh: 5e-7 },
  // SPZ inside glTF against readSpz of the same bytes: the same decode, held as float32 and turned about Y.
  spz: { position: 1e-7, scaleRelative: 1e-7, rotation: 2e-7, color: 2e-7, opacity: 1e-7, sh: 1e-7 },
} as const;

const FIXTURES = 'tests/fixtures/formats';
const fixture = (name: string) => new Uint8Array(readFileSync(`${FIXTURES}/${name}`));
const cloudSink = (map: SplatFieldMap, n: number | null) => new SplatCloudBuilder(map, n);
const decode = (bytes: Uint8Array, options: FormatDecodeOptions = {}) => readGltf(bytes, cloudSink, options);

// ---------------------------------------------------------------------------------------------------------------
// References and comparison, independent of the reader.

type Vec3 = [number, number, number];
type Quat = [number, number, number, number]; // w, x, y, z

/** What the comparison reads of a scene: activated values, SH rest coefficient-major [k][c]. */
interface CloudLike {
  count: number;
  shDegree: number;
  positions: ArrayLike<number>;
  scales: ArrayLike<number>;
  rotations: ArrayLike<number>;
  opacities: ArrayLike<number>;
  colors: ArrayLike<number>;
  shRest: ArrayLike<number> | null;
}

/** The scene a GltfSplats describes, activated as SplatCloud holds it (unit w-x-y-z quaternions). */
function expected(s: GltfSplats): CloudLike {
  const coefs = (s.shDegree + 1) ** 2;
  const rest = coefs - 1;
  const rotations = new Float64Array(s.count * 4);
  const colors = new Float64Array(s.count * 3);
  const shRest = rest > 0 ? new Float64Array(s.count * rest * 3) : null;
  for (let i = 0; i < s.count; i++) {
    const [x, y, z, w] = s.rotations.subarray(i * 4, i * 4 + 4);
    const n = Math.hypot(x, y, z, w);
    rotations.set([w / n, x / n, y / n, z / n], i * 4);
    for (let c = 0; c < 3; c++) colors[i * 3 + c] = 0.5 + SH_C0 * s.sh[i * coefs * 3 + c];
    if (shRest) shRest.set(s.sh.subarray(i * coefs * 3 + 3, (i + 1) * coefs * 3), i * rest * 3);
  }
  return {
    count: s.count,
    shDegree: s.shDegree,
    positions: s.positions,
    scales: s.scales,
    rotations,
    opacities: s.opacities,
    colors,
    shRest,
  };
}

/** A similarity transform x ↦ s·R·x + t (R column-major), with its quaternion. */
interface Similarity {
  r: number[];
  q: Quat;
  s: number;
  t: Vec3;
}

function rotationOf(q: Quat): number[] {
  const [w, x, y, z] = q;
  return [
    1 - 2 * (y * y + z * z),
    2 * (x * y + w * z),
    2 * (x * z - w * y),
    2 * (x * y - w * z),
    1 - 2 * (x * x + z * z),
    2 * (y * z + w * x),
    2 * (x * z + w * y),
    2 * (y * z - w * x),
    1 - 2 * (x * x + y * y),
  ];
}

const similarity = (q: Quat = [1, 0, 0, 0], s = 1, t: Vec3 = [0, 0, 0]): Similarity => ({ r: rotationOf(q), q, s, t });
const apply = (r: number[], v: Vec3): Vec3 => [
  r[0] * v[0] + r[3] * v[1] + r[6] * v[2],
  r[1] * v[0] + r[4] * v[1] + r[7] * v[2],
  r[2] * v[0] + r[5] * v[1] + r[8] * v[2],
];
const HALF_TURN_Z = similarity([0, 0, 0, 1]);
const HALF_TURN_Y = similarity([0, 0, 1, 0]);

function multiplyQ(a: Quat, b: Quat): Quat {
  return [
    a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
  ];
}

/** Angle between two rotations (either sign of either quaternion). */
function angle(a: Quat, b: Quat): number {
  const na = Math.hypot(...a),
    nb = Math.hypot(...b);
  const d = multiplyQ([a[0] / na, -a[1] / na, -a[2] / na, -a[3] / na], [b[0] / nb, b[1] / nb, b[2] / nb, b[3] / nb]);
  return 2 * Math.atan2(Math.hypot(d[1], d[2], d[3]), Math.abs(d[0]));
}

/** The higher SH bands' RGB at unit direction d, in the 3DGS / KHR_gaussian_splatting basis. */
function shColour(c: CloudLike, i: number, [x, y, z]: Vec3): Vec3 {
  const basis = [
    -0.4886025119029199 * y,
    0.4886025119029199 * z,
    -0.4886025119029199 * x,
    1.092548430592079 * x * y,
    -1.092548430592079 * y * z,
    0.31539156525252 * (2 * z * z - x * x - y * y),
    -1.092548430592079 * x * z,
    0.5462742152960395 * (x * x - y * y),
    -0.5900435899266435 * y * (3 * x * x - y * y),
    2.890611442640554 * x * y * z,
    -0.4570457994644657 * y * (4 * z * z - x * x - y * y),
    0.3731763325901154 * z * (2 * z * z - 3 * x * x - 3 * y * y),
    -0.4570457994644657 * x * (4 * z * z - x * x - y * y),
    1.445305721320277 * z * (x * x - y * y),
    -0.5900435899266435 * x * (x * x - 3 * y * y),
  ];
  const k = (c.shDegree + 1) ** 2 - 1;
  const out: Vec3 = [0, 0, 0];
  for (let j = 0; j < k; j++) for (let ch = 0; ch < 3; ch++) out[ch] += basis[j] * c.shRest![(i * k + j) * 3 + ch];
  return out;
}

/** 26 view directions: the cube's faces, edges and corners. */
const DIRECTIONS: Vec3[] = [];
for (const x of [-1, 0, 1])
  for (const y of [-1, 0, 1])
    for (const z of [-1, 0, 1]) {
      const n = Math.hypot(x, y, z);
      if (n > 0) DIRECTIONS.push([x / n, y / n, z / n]);
    }

interface Errors {
  position: number;
  scaleRelative: number;
  scaleAbsolute: number;
  rotation: number;
  color: number;
  opacity: number;
  sh: number;
}

/** Largest errors of `got` against `want` carried through `t` (got ≈ t(want)), splat by splat in order. */
function compare(got: CloudLike, want: CloudLike, t: Similarity = similarity()): Errors {
  expect(got.count).toBe(want.count);
  const e: Errors = { position: 0, scaleRelative: 0, scaleAbsolute: 0, rotation: 0, color: 0, opacity: 0, sh: 0 };
  const max = (key: keyof Errors, v: number) => {
    e[key] = Math.max(e[key], v);
  };
  for (let i = 0; i < want.count; i++) {
    const p = apply(t.r, [want.positions[i * 3], want.positions[i * 3 + 1], want.positions[i * 3 + 2]]);
    for (let a = 0; a < 3; a++) {
      max('position', Math.abs(got.positions[i * 3 + a] - (t.s * p[a] + t.t[a])));
      const s = t.s * want.scales[i * 3 + a];
      max('scaleRelative', Math.abs(got.scales[i * 3 + a] / s - 1));
      max('scaleAbsolute', Math.abs(got.scales[i * 3 + a] - s));
      max('color', Math.abs(got.colors[i * 3 + a] - want.colors[i * 3 + a]));
    }
    const q = (c: CloudLike): Quat => [
      c.rotations[i * 4],
      c.rotations[i * 4 + 1],
      c.rotations[i * 4 + 2],
      c.rotations[i * 4 + 3],
    ];
    max('rotation', angle(q(got), multiplyQ(t.q, q(want))));
    max('opacity', Math.abs(got.opacities[i] - want.opacities[i]));
    if (want.shDegree > 0) {
      // The turned scene seen from t(d) must look as the original did from d.
      for (const d of DIRECTIONS) {
        const a = shColour(got, i, apply(t.r, d)),
          b = shColour(want, i, d);
        for (let c = 0; c < 3; c++) max('sh', Math.abs(a[c] - b[c]));
      }
    }
  }
  return e;
}

function expectWithin(e: Errors, tol: Partial<Record<keyof Errors, number>>): void {
  for (const [key, limit] of Object.entries(tol) as [keyof Errors, number][]) {
    expect(e[key], `${key} error ${e[key]}`).toBeLessThanOrEqual(limit);
  }
}

const asCloud = (c: SplatCloud): CloudLike => c;

beforeAll(async () => {
  await meshoptEncoderReady;
});

// ---------------------------------------------------------------------------------------------------------------

describe('glTF reader: splat-transform fixtures', () => {
  it.each([
    ['guitar-3k', 3029, 0],
    ['sh3-2k', 2048, 3],
  ])('decodes %s.glb as its PLY source turned a half turn about Z, splat by splat', async (name, n, degree) => {
    // splat-transform writes glTF in its engine frame: it turns PLY data by 180° about Z (x, y negated), which
    // makes COLMAP's −Y-up guitar +Y up as glTF defines. Its writer keeps the PLY's splat order.
    const result = await decode(fixture(`${name}.glb`));
    const ply = parsePly(fixture(`${name}.ply`)).cloud;
    expect(result.format).toBe('gltf');
    expect(result.kind).toBe('3dgs');
    expect(result.upAxis).toBe('y');
    expect(result.declaredCount).toBe(n);
    expect(result.shDegree).toBe(degree);
    expect(result.cloud.count).toBe(n);
    expect(result.cloud.dropped).toEqual(ply.dropped);
    expectWithin(compare(result.cloud, ply, HALF_TURN_Z), TOLERANCE.fixture);
  });

  it('reads the guitar upright: its neck (the long axis) points up +Y in the .glb', async () => {
    const { cloud } = await decode(fixture('guitar-3k.glb'));
    let minY = Infinity,
      maxY = -Infinity;
    for (let i = 0; i < cloud.count; i++) {
      minY = Math.min(minY, cloud.positions[i * 3 + 1]);
      maxY = Math.max(maxY, cloud.positions[i * 3 + 1]);
    }
    expect(maxY).toBeGreaterThan(4); // the PLY's y runs from about −4.3 to 0.07
    expect(minY).toBeGreaterThan(-0.1);
  });
});

describe('glTF reader: writer-built assets', () => {
  it.each([0, 1, 2, 3])('round-trips float accessors at SH degree %i, ignoring a COLOR_0 fallback', async (degree) => {
    const s = randomSplats(64, degree, 10 + degree);
    const b = new GltfBuilder();
    b.addSplatPrimitive(s, { color0: true });
    const result = await decode(b.glb());
    expect(result.shDegree).toBe(degree);
    expectWithin(compare(result.cloud, expected(s)), TOLERANCE.float);
  });

  it('reads normalised signed-byte rotations and unsigned-byte scales and opacities within half a step', async () => {
    const s = randomSplats(200, 0, 3);
    const b = new GltfBuilder();
    b.addSplatPrimitive(s, {
      rotation: { componentType: GL.BYTE, normalized: true },
      scale: { componentType: GL.UNSIGNED_BYTE, normalized: true },
      opacity: { componentType: GL.UNSIGNED_BYTE, normalized: true },
    });
    const e = compare((await decode(b.glb())).cloud, expected(s));
    expectWithin(e, {
      position: TOLERANCE.float.position,
      rotation: TOLERANCE.i8Rotation,
      scaleAbsolute: TOLERANCE.u8,
      opacity: TOLERANCE.u8,
    });
    expect(e.opacity).toBeGreaterThan(0); // really quantised
  });

  it('reads normalised short rotations and unsigned-short scales and opacities within half a step', async () => {
    const s = randomSplats(200, 1, 4);
    const b = new GltfBuilder();
    b.addSplatPrimitive(s, {
      rotation: { componentType: GL.SHORT, normalized: true },
      scale: { componentType: GL.UNSIGNED_SHORT, normalized: true },
      opacity: { componentType: GL.UNSIGNED_SHORT, normalized: true },
    });
    const e = compare((await decode(b.glb())).cloud, expected(s));
    expectWithin(e, {
      rotation: TOLERANCE.i16Rotation,
      scaleAbsolute: TOLERANCE.u16,
      opacity: TOLERANCE.u16,
      sh: TOLERANCE.float.sh,
    });
  });

  it.each([GL.UNSIGNED_BYTE, GL.UNSIGNED_SHORT])('reads un-normalised integer scales (type %i) as is', async (type) => {
    const s = randomSplats(50, 0, 5);
    for (let i = 0; i < s.scales.length; i++) s.scales[i] = 1 + ((i * 37) % 200);
    const b = new GltfBuilder();
    b.addSplatPrimitive(s, { scale: { componentType: type } });
    expectWithin(compare((await decode(b.glb())).cloud, expected(s)), { scaleRelative: 1e-7 });
  });

  it('honours byteStride and accessor byteOffset (padded, offset views)', async () => {
    const s = randomSplats(40, 2, 6);
    const b = new GltfBuilder();
    const padded = { padding: 8, offset: 12 };
    b.addSplatPrimitive(s, {
      position: padded,
      rotation: { padding: 4, offset: 4 },
      scale: padded,
      opacity: { componentType: GL.UNSIGNED_BYTE, normalized: true, padding: 3, offset: 1 },
      sh: { padding: 4 },
    });
    const view = b.json.bufferViews[b.json.accessors[0].bufferView!];
    expect(view.byteStride).toBe(20);
    expectWithin(compare((await decode(b.glb())).cloud, expected(s)), { ...TOLERANCE.float, opacity: TOLERANCE.u8 });
  });

  it('reads buffers from base64 data: URIs and from external files through options.resolve', async () => {
    const s = randomSplats(30, 1, 7);
    const b = new GltfBuilder();
    b.addSplatPrimitive(s);
    const embedded = b.gltf('data-uri');
    expectWithin(compare((await decode(embedded.json)).cloud, expected(s)), TOLERANCE.float);
    const external = b.gltf('external', 'splat%20data.bin');
    const asked: string[] = [];
    const resolve = async (uri: string) => {
      asked.push(uri);
      const file = external.files.get(uri);
      if (!file) throw new Error(`404 ${uri}`);
      return file;
    };
    expectWithin(compare((await decode(external.json, { resolve })).cloud, expected(s)), TOLERANCE.float);
    expect(asked).toEqual(['splat%20data.bin']); // the URI as the file writes it, fetched once
  });

  it('reads a sparse accessor: base values with some elements replaced', async () => {
    const s = randomSplats(20, 0, 8);
    const b = new GltfBuilder();
    b.addSplatPrimitive(s);
    const replaced = [2, 5, 17];
    const indices = new Uint8Array(new Uint16Array(replaced).buffer);
    const values = new Float32Array([9, 8, 7, 6, 5, 4, 3, 2, 1]);
    b.json.accessors[0].sparse = {
      count: 3,
      indices: { bufferView: b.addView(indices), componentType: GL.UNSIGNED_SHORT },
      values: { bufferView: b.addView(new Uint8Array(values.buffer)) },
    };
    replaced.forEach((i, k) => s.positions.set(values.subarray(k * 3, k * 3 + 3), i * 3));
    expectWithin(compare((await decode(b.glb())).cloud, expected(s)), TOLERANCE.float);
  });

  it('reads KHR_mesh_quantization positions (normalised shorts) only when the file uses that extension', async () => {
    const s = randomSplats(20, 0, 9);
    for (let i = 0; i < s.positions.length; i++) s.positions[i] /= 2; // within ±1
    const b = new GltfBuilder();
    b.addSplatPrimitive(s, { position: { componentType: GL.SHORT, normalized: true } });
    await expectCodeAsync(() => decode(b.glb()), 'format-malformed');
    b.useExtension('KHR_mesh_quantization', true);
    expectWithin(compare((await decode(b.glb())).cloud, expected(s)), { position: 0.5 / 32767 + 1e-7 });
  });

  it('decodes EXT_meshopt_compression buffer views (fallback buffer without data) exactly', async () => {
    const s = randomSplats(300, 3, 11);
    const b = new GltfBuilder();
    const meshopt = { meshopt: true };
    b.addSplatPrimitive(s, { position: meshopt, rotation: meshopt, scale: meshopt, opacity: meshopt, sh: meshopt });
    expect(b.json.extensionsRequired).toContain('EXT_meshopt_compression');
    expectWithin(compare((await decode(b.glb())).cloud, expected(s)), TOLERANCE.float);
  });
});

describe('glTF reader: the activated fast path', () => {
  // The sink's addActivated (untransformed primitives, tightly packed SH) must keep, drop and count splats as
  // the row path does, and store the same float32 values: a faulty splat every few rows exercises each rule.
  it.each([0, 3])("gives the row path's scene at SH degree %i, faults included", async (degree) => {
    const s = randomSplats(400, degree, 40 + degree);
    const coefs = (degree + 1) ** 2;
    for (let i = 0; i < s.count; i++) {
      if (i % 17 === 1) s.opacities[i] = 0; // saturated: kept, counted
      if (i % 19 === 2) s.opacities[i] = 1;
      if (i % 23 === 3) s.scales[i * 3 + 1] = 0; // a degenerate axis: logScale's floor
      if (i % 29 === 4) s.rotations.fill(0, i * 4, i * 4 + 4); // dropped: zero quaternion
      if (i % 31 === 5) s.positions[i * 3 + 2] = Number.NaN; // dropped: NaN
      if (degree > 0 && i % 37 === 6) s.sh[i * coefs * 3 + 3 + ((i * 7) % (coefs * 3 - 3))] = Number.POSITIVE_INFINITY;
      if (i % 41 === 7) s.scales[i * 3] = 1e39; // past float32: Infinity in the accessor, dropped
    }
    const b = new GltfBuilder();
    const meshopt = { meshopt: true };
    b.addSplatPrimitive(s, {
      rotation: meshopt,
      scale: meshopt,
      sh: degree > 0 ? meshopt : {},
      opacity: { componentType: GL.UNSIGNED_SHORT, normalized: true },
    });
    const bytes = b.glb();
    const fast = (await decode(bytes)).cloud;
    const rows = (await readGltf(bytes, rowsOnlySink, {})).cloud;
    expect(fast.dropped).toEqual(rows.dropped);
    expect(fast.dropped.nan).toBeGreaterThan(0);
    expect(fast.dropped.zeroQuaternion).toBeGreaterThan(0);
    expect(fast.saturatedLogits).toBe(rows.saturatedLogits);
    expect(fast.saturatedLogits).toBeGreaterThan(0);
    expect(fast.count).toBe(rows.count);
    for (const key of ['positions', 'rotations', 'colors', 'opacities'] as const) {
      expect(fast[key], key).toEqual(rows[key]);
    }
    // exp(log(s)) in float64 rounds back to the float32 s: a relative 2^-24 at most.
    for (let j = 0; j < fast.scales.length; j++) {
      expect(Math.abs(fast.scales[j] - rows.scales[j])).toBeLessThanOrEqual(rows.scales[j] * 2 ** -23);
    }
    expect(fast.shRest).toEqual(rows.shRest);
  });
});

describe('glTF reader: node transforms', () => {
  it('applies a node translation and uniform scale to positions and scales', async () => {
    const s = randomSplats(50, 2, 12);
    const b = new GltfBuilder();
    const mesh = b.addSplatPrimitive(s);
    b.scene([b.addNode({ mesh, translation: [1, -2, 3], scale: [2.5, 2.5, 2.5] })]);
    const { cloud } = await decode(b.glb());
    expectWithin(compare(cloud, expected(s), similarity(undefined, 2.5, [1, -2, 3])), TOLERANCE.transformed);
  });

  it('applies a hierarchy (parent translation, child rotation and scale), turning SH degree 3 with it', async () => {
    const s = randomSplats(60, 3, 13);
    const b = new GltfBuilder();
    const mesh = b.addSplatPrimitive(s);
    const h = Math.sqrt(1 / 3) * Math.sin(1.1);
    const q: Quat = [Math.cos(1.1), h, -h, h]; // 2.2 rad about (1, −1, 1)
    const child = b.addNode({ mesh, rotation: [q[1], q[2], q[3], q[0]], scale: [0.5, 0.5, 0.5] });
    b.scene([b.addNode({ translation: [0, 10, 0], children: [child] })]);
    const { cloud } = await decode(b.glb());
    const e = compare(cloud, expected(s), similarity(q, 0.5, [0, 10, 0]));
    expectWithin(e, TOLERANCE.transformed);
    // Without turning the bands the higher-order colour would be off by far more.
    const move = similarity(q, 0.5, [0, 10, 0]);
    const unturned = compare({ ...asCloud(cloud), shRest: expected(s).shRest }, expected(s), move);
    expect(unturned.sh).toBeGreaterThan(0.05);
  });

  it('reads a node matrix as the same transform as its TRS', async () => {
    const s = randomSplats(30, 1, 14);
    const q: Quat = [Math.cos(0.4), 0, Math.sin(0.4), 0];
    const r = rotationOf(q);
    const b = new GltfBuilder();
    const mesh = b.addSplatPrimitive(s);
    const k = 3;
    const matrix = [...r.slice(0, 3), 0, ...r.slice(3, 6), 0, ...r.slice(6, 9), 0, 4, 5, 6, 1].map((v, i) =>
      i < 12 && i % 4 < 3 ? v * k : v,
    );
    b.scene([b.addNode({ mesh, matrix })]);
    const { cloud } = await decode(b.glb());
    expectWithin(compare(cloud, expected(s), similarity(q, 3, [4, 5, 6])), TOLERANCE.transformed);
  });

  it.each([
    ['non-uniform scale', { scale: [1, 2, 1] }],
    ['mirroring', { scale: [-1, 1, 1] }],
    ['shear', { matrix: [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] }],
    ['projective matrix', { matrix: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] }],
  ])('refuses a node with %s as format-unsupported', async (_what, node) => {
    const b = new GltfBuilder();
    const mesh = b.addSplatPrimitive(randomSplats(5, 1, 15));
    b.scene([b.addNode({ mesh, ...node })]);
    await expectCodeAsync(() => decode(b.glb()), 'format-unsupported');
  });
});

describe('glTF reader: several primitives', () => {
  it('concatenates primitives, meshes and instances in document order at the lowest common SH degree', async () => {
    const a = randomSplats(10, 3, 16),
      c = randomSplats(7, 1, 17),
      d = randomSplats(5, 2, 18);
    const b = new GltfBuilder();
    const m0 = b.addSplatPrimitive(a);
    b.addSplatPrimitive(c, {}, m0); // second primitive of mesh 0
    const m1 = b.addSplatPrimitive(d);
    b.json.meshes.push({ primitives: [{ attributes: { POSITION: 0 }, mode: 4 }] }); // a triangle mesh: skipped
    b.scene([
      b.addNode({ mesh: m0 }),
      b.addNode({ mesh: m1, translation: [5, 0, 0] }),
      b.addNode({ mesh: m1 }),
      b.addNode({ mesh: 2 }),
    ]);
    const result = await decode(b.glb());
    expect(result.shDegree).toBe(1);
    expect(result.declaredCount).toBe(10 + 7 + 5 + 5);
    // Expected: each part cut to degree 1, in order a, c, d moved, d.
    const cut = (s: GltfSplats): GltfSplats => {
      const coefs = (s.shDegree + 1) ** 2;
      const sh = new Float64Array(s.count * 12);
      for (let i = 0; i < s.count; i++) sh.set(s.sh.subarray(i * coefs * 3, i * coefs * 3 + 12), i * 12);
      return { ...s, shDegree: 1, sh };
    };
    const slice = (c0: CloudLike, from: number, n: number): CloudLike => ({
      count: n,
      shDegree: c0.shDegree,
      positions: Array.from(c0.positions).slice(from * 3, (from + n) * 3),
      scales: Array.from(c0.scales).slice(from * 3, (from + n) * 3),
      rotations: Array.from(c0.rotations).slice(from * 4, (from + n) * 4),
      opacities: Array.from(c0.opacities).slice(from, from + n),
      colors: Array.from(c0.colors).slice(from * 3, (from + n) * 3),
      shRest: Array.from(c0.shRest!).slice(from * 9, (from + n) * 9),
    });
    const got = result.cloud;
    expectWithin(compare(slice(got, 0, 10), expected(cut(a))), TOLERANCE.float);
    expectWithin(compare(slice(got, 10, 7), expected(c)), TOLERANCE.float);
    const moved = similarity(undefined, 1, [5, 0, 0]);
    expectWithin(compare(slice(got, 17, 5), expected(cut(d)), moved), TOLERANCE.transformed);
    expectWithin(compare(slice(got, 22, 5), expected(cut(d))), TOLERANCE.float);
  });
});

describe('glTF reader: KHR_gaussian_splatting_compression_spz_2', () => {
  it.each(['KHR_gaussian_splatting_compression_spz_2', 'KHR_gaussian_splatting_compression_spz'])(
    "decodes a buffer view holding an SPZ file (%s), turned from SPZ's RUB to glTF's LUF",
    async (name) => {
      const spz = fixture('sh3-2k.v3.spz');
      const reference = (await readSpz(spz, cloudSink, {})).cloud;
      const b = new GltfBuilder();
      b.addSpzPrimitive(spz, 2048, undefined, name);
      const result = await decode(b.glb());
      expect(result.shDegree).toBe(3);
      expect(result.declaredCount).toBe(2048);
      // The draft requires unpacking SPZ to LUF: x and z negated, a half turn about Y.
      expectWithin(compare(result.cloud, reference, HALF_TURN_Y), TOLERANCE.spz);
    },
  );

  it('mixes an SPZ primitive with an accessor primitive under one node transform', async () => {
    const spz = fixture('sh3-2k.v3.spz');
    const reference = (await readSpz(spz, cloudSink, {})).cloud;
    const s = randomSplats(9, 3, 19);
    const b = new GltfBuilder();
    const mesh = b.addSpzPrimitive(spz, 2048);
    b.addSplatPrimitive(s, {}, mesh);
    b.scene([b.addNode({ mesh, translation: [0, 1, 0] })]);
    const { cloud, shDegree } = await decode(b.glb());
    expect(shDegree).toBe(3);
    expect(cloud.count).toBe(2048 + 9);
    const head: CloudLike = {
      ...asCloud(cloud),
      count: 2048,
    };
    const move = similarity([0, 0, 1, 0], 1, [0, 1, 0]);
    expectWithin(compare(head, reference, move), TOLERANCE.spz);
  });

  it("refuses SPZ data that does not decode, with the SPZ reader's code and the primitive named", async () => {
    const b = new GltfBuilder();
    b.addSpzPrimitive(new Uint8Array(64).fill(7), 10);
    const e = await expectCodeAsync(() => decode(b.glb()), 'format-unknown');
    expect(e.message).toMatch(/^glTF: meshes\[0\]\.primitives\[0\]'s SPZ data/);
  });

  it('refuses an SPZ primitive whose accessors declare another splat count', async () => {
    const b = new GltfBuilder();
    b.addSpzPrimitive(fixture('sh3-2k.v3.spz'), 2000);
    await expectCodeAsync(() => decode(b.glb()), 'format-malformed');
  });
});

// ---------------------------------------------------------------------------------------------------------------

/** A small valid asset for the hostile cases to break. */
function small(): GltfBuilder {
  const b = new GltfBuilder();
  b.addSplatPrimitive(randomSplats(16, 1, 20));
  return b.scene();
}

/** Expects `code` within a second (no large allocation, no hang). */
async function expectQuickly(bytes: Uint8Array, code: string, options: FormatDecodeOptions = {}) {
  const start = performance.now();
  const e = await expectCodeAsync(() => decode(bytes, options), code);
  expect(performance.now() - start).toBeLessThan(1000);
  return e;
}

describe('glTF reader: hostile files', () => {
  it('refuses zero bytes and a GLB cut at every structural boundary as format-truncated', async () => {
    const glb = small().glb();
    const jsonEnd = 20 + new DataView(glb.buffer).getUint32(12, true);
    const cuts = [
      0,
      1,
      3,
      4,
      8,
      11,
      12,
      16,
      19,
      20,
      21,
      jsonEnd - 1,
      jsonEnd,
      jsonEnd + 4,
      jsonEnd + 8,
      jsonEnd + 9,
      Math.floor((jsonEnd + glb.length) / 2),
      glb.length - 1,
    ];
    for (const cut of cuts) await expectQuickly(glb.subarray(0, cut), 'format-truncated');
  });

  it('refuses a JSON chunk length past the end of the file as format-truncated', async () => {
    await expectQuickly(small().glb({ jsonChunkLength: 0x7ffffff0 }), 'format-truncated');
  });

  it('refuses a BIN chunk shorter than the buffer its views use as format-truncated', async () => {
    const b = small();
    const e = await expectQuickly(b.glb({ binChunkBytes: b.json.buffers[0].byteLength - 100 }), 'format-truncated');
    expect(e.message).toContain('buffers[0]');
  });

  it('refuses a buffer view past its buffer and an accessor past its view as format-malformed', async () => {
    const b = small();
    b.json.bufferViews[1].byteLength += 64;
    b.json.bufferViews[1].byteOffset! += b.json.buffers[0].byteLength;
    await expectQuickly(b.glb(), 'format-malformed');
    const c = small();
    c.json.accessors[0].byteOffset = 4;
    const e = await expectQuickly(c.glb(), 'format-malformed');
    expect(e.message).toContain('needs bytes 4–');
  });

  it('refuses attributes whose counts differ as format-malformed', async () => {
    const b = small();
    b.json.accessors[3].count -= 1; // OPACITY
    const e = await expectQuickly(b.glb(), 'format-malformed');
    expect(e.message).toContain('15 elements but POSITION has 16');
  });

  it('refuses more splats than maxSplats before reading them, also where no bytes back the count', async () => {
    await expectQuickly(fixture('guitar-3k.glb'), 'format-too-many-splats', { maxSplats: 3000 });
    const b = new GltfBuilder();
    b.addSpzPrimitive(new Uint8Array(4), 1);
    b.json.meshes[0].primitives[0].extensions = {
      KHR_gaussian_splatting: { kernel: 'ellipse', colorSpace: 'srgb_rec709_display' },
    };
    for (const a of b.json.accessors) a.count = 4_000_000_000; // placeholders: no buffer view, all zeros
    // Outside the SPZ extension, a POSITION that no bytes back is refused as such, before any count is allocated.
    await expectQuickly(b.glb(), 'format-malformed');
  });

  it('refuses a required extension it does not implement as format-unsupported, naming it', async () => {
    const b = small();
    b.useExtension('KHR_draco_mesh_compression', true);
    b.useExtension('EXT_future_splats', true);
    const e = await expectQuickly(b.glb(), 'format-unsupported');
    expect(e.message).toContain('KHR_draco_mesh_compression, EXT_future_splats');
  });

  it('refuses bad JSON, non-UTF-8 text, garbage and a non-object document as format-malformed', async () => {
    const enc = (t: string) => new TextEncoder().encode(t);
    await expectQuickly(enc('{"asset": {"version": "2.0"'), 'format-malformed');
    await expectQuickly(small().glb({ jsonText: '{"asset": [' }), 'format-malformed');
    await expectQuickly(Uint8Array.of(0x7b, 0xff, 0xfe, 0x7d), 'format-malformed');
    await expectQuickly(
      Uint8Array.from({ length: 256 }, (_, i) => (i * 97) & 0xff),
      'format-malformed',
    );
    await expectQuickly(enc('[1, 2]'), 'format-malformed');
    await expectQuickly(enc('{"meshes": []}'), 'format-malformed'); // no asset
  });

  it('refuses other glTF and GLB versions as format-unsupported-version', async () => {
    await expectQuickly(small().glb({ version: 1 }), 'format-unsupported-version');
    const b = small();
    b.json.asset.version = '3.0';
    await expectQuickly(b.glb(), 'format-unsupported-version');
    const c = small();
    c.json.asset.minVersion = '2.1';
    await expectQuickly(c.glb(), 'format-unsupported-version');
  });

  it("refuses splat primitives that break the extension's rules", async () => {
    const primitive = (b: GltfBuilder) => b.json.meshes[0].primitives[0];
    const attrs = (b: GltfBuilder) => primitive(b).attributes;
    const KHR = 'KHR_gaussian_splatting:';
    const cases: [string, (b: GltfBuilder) => void, string][] = [
      [
        'triangles mode',
        (b) => {
          primitive(b).mode = 4;
        },
        'format-malformed',
      ],
      [
        'no mode (TRIANGLES by default)',
        (b) => {
          delete primitive(b).mode;
        },
        'format-malformed',
      ],
      [
        'linear colour space',
        (b) => {
          primitive(b).extensions!.KHR_gaussian_splatting.colorSpace = 'lin_rec709_display';
        },
        'format-unsupported',
      ],
      [
        'a missing SCALE',
        (b) => {
          delete attrs(b)[`${KHR}SCALE`];
        },
        'format-malformed',
      ],
      [
        'a missing degree-0 SH',
        (b) => {
          delete attrs(b)[`${KHR}SH_DEGREE_0_COEF_0`];
        },
        'format-malformed',
      ],
      [
        'a partial SH degree',
        (b) => {
          delete attrs(b)[`${KHR}SH_DEGREE_1_COEF_2`];
        },
        'format-malformed',
      ],
      [
        'SH degree 4',
        (b) => {
          attrs(b)[`${KHR}SH_DEGREE_4_COEF_0`] = 4;
        },
        'format-unsupported',
      ],
      [
        'a VEC3 rotation',
        (b) => {
          b.json.accessors[1].type = 'VEC3';
        },
        'format-malformed',
      ],
      [
        'signed-byte scales',
        (b) => {
          b.json.accessors[2].componentType = GL.BYTE;
        },
        'format-malformed',
      ],
      [
        'an accessor index out of range',
        (b) => {
          attrs(b).POSITION = 99;
        },
        'format-malformed',
      ],
      [
        'a negative count',
        (b) => {
          b.json.accessors[0].count = -1;
        },
        'format-malformed',
      ],
      [
        'a node cycle',
        (b) => {
          b.json.nodes[0].children = [0];
        },
        'format-malformed',
      ],
      [
        'no splat primitive in the scene',
        (b) => {
          delete b.json.nodes[0].mesh;
        },
        'format-unsupported',
      ],
      [
        'a sparse index out of range',
        (b) => {
          b.json.accessors[0].sparse = {
            count: 1,
            indices: { bufferView: b.addView(Uint8Array.of(200, 0, 0, 0)), componentType: GL.UNSIGNED_BYTE },
            values: { bufferView: b.addView(new Uint8Array(12)) },
          };
        },
        'format-malformed',
      ],
    ];
    for (const [what, breakIt, code] of cases) {
      const b = small();
      breakIt(b);
      const e = await expectCodeAsync(() => decode(b.glb()), code).catch((err: unknown) => {
        throw new Error(`${what}: ${String(err)}`);
      });
      expect(e.message, what).toMatch(/^glTF: /);
    }
  });

  it('refuses missing, failing and short external buffers', async () => {
    const b = small();
    const { json, files } = b.gltf('external');
    await expectQuickly(json, 'format-missing-resource');
    await expectQuickly(json, 'format-missing-resource', {
      resolve: async () => {
        throw new Error('HTTP 404');
      },
    });
    const short = files.get('splats.bin')!.subarray(0, 100);
    await expectQuickly(json, 'format-truncated', { resolve: async () => short });
    const embedded = b.gltf('data-uri');
    const text = new TextDecoder().decode(embedded.json).replace(/base64,([A-Za-z0-9+/]{40})[^"]*"/, 'base64,$1"');
    await expectQuickly(new TextEncoder().encode(text), 'format-truncated');
  });

  it('refuses corrupt and over-expanding meshopt streams without allocating what they claim', async () => {
    const b = new GltfBuilder();
    b.addSplatPrimitive(randomSplats(64, 0, 21), { position: { meshopt: true } });
    b.scene();
    const ext = b.json.bufferViews[0].extensions!.EXT_meshopt_compression;
    const corrupt = b.glb();
    const binStart = 20 + new DataView(corrupt.buffer).getUint32(12, true) + 8;
    corrupt[binStart + (ext.byteOffset as number)] = 0x00; // the stream's header byte
    await expectQuickly(corrupt, 'archive-corrupt');
    // 10 M elements of 12 bytes from a few hundred compressed bytes.
    ext.count = 10_000_000;
    b.json.bufferViews[0].byteLength = 120_000_000;
    b.json.buffers[1].byteLength = 120_000_000;
    await expectQuickly(b.glb(), 'archive-corrupt');
    ext.count = 100_000_000;
    b.json.bufferViews[0].byteLength = 1_200_000_000;
    b.json.buffers[1].byteLength = 1_200_000_000;
    await expectQuickly(b.glb(), 'format-too-many-splats');
  });

  it('checks its options and its abort signal', async () => {
    await expectCodeAsync(() => decode(small().glb(), { maxSplats: 0 }), 'bad-option');
    const controller = new AbortController();
    controller.abort();
    await expectCodeAsync(() => decode(small().glb(), { signal: controller.signal }), 'aborted');
  });
});
