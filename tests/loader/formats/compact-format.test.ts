import { rowsOnlySink } from '../../helpers/format-fixtures.ts';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { MeshoptDecoder } from 'meshoptimizer/decoder';
import { beforeAll, describe, expect, it } from 'vitest';
import { canonicalRowLayout, logit, type CanonicalRowLayout } from '../../../src/loader/formats/canonical-row.ts';
import {
  COMPACT_PRESETS,
  COMPACT_QUALITIES,
  encodeCompactGltf,
  prepareCompactWriter,
  writeCompactGltf,
  type CompactEncoding,
  type CompactQuality,
} from '../../../src/loader/formats/compact-writer.ts';
import {
  RELIGHT_MATERIAL_ATTRIBUTES,
  RELIGHT_MATERIAL_EXTENSION,
  checkRelightMaterial,
  planRelightMaterial,
  type MaterialAccessor,
  type RelightMaterialAccessors,
} from '../../../src/loader/formats/gltf-relight-material.ts';
import { readGltf } from '../../../src/loader/formats/gltf.ts';
import { mortonCodes } from '../../../src/loader/morton-reorder.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { SH_C0, SplatCloudBuilder, type SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { SCENES, encodePly } from '../../../scripts/scenes/index.ts';
import { expectCode, expectCodeAsync } from '../../helpers/expect-code.ts';
import { baseColor } from '../../render/cpu-reference/sh.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../../helpers/ply-writer.ts';

/**
 * Largest error allowed per attribute and preset, from the quantisation docs/COMPACT-FORMAT.md states (plus float32
 * slack): position as a fraction of the bounding box's largest side (half a grid step, the step being at most
 * extent·2^−bits); rotation as the angle between the rotations in degrees (K-bit smallest three: each component
 * within half a step of (1/√2)/(2^(K−1)−1) plus half an int16 step, the largest within 3× that, the angle within
 * 2·√12 times it); scale relative (a K-bit mantissa, 2^−K); opacity and material absolute (half a step); colour
 * the activated 0.5 + C0·f_dc (half a grid step of f_dc, times C0); SH rest absolute (half a grid step).
 */
const quatAngleDeg = (bits: number): number => {
  const component = Math.SQRT1_2 / (2 ** (bits - 1) - 1) / 2 + 0.5 / 32767;
  return (2 * Math.sqrt(12) * component * 180) / Math.PI;
};
interface Bounds {
  position: number;
  rotationDeg: number;
  scale: number;
  opacity: number;
  color: number;
  shRest: number;
  unit: number;
  albedo: number;
}
const TOLERANCE: Readonly<Record<CompactQuality, Bounds>> = {
  high: {
    position: 2 ** -19,
    rotationDeg: quatAngleDeg(14),
    scale: 2 ** -10,
    opacity: 0.5 / 65535 + 1e-7,
    color: SH_C0 * 2 ** -11 + 1e-6,
    shRest: 2 ** -9 + 1e-6,
    unit: 0.5 / 65535 + 1e-7,
    albedo: 0.5 / 255 + 1e-7,
  },
  medium: {
    position: 2 ** -17,
    rotationDeg: quatAngleDeg(12),
    scale: 2 ** -8,
    opacity: 0.5 / 255 + 1e-7,
    color: SH_C0 * 2 ** -9 + 1e-6,
    shRest: 2 ** -6 + 1e-6,
    unit: 0.5 / 255 + 1e-7,
    albedo: 0.5 / 255 + 1e-7,
  },
  low: {
    position: 2 ** -15,
    rotationDeg: quatAngleDeg(10),
    scale: 2 ** -6,
    opacity: 0.5 / 255 + 1e-7,
    color: SH_C0 * 2 ** -8 + 1e-6,
    shRest: 2 ** -5 + 1e-6,
    unit: 0.5 / 255 + 1e-7,
    albedo: 0.5 / 255 + 1e-7,
  },
};

const KHR = 'KHR_gaussian_splatting';
const fixture = (name: string) => new Uint8Array(readFileSync(resolve(__dirname, '../../fixtures/formats', name)));

// ---------------------------------------------------------------------------------------------------------------
// A direct decoder: the GLB's JSON and BIN, meshopt on each view, accessors read as typed arrays.

interface Glb {
  // biome-ignore lint/suspicious/noExplicitAny: the test walks the file's JSON as written, whatever it holds
  readonly json: { [key: string]: any };
  readonly bin: Uint8Array;
}

function parseGlb(bytes: Uint8Array): Glb {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  expect(view.getUint32(0, true)).toBe(0x46546c67);
  expect(view.getUint32(8, true)).toBe(bytes.length);
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binLength = view.getUint32(20 + jsonLength, true);
  return { json, bin: bytes.subarray(28 + jsonLength, 28 + jsonLength + binLength) };
}

/** Accessor values of `semantic`, normalised integers mapped to [0, 1] or [−1, 1], `components` per splat. */
// biome-ignore lint/suspicious/noExplicitAny: the accessor is the file's JSON object
function readAttribute(glb: Glb, semantic: string): { values: Float64Array; components: number; accessor: any } {
  const { json, bin } = glb;
  const accessor = json.accessors[json.meshes[0].primitives[0].attributes[semantic]];
  const bufferView = json.bufferViews[accessor.bufferView];
  const ext = bufferView.extensions.EXT_meshopt_compression;
  const raw = new Uint8Array(bufferView.byteLength);
  const source = bin.subarray(ext.byteOffset, ext.byteOffset + ext.byteLength);
  MeshoptDecoder.decodeGltfBuffer(raw, ext.count, ext.byteStride, source, ext.mode, ext.filter);
  const components = { SCALAR: 1, VEC3: 3, VEC4: 4 }[accessor.type as string]!;
  const stride = bufferView.byteStride;
  const dv = new DataView(raw.buffer);
  const values = new Float64Array(accessor.count * components);
  for (let i = 0; i < accessor.count; i++) {
    for (let c = 0; c < components; c++) {
      const at = i * stride + (accessor.byteOffset ?? 0);
      values[i * components + c] = {
        5126: () => dv.getFloat32(at + c * 4, true),
        5122: () => Math.max(dv.getInt16(at + c * 2, true) / 32767, -1),
        5121: () => dv.getUint8(at + c) / 255,
        5123: () => dv.getUint16(at + c * 2, true) / 65535,
      }[accessor.componentType as number]!();
    }
  }
  return { values, components, accessor };
}

// The test's own decode of the material attributes (the reader decodes them with its other attributes in gltf.ts).
/** Every splat's material as plain arrays of values in [0, 1]: ALBEDO 3 per splat, the others 1. */
interface RelightMaterialValues {
  readonly albedo: ArrayLike<number>;
  readonly reflectance: ArrayLike<number>;
  readonly roughness: ArrayLike<number>;
}

/** Reads checked material attributes once into float arrays, so the per-row fill is plain array reads. */
function readRelightMaterial(accessors: RelightMaterialAccessors): RelightMaterialValues {
  const read = (accessor: MaterialAccessor): Float32Array => {
    const out = new Float32Array(accessor.count * accessor.components);
    const scratch = new Float64Array(accessor.components);
    for (let i = 0; i < accessor.count; i++) {
      accessor.read(i, scratch, 0);
      out.set(scratch, i * accessor.components);
    }
    return out;
  };
  return {
    albedo: read(accessors.albedo),
    reflectance: read(accessors.reflectance),
    roughness: read(accessors.roughness),
  };
}

/**
 * Writes splat `i`'s material into a 'ref-gaussian' row as the logits the sinks expect (refl_strength, roughness,
 * ori_color_0..2). An exact 0 or 1 becomes ∓Infinity, which the sinks keep as that exact limit.
 */
function fillRelightMaterial(
  values: RelightMaterialValues,
  i: number,
  row: Float64Array,
  layout: CanonicalRowLayout,
): void {
  const m = layout.material;
  if (m < 0) throw new Error(`fillRelightMaterial: the row layout (${layout.kind}) has no material`);
  row[m] = logit(values.reflectance[i]);
  row[m + 1] = logit(values.roughness[i]);
  row[m + 2] = logit(values.albedo[i * 3]);
  row[m + 3] = logit(values.albedo[i * 3 + 1]);
  row[m + 4] = logit(values.albedo[i * 3 + 2]);
}

/** The file's splats as a SplatCloud, through this test's material decode and the sink. */
function decodeCompact(bytes: Uint8Array): SplatCloud {
  const glb = parseGlb(bytes);
  const primitive = glb.json.meshes[0].primitives[0];
  const plan = planRelightMaterial(primitive.extensions[KHR], primitive.attributes, 'primitive');
  const attrs = Object.keys(primitive.attributes);
  const shDegree = [3, 2, 1, 0].find((l) => attrs.includes(`${KHR}:SH_DEGREE_${l}_COEF_0`))!;
  const layout = canonicalRowLayout(plan?.kind ?? '3dgs', shDegree);
  const position = readAttribute(glb, 'POSITION').values;
  const rotation = readAttribute(glb, `${KHR}:ROTATION`).values;
  const scale = readAttribute(glb, `${KHR}:SCALE`).values;
  const opacity = readAttribute(glb, `${KHR}:OPACITY`).values;
  const sh = [];
  for (let l = 0; l <= shDegree; l++) {
    for (let m = 0; m <= 2 * l; m++) sh.push(readAttribute(glb, `${KHR}:SH_DEGREE_${l}_COEF_${m}`).values);
  }
  const n = position.length / 3;
  const names = RELIGHT_MATERIAL_ATTRIBUTES;
  const material = plan?.material
    ? {
        albedo: readAttribute(glb, names.albedo).values,
        reflectance: readAttribute(glb, names.reflectance).values,
        roughness: readAttribute(glb, names.roughness).values,
      }
    : null;
  if (material) {
    const shape = (values: Float64Array, components: number) => ({ count: values.length / components, components });
    const { albedo, reflectance, roughness } = material;
    const shapes = { albedo: shape(albedo, 3), reflectance: shape(reflectance, 1), roughness: shape(roughness, 1) };
    checkRelightMaterial(shapes, n, 'p');
  }
  const sink = new SplatCloudBuilder(layout.map, n);
  const row = new Float64Array(layout.width);
  const logitOf = (p: number) => (p <= 0 ? -Infinity : p >= 1 ? Infinity : Math.log(p / (1 - p)));
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) row[layout.position + a] = position[i * 3 + a];
    for (let c = 0; c < 3; c++) row[layout.dc + c] = sh[0][i * 3 + c];
    row[layout.opacity] = logitOf(opacity[i]);
    for (let a = 0; a < layout.rotation - layout.scale; a++) {
      row[layout.scale + a] = Math.log(Math.max(scale[i * 3 + a], 1e-45));
    }
    row[layout.rotation] = rotation[i * 4 + 3];
    for (let a = 0; a < 3; a++) row[layout.rotation + 1 + a] = rotation[i * 4 + a];
    if (material) fillRelightMaterial(material, i, row, layout);
    const k = layout.shRestPerChannel;
    for (let j = 0; j < k; j++) for (let c = 0; c < 3; c++) row[layout.shRest + c * k + j] = sh[j + 1][i * 3 + c];
    sink.add(row);
  }
  return sink.build();
}

// ---------------------------------------------------------------------------------------------------------------
// Comparison of a decoded cloud with its source, splat k of the file against source splat order[k].

interface Errors {
  position: number;
  rotationDeg: number;
  scale: number;
  opacity: number;
  color: number;
  shRest: number;
  reflectance: number;
  roughness: number;
  albedo: number;
}

function extentOf(cloud: SplatCloud): number {
  let extent = 0;
  for (let a = 0; a < 3; a++) {
    let lo = Infinity,
      hi = -Infinity;
    for (let i = 0; i < cloud.count; i++) {
      lo = Math.min(lo, cloud.positions[i * 3 + a]);
      hi = Math.max(hi, cloud.positions[i * 3 + a]);
    }
    extent = Math.max(extent, hi - lo);
  }
  return extent;
}

/**
 * The angle between two rotations in degrees, 2·atan2(|a − b|, |a + b|) after normalising both in float64 (b's
 * sign matched to a's): acos of a float32 dot product alone floors near 0.04°.
 */
function rotationAngleDeg(a: ArrayLike<number>, b: ArrayLike<number>): number {
  const na = Math.hypot(a[0], a[1], a[2], a[3]),
    nb = Math.hypot(b[0], b[1], b[2], b[3]);
  let dot = 0;
  for (let c = 0; c < 4; c++) dot += a[c] * b[c];
  const sign = dot < 0 ? -1 : 1;
  let minus = 0,
    plus = 0;
  for (let c = 0; c < 4; c++) {
    minus += (a[c] / na - (sign * b[c]) / nb) ** 2;
    plus += (a[c] / na + (sign * b[c]) / nb) ** 2;
  }
  return (2 * Math.atan2(Math.sqrt(minus), Math.sqrt(plus)) * 180) / Math.PI;
}

/** Largest error per attribute (position as a fraction of the source's extent). */
function maxErrors(source: SplatCloud, decoded: SplatCloud, order: Uint32Array): Errors {
  expect(decoded.count).toBe(source.count);
  const e: Errors = {
    position: 0,
    rotationDeg: 0,
    scale: 0,
    opacity: 0,
    color: 0,
    shRest: 0,
    reflectance: 0,
    roughness: 0,
    albedo: 0,
  };
  const worse = (key: keyof Errors, error: number) => {
    e[key] = Math.max(e[key], error);
  };
  const extent = extentOf(source);
  const s = source.scaleComponents;
  expect(decoded.scaleComponents).toBe(s);
  const perSplat = decoded.shRest ? decoded.shRest.length / decoded.count : 0;
  const sourcePer = source.shRest ? source.shRest.length / source.count : 0;
  for (let k = 0; k < decoded.count; k++) {
    const i = order[k];
    for (let a = 0; a < 3; a++) {
      worse('position', Math.abs(decoded.positions[k * 3 + a] - source.positions[i * 3 + a]) / extent);
    }
    const [q, r] = [decoded.rotations.subarray(k * 4, k * 4 + 4), source.rotations.subarray(i * 4, i * 4 + 4)];
    worse('rotationDeg', rotationAngleDeg(q, r));
    for (let a = 0; a < s; a++) {
      e.scale = Math.max(e.scale, Math.abs(decoded.scales[k * s + a] / source.scales[i * s + a] - 1));
    }
    e.opacity = Math.max(e.opacity, Math.abs(decoded.opacities[k] - source.opacities[i]));
    for (let c = 0; c < 3; c++) worse('color', Math.abs(decoded.colors[k * 3 + c] - source.colors[i * 3 + c]));
    for (let j = 0; j < perSplat; j++) {
      worse('shRest', Math.abs(decoded.shRest![k * perSplat + j] - source.shRest![i * sourcePer + j]));
    }
    if (source.material && decoded.material) {
      const [d, m] = [decoded.material, source.material];
      worse('reflectance', Math.abs(d.reflectance[k] - m.reflectance[i]));
      worse('roughness', Math.abs(d.roughness[k] - m.roughness[i]));
      for (let c = 0; c < 3; c++) worse('albedo', Math.abs(d.albedo[k * 3 + c] - m.albedo[i * 3 + c]));
    }
  }
  return e;
}

function expectWithin(e: Errors, quality: CompactQuality, material: boolean): void {
  const t = TOLERANCE[quality];
  expect(e.position).toBeLessThanOrEqual(t.position);
  expect(e.rotationDeg).toBeLessThanOrEqual(t.rotationDeg);
  expect(e.scale).toBeLessThanOrEqual(t.scale);
  expect(e.opacity).toBeLessThanOrEqual(t.opacity);
  expect(e.color).toBeLessThanOrEqual(t.color);
  expect(e.shRest).toBeLessThanOrEqual(t.shRest);
  if (material) {
    expect(e.reflectance).toBeLessThanOrEqual(t.unit);
    expect(e.roughness).toBeLessThanOrEqual(t.unit);
    expect(e.albedo).toBeLessThanOrEqual(t.albedo);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Scenes.

let spheres: SplatCloud;
let sh3Ref: SplatCloud;

/** A PLY of `count` random rows of the named properties (tests/helpers/ply-writer.ts), parsed. */
function randomPly(names: string[], count: number, seed: number): SplatCloud {
  const random = rng(seed);
  const rows = Array.from({ length: count }, () => randomRow(names, random));
  return parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud;
}

/** Ref-Gaussian splats with degree-3 SH in every band and random everything. */
const randomRefGaussianSh3 = (count: number): SplatCloud =>
  randomPly(gaussianProperties({ shRest: 45, scales: 2, material: true }), count, 0x5eed);

/** The same splats with their SH cut to degree 0 (what the writer keeps with maxShDegree 0). */
const withoutSh = (cloud: SplatCloud): SplatCloud => ({ ...cloud, shDegree: 0, shRest: null });

beforeAll(async () => {
  await Promise.all([prepareCompactWriter(), MeshoptDecoder.ready]);
  const entry = SCENES.find((s) => s.name === 'spheres')!;
  spheres = parsePly(encodePly(entry.build())).cloud;
  sh3Ref = randomRefGaussianSh3(3000);
}, 60_000);

describe('compact glTF round trip (write → meshopt → material decode)', () => {
  // The generated spheres share one base colour (f_dc = 0); the random splats give the colour its range.
  it.each(COMPACT_QUALITIES)('keeps every attribute of Ref-Gaussian scenes at SH0 within the %s bounds', (quality) => {
    for (const source of [withoutSh(spheres), withoutSh(sh3Ref)]) {
      const encoding = encodeCompactGltf(source, { quality });
      const decoded = decodeCompact(encoding.bytes);
      expect(decoded.kind).toBe('ref-gaussian');
      expect(decoded.shDegree).toBe(0);
      expectWithin(maxErrors(source, decoded, encoding.order), quality, true);
    }
  });

  it.each(COMPACT_QUALITIES)('keeps every attribute of random Ref-Gaussian SH3 splats in the %s bounds', (quality) => {
    const encoding = encodeCompactGltf(sh3Ref, { quality });
    const decoded = decodeCompact(encoding.bytes);
    expect(decoded.kind).toBe('ref-gaussian');
    expect(decoded.shDegree).toBe(3);
    expectWithin(maxErrors(sh3Ref, decoded, encoding.order), quality, true);
  });

  it('writes the splats in Morton order and says so through `order`, a permutation of the input', () => {
    const encoding = encodeCompactGltf(sh3Ref, { quality: 'medium' });
    expect([...encoding.order].sort((a, b) => a - b)).toEqual([...Array(sh3Ref.count).keys()]);
    const codes = mortonCodes(sh3Ref.positions, sh3Ref.count);
    let descents = 0;
    for (let k = 1; k < sh3Ref.count; k++) if (codes[encoding.order[k]] < codes[encoding.order[k - 1]]) descents++;
    expect(descents).toBe(0);
  });

  it('drops SH bands above maxShDegree and keeps the lower ones exactly as at full degree', () => {
    const full = decodeCompact(encodeCompactGltf(sh3Ref, { quality: 'medium' }).bytes);
    const cut = decodeCompact(encodeCompactGltf(sh3Ref, { quality: 'medium', maxShDegree: 1 }).bytes);
    expect(cut.shDegree).toBe(1);
    for (let i = 0; i < 50; i++) {
      for (let j = 0; j < 9; j++) expect(cut.shRest![i * 9 + j]).toBe(full.shRest![i * 45 + j]);
    }
  });

  it('drops SH bands whose coefficients are all zero (the generated scenes), losing nothing', () => {
    expect(spheres.shDegree).toBe(3);
    const encoding = encodeCompactGltf(spheres, { quality: 'medium' });
    expect(encoding.shDegree).toBe(0);
    expect(decodeCompact(encoding.bytes).shDegree).toBe(0);
  });

  it('keeps surfels flat for other viewers (SCALE.z is exactly 0) and colour-only 2DGS scenes as surfels', () => {
    const source = randomPly(gaussianProperties({ scales: 2 }), 500, 3);
    expect(source.kind).toBe('2dgs');
    const encoding = encodeCompactGltf(source, { quality: 'medium' });
    const glb = parseGlb(encoding.bytes);
    const scale = readAttribute(glb, `${KHR}:SCALE`).values;
    for (let i = 0; i < source.count; i++) expect(scale[i * 3 + 2]).toBe(0);
    const primitive = glb.json.meshes[0].primitives[0];
    expect(primitive.extensions[KHR].extensions[RELIGHT_MATERIAL_EXTENSION]).toEqual({ surfels: true });
    const decoded = decodeCompact(encoding.bytes);
    expect(decoded.kind).toBe('2dgs');
    expectWithin(maxErrors(source, decoded, encoding.order), 'medium', false);
  });

  it('writes a 3DGS capture (guitar-3k fixture) without the vendor extension, all three scales kept', () => {
    const source = parsePly(fixture('guitar-3k.ply')).cloud;
    const encoding = encodeCompactGltf(source, { quality: 'medium' });
    const glb = parseGlb(encoding.bytes);
    expect(glb.json.extensionsUsed).toEqual([KHR, 'EXT_meshopt_compression']);
    const decoded = decodeCompact(encoding.bytes);
    expect(decoded.kind).toBe('3dgs');
    expectWithin(maxErrors(source, decoded, encoding.order), 'medium', false);
  });

  it('is smaller at each lower preset, and at medium under 24 B/splat for a generated scene at SH0', () => {
    const bytes = (cloud: SplatCloud, quality: CompactQuality) =>
      writeCompactGltf(cloud, { quality }).length / cloud.count;
    const sh0 = COMPACT_QUALITIES.map((q) => bytes(withoutSh(spheres), q));
    expect(sh0[0]).toBeGreaterThan(sh0[1]);
    expect(sh0[1]).toBeGreaterThan(sh0[2]);
    expect(sh0[1]).toBeLessThan(24);
    // Uniform noise of ±2 in every SH coefficient is the codec's worst case: no neighbour predicts another.
    expect(bytes(sh3Ref, 'medium')).toBeLessThan(110);
  });
});

describe('compact glTF in a KHR_gaussian_splatting reader that does not know the vendor extension', () => {
  /** The file with RELIGHT_gaussian_splatting_material removed, as a reader unaware of it sees it. */
  function stripVendorExtension(bytes: Uint8Array): Uint8Array {
    const glb = parseGlb(bytes);
    const json = glb.json;
    const primitive = json.meshes[0].primitives[0];
    delete primitive.extensions[KHR].extensions;
    for (const name of Object.values(RELIGHT_MATERIAL_ATTRIBUTES)) delete primitive.attributes[name];
    json.extensionsUsed = json.extensionsUsed.filter((e: string) => e !== RELIGHT_MATERIAL_EXTENSION);
    const text = new TextEncoder().encode(JSON.stringify(json));
    const jsonLength = (text.length + 3) & ~3;
    const out = new Uint8Array(28 + jsonLength + glb.bin.length);
    const view = new DataView(out.buffer);
    view.setUint32(0, 0x46546c67, true);
    view.setUint32(4, 2, true);
    view.setUint32(8, out.length, true);
    view.setUint32(12, jsonLength, true);
    view.setUint32(16, 0x4e4f534a, true);
    out.set(text, 20);
    out.fill(0x20, 20 + text.length, 20 + jsonLength);
    view.setUint32(20 + jsonLength, glb.bin.length, true);
    view.setUint32(24 + jsonLength, 0x004e4942, true);
    out.set(glb.bin, 28 + jsonLength);
    return out;
  }

  it('shows a Z-up Ref-Gaussian scene upright (+Y) in its captured colour', async () => {
    const source = withoutSh(spheres);
    const encoding: CompactEncoding = encodeCompactGltf(source, { quality: 'medium', upAxis: 'z' });
    const read = await readGltf(stripVendorExtension(encoding.bytes), (map, n) => new SplatCloudBuilder(map, n), {});
    expect(read.upAxis).toBe('y');
    const cloud = read.cloud;
    expect(cloud.count).toBe(source.count);
    // The writer turns the scene by −90° about X, q = (w, x, y, z) = (√½, −√½, 0, 0):
    // (x, y, z) → (x, z, −y) for positions, q ⊗ r for rotations.
    const [qw, qx] = [Math.SQRT1_2, -Math.SQRT1_2];
    const extent = extentOf(source);
    let position = 0,
      rotationDeg = 0,
      color = 0,
      opacity = 0;
    for (let k = 0; k < cloud.count; k++) {
      const i = encoding.order[k];
      const [x, y, z] = source.positions.subarray(i * 3, i * 3 + 3);
      const expected = [x, z, -y];
      for (let a = 0; a < 3; a++) {
        position = Math.max(position, Math.abs(cloud.positions[k * 3 + a] - expected[a]) / extent);
      }
      const [w2, x2, y2, z2] = source.rotations.subarray(i * 4, i * 4 + 4);
      const q = [qw * w2 - qx * x2, qw * x2 + qx * w2, qw * y2 - qx * z2, qw * z2 + qx * y2];
      rotationDeg = Math.max(rotationDeg, rotationAngleDeg(cloud.rotations.subarray(k * 4, k * 4 + 4), q));
      for (let c = 0; c < 3; c++) color = Math.max(color, Math.abs(cloud.colors[k * 3 + c] - source.colors[i * 3 + c]));
      opacity = Math.max(opacity, Math.abs(cloud.opacities[k] - source.opacities[i]));
    }
    const t = TOLERANCE.medium;
    expect(position).toBeLessThanOrEqual(t.position);
    expect(rotationDeg).toBeLessThanOrEqual(t.rotationDeg);
    expect(color).toBeLessThanOrEqual(t.color);
    expect(opacity).toBeLessThanOrEqual(t.opacity);
  });

  // Rᵀ of the writer's turn to +Y: −90° about X for Z-up, 180° about X for −Y up.
  const inverseTurn = {
    z: (d: readonly number[]): [number, number, number] => [d[0], -d[2], d[1]],
    '-y': (d: readonly number[]): [number, number, number] => [d[0], -d[1], -d[2]],
  } as const;
  it.each(['z', '-y'] as const)('turns a %s-up SH3 scene to +Y with its SH (decoded at d = source at Rᵀd)', (up) => {
    const source = parsePly(fixture('sh3-2k.ply')).cloud;
    const encoding = encodeCompactGltf(source, { quality: 'high', upAxis: up });
    const decoded = decodeCompact(encoding.bytes);
    // The colour error is at most half the SH step times Σ|Y| (≤ 4 over bands 1–3) plus the degree-0 bound.
    const random = rng(11);
    const basis = new Float64Array(15);
    let worst = 0;
    for (let k = 0; k < decoded.count; k += 7) {
      const i = encoding.order[k];
      const d = [random() - 0.5, random() - 0.5, random() - 0.5];
      const l = Math.hypot(d[0], d[1], d[2]);
      const dir: [number, number, number] = [d[0] / l, d[1] / l, d[2] / l];
      const a = baseColor(decoded.colors, decoded.shRest, 45, k, dir, 3, basis);
      const b = baseColor(source.colors, source.shRest, 45, i, inverseTurn[up](dir), 3, basis);
      for (let c = 0; c < 3; c++) if (a[c] > 0 && b[c] > 0) worst = Math.max(worst, Math.abs(a[c] - b[c]));
    }
    expect(worst).toBeLessThanOrEqual(4 * TOLERANCE.high.shRest + TOLERANCE.high.color);
  });

  it('reads a 3DGS SH3 scene (sh3-2k fixture, +Y up) with its view-dependent colour in the medium bounds', async () => {
    const source = parsePly(fixture('sh3-2k.ply')).cloud;
    const encoding = encodeCompactGltf(source, { quality: 'medium', upAxis: 'y' });
    const read = await readGltf(encoding.bytes, (map, n) => new SplatCloudBuilder(map, n), {});
    expect(read.kind).toBe('3dgs');
    expect(read.shDegree).toBe(3);
    expectWithin(maxErrors(source, read.cloud, encoding.order), 'medium', false);
  });
});

describe("compact glTF through the loader's activated path", () => {
  // The reader hands decoded [0, 1] material and linear scales to the sink (addActivated); hiding that method
  // sends the same file through logits and log scales. Both must store the same scene.
  it.each(['high', 'low'] as const)("stores the row path's Ref-Gaussian SH3 scene at %s", async (quality) => {
    const bytes = encodeCompactGltf(sh3Ref, { quality }).bytes;
    const fast = (await readGltf(bytes, (map, n) => new SplatCloudBuilder(map, n), {})).cloud;
    const rows = (await readGltf(bytes, rowsOnlySink, {})).cloud;
    expect(fast.kind).toBe('ref-gaussian');
    expect(fast.material).toEqual(rows.material);
    expect(fast.opacities).toEqual(rows.opacities);
    expect(fast.shRest).toEqual(rows.shRest);
    expect(fast.saturatedLogits).toBe(rows.saturatedLogits);
    for (let j = 0; j < fast.scales.length; j++) {
      expect(Math.abs(fast.scales[j] - rows.scales[j])).toBeLessThanOrEqual(rows.scales[j] * 2 ** -23);
    }
  });
});

describe('compact glTF, damaged', () => {
  it('fails with a typed error when truncated at the JSON chunk, inside the BIN chunk or its last byte', async () => {
    const bytes = writeCompactGltf(withoutSh(spheres), { quality: 'low' });
    const jsonEnd = 20 + new DataView(bytes.buffer, bytes.byteOffset).getUint32(12, true);
    for (const length of [0, 11, 20, jsonEnd, jsonEnd + 8, (jsonEnd + bytes.length) >> 1, bytes.length - 1]) {
      const read = () => readGltf(bytes.subarray(0, length), (map, n) => new SplatCloudBuilder(map, n), {});
      await expectCodeAsync(read, 'format-truncated');
    }
  });
});

describe('RELIGHT_gaussian_splatting_material decode side', () => {
  const attributes = Object.fromEntries(Object.values(RELIGHT_MATERIAL_ATTRIBUTES).map((name, i) => [name, 10 + i]));
  const khr = (ext: unknown) => ({
    kernel: 'ellipse',
    colorSpace: 'srgb_rec709_display',
    extensions: { [RELIGHT_MATERIAL_EXTENSION]: ext },
  });

  it('plans a Ref-Gaussian primitive, colour-only surfels, or nothing', () => {
    expect(planRelightMaterial(khr({ surfels: true, model: 'ref-gaussian' }), attributes, 'p')).toEqual({
      kind: 'ref-gaussian',
      surfels: true,
      material: { albedo: 10, reflectance: 11, roughness: 12 },
    });
    expect(planRelightMaterial(khr({ surfels: true }), {}, 'p')).toEqual({
      kind: '2dgs',
      surfels: true,
      material: null,
    });
    expect(planRelightMaterial({ kernel: 'ellipse' }, attributes, 'p')).toBeNull();
    expect(planRelightMaterial(khr({}), attributes, 'p')).toBeNull();
  });

  it('reads a later model it does not know as colour-only surfels (what a viewer without the extension shows)', () => {
    expect(planRelightMaterial(khr({ surfels: true, model: 'disney-2030' }), attributes, 'p')?.material).toBeNull();
  });

  it.each([
    ['a non-object extension', 3, attributes],
    ['surfels that is not a boolean', { surfels: 'yes' }, attributes],
    ['a model that is not a string', { surfels: true, model: 7 }, attributes],
    ['a model without surfels', { model: 'ref-gaussian' }, attributes],
    [
      'a missing ROUGHNESS attribute',
      { surfels: true, model: 'ref-gaussian' },
      { ...attributes, [RELIGHT_MATERIAL_ATTRIBUTES.roughness]: undefined },
    ],
  ])('refuses %s as format-malformed', (_what, ext, attrs) => {
    expectCode(() => planRelightMaterial(khr(ext), attrs, 'p'), 'format-malformed');
  });

  it('refuses material attributes whose counts or components do not match POSITION', () => {
    const [vec3, scalar] = [
      { count: 4, components: 3 },
      { count: 4, components: 1 },
    ];
    const ok = { albedo: vec3, reflectance: scalar, roughness: scalar };
    checkRelightMaterial(ok, 4, 'p');
    const five = { count: 5, components: 1 };
    expectCode(() => checkRelightMaterial({ ...ok, roughness: five }, 4, 'p'), 'format-malformed');
    expectCode(() => checkRelightMaterial({ ...ok, albedo: { count: 4, components: 4 } }, 4, 'p'), 'format-malformed');
  });

  it('reads opened accessors once into arrays (what openAccessor returns: random reads of normalised values)', () => {
    const accessor = (values: number[], components: number) => ({
      count: values.length / components,
      components,
      read: (i: number, out: Float64Array, at: number) => {
        for (let c = 0; c < components; c++) out[at + c] = values[i * components + c];
      },
    });
    const values = readRelightMaterial({
      albedo: accessor([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], 3),
      reflectance: accessor([0.25, 1], 1),
      roughness: accessor([0, 0.5], 1),
    });
    expect(Array.from(values.albedo)).toEqual([0.1, 0.2, 0.3, 0.4, 0.5, 0.6].map(Math.fround));
    expect(Array.from(values.reflectance)).toEqual([0.25, 1]);
    expect(Array.from(values.roughness)).toEqual([0, 0.5]);
  });

  it('reads an exact 0 or 1 of the material back exactly (the infinite logit the sinks keep as that limit)', async () => {
    const n = spheres.count;
    const m = spheres.material!;
    const extreme: SplatCloud = {
      ...spheres,
      material: {
        reflectance: new Float32Array(n).fill(0),
        roughness: Float32Array.from(m.roughness),
        albedo: Float32Array.from({ length: 3 * n }, (_, i) => (i % 3 === 0 ? 1 : m.albedo[i])),
      },
    };
    const read = await readGltf(
      writeCompactGltf(extreme, { quality: 'medium' }),
      (map, k) => new SplatCloudBuilder(map, k),
      {},
    );
    const got = read.cloud.material!;
    expect(got.reflectance.every((v) => v === 0)).toBe(true);
    expect(Array.from({ length: n }, (_, i) => got.albedo[3 * i]).every((v) => v === 1)).toBe(true);
    expect(read.cloud.saturatedLogits).toBe(n);
  });
});

describe('compact writer options', () => {
  it('refuses an empty scene, an unknown quality and an out-of-range preset or SH degree as bad-option', () => {
    const empty = { ...withoutSh(spheres), count: 0 };
    expectCode(() => writeCompactGltf(empty, { quality: 'medium' }), 'bad-option');
    expectCode(() => writeCompactGltf(spheres, { quality: 'best' as CompactQuality }), 'bad-option');
    const preset = { ...COMPACT_PRESETS.medium, rotationBits: 17 };
    expectCode(() => writeCompactGltf(spheres, { quality: preset }), 'bad-option');
    expectCode(() => writeCompactGltf(spheres, { quality: 'medium', maxShDegree: 4 }), 'bad-option');
  });

  it('writes the same bytes for the same scene (deterministic)', () => {
    const a = writeCompactGltf(sh3Ref, { quality: 'low' });
    const b = writeCompactGltf(sh3Ref, { quality: 'low' });
    expect(Buffer.from(a).equals(Buffer.from(b))).toBe(true);
  });
});

describe('docs/schema/RELIGHT_gaussian_splatting_material.schema.json', () => {
  const schemaPath = resolve(__dirname, '../../../docs/schema', `${RELIGHT_MATERIAL_EXTENSION}.schema.json`);
  const schema = JSON.parse(readFileSync(schemaPath, 'utf8'));

  /** The subset of JSON Schema the extension's schema uses: type, properties, required, enum, additionalProperties. */
  // biome-ignore lint/suspicious/noExplicitAny: a JSON Schema node, read as written
  function violations(value: unknown, s: { [key: string]: any }, path = '$'): string[] {
    const out: string[] = [];
    const typeOf = (v: unknown) => {
      if (Array.isArray(v)) return 'array';
      if (v === null) return 'null';
      return typeof v === 'number' && Number.isInteger(v) ? 'integer' : typeof v;
    };
    const type = typeOf(value);
    const typeOk = s.type === type || (s.type === 'number' && type === 'integer');
    if (s.type && !typeOk) out.push(`${path}: ${type} is not ${s.type}`);
    if (s.enum && !s.enum.includes(value)) out.push(`${path}: ${JSON.stringify(value)} is not a listed value`);
    if (typeOf(value) === 'object') {
      const object = value as Record<string, unknown>;
      for (const key of s.required ?? []) if (!(key in object)) out.push(`${path}: lacks ${key}`);
      for (const [key, v] of Object.entries(object)) {
        if (s.properties?.[key]) out.push(...violations(v, s.properties[key], `${path}.${key}`));
        else if (s.additionalProperties === false) out.push(`${path}: ${key} is not allowed`);
      }
    }
    return out;
  }

  it('validates the extension object the writer emits for Ref-Gaussian and 2DGS scenes', () => {
    const surfels = randomPly(gaussianProperties({ scales: 2 }), 50, 9);
    for (const cloud of [withoutSh(spheres), surfels]) {
      const glb = parseGlb(writeCompactGltf(cloud, { quality: 'low' }));
      const ext = glb.json.meshes[0].primitives[0].extensions[KHR].extensions[RELIGHT_MATERIAL_EXTENSION];
      expect(violations(ext, schema)).toEqual([]);
    }
  });

  it('rejects what the decode side rejects', () => {
    expect(violations({ surfels: 'yes' }, schema)).not.toEqual([]);
    expect(violations({ surfels: true, model: 7 }, schema)).not.toEqual([]);
    expect(violations({ surfels: true, colour: 'red' }, schema)).not.toEqual([]);
  });
});
