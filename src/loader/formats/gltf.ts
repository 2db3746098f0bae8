import { RelightError } from '../../errors.ts';
import { shBandRotation } from './sh-rotation.ts';
import { maxSplatsOf, noUsableSplats, throwIfAborted } from './decode-guards.ts';
import type { DroppedCounts, SplatSink } from '../splat-cloud.ts';
import type { SplatFieldMap } from '../splat-kind.ts';
import { canonicalRowLayout, logit, logScale, type CanonicalRowLayout } from './canonical-row.ts';
import {
  BufferViews,
  COMPONENT,
  asArray,
  asIndex,
  asObject,
  item,
  oneLine,
  openAccessor,
  shown,
  type AccessorReader,
  type AccessorRule,
  type AccessorStorage,
  type AccessorValues,
  type JsonObject,
} from './gltf-accessors.ts';
import type { FormatDecodeOptions, SplatFormatReader } from './splat-format.ts';
import { readSpz } from './spz.ts';
import {
  RELIGHT_MATERIAL_ATTRIBUTES as RELIGHT_NAMES,
  RELIGHT_MATERIAL_RULES,
  checkRelightMaterial,
  planRelightMaterial,
  type RelightMaterialAccessors,
  type RelightPrimitivePlan,
} from './gltf-relight-material.ts';
import type { SplatKind } from '../../format/splat-kind.ts';

/**
 * glTF 2.0 (.glb or .gltf) with KHR_gaussian_splatting primitives:
 * https://github.com/KhronosGroup/glTF/tree/main/extensions/2.0/Khronos/KHR_gaussian_splatting
 * - Attributes POSITION, KHR_gaussian_splatting:ROTATION (x, y, z, w), :SCALE (linear), :OPACITY (linear, [0, 1]),
 *   :SH_DEGREE_ℓ_COEF_n (ℓ = 0…3; the 3DGS coefficients themselves, same basis and order as PLY's f_dc / f_rest).
 *   COLOR_0 is only the point-cloud fallback and is not read.
 * - The node hierarchy's transform is applied (the spec puts splats in the node's frame): positions, quaternions,
 *   log scales and, under a rotation, the SH bands. Non-uniform scale, shear and mirroring are refused.
 * - KHR_gaussian_splatting_compression_spz_2 (draft): the primitive's splats are a whole SPZ file in a buffer view,
 *   decoded by readSpz and converted from SPZ's RUB frame to glTF's LUF, as that draft requires.
 * - EXT_/KHR_meshopt_compression buffer views (gltf-accessors.ts); KHR_mesh_quantization positions.
 * glTF is +Y up by definition, so upAxis is 'y'.
 */

const NAME = 'glTF';
const EXT = 'KHR_gaussian_splatting';
const ATTR = `${EXT}:`;
/** The draft's directory and schema say `_spz_2`; parts of its text say `_spz`. Both name the same thing. */
const SPZ_EXTENSIONS = ['KHR_gaussian_splatting_compression_spz_2', 'KHR_gaussian_splatting_compression_spz'];
const QUANTIZATION = 'KHR_mesh_quantization';
const SUPPORTED_REQUIRED = new Set([
  EXT,
  ...SPZ_EXTENSIONS,
  'EXT_meshopt_compression',
  'KHR_meshopt_compression',
  QUANTIZATION,
]);
const MAX_SH_DEGREE = 3;

const GLB_MAGIC = 0x46546c67; // "glTF"
const GLB_MAGIC_BYTES = [0x67, 0x6c, 0x54, 0x46];
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;

const count = (n: number): string => n.toLocaleString('en-US');
const malformed = (message: string): never => {
  throw new RelightError('format-malformed', `${NAME}: ${message}`);
};
const unsupported = (message: string): never => {
  throw new RelightError('format-unsupported', `${NAME}: ${message}`);
};

// ---------------------------------------------------------------------------------------------------------------
// Container: GLB chunks or JSON text.

interface Container {
  readonly doc: JsonObject;
  /** The GLB's BIN chunk (buffer 0 without a uri), or null. */
  readonly bin: Uint8Array | null;
  readonly glb: boolean;
}

const u32 = (b: Uint8Array, at: number): number =>
  (b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (b[at + 3] << 24)) >>> 0;

function parseJson(bytes: Uint8Array, where: string): JsonObject {
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true, ignoreBOM: false }).decode(bytes);
  } catch {
    return malformed(`${where} is not UTF-8 text`);
  }
  let doc: unknown;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    return malformed(`${where} is not valid JSON (${oneLine(e)})`);
  }
  return asObject(doc, where);
}

/** A GLB (spec §4.4): 12-byte header, a JSON chunk, then optionally a BIN chunk; other chunk types are skipped. */
function parseGlb(bytes: Uint8Array): Container {
  if (bytes.length < 12) {
    throw new RelightError(
      'format-truncated',
      `${NAME}: the ${bytes.length}-byte file ends inside the 12-byte GLB header`,
    );
  }
  const version = u32(bytes, 4);
  if (version !== 2) {
    throw new RelightError(
      'format-unsupported-version',
      `${NAME}: GLB container version ${version}; only version 2 is read`,
    );
  }
  const length = u32(bytes, 8);
  if (length > bytes.length) {
    throw new RelightError(
      'format-truncated',
      `${NAME}: the GLB header declares ${count(length)} bytes, but the file holds ${count(bytes.length)}`,
    );
  }
  if (length < 20) malformed(`the GLB header declares ${length} bytes, too few for its JSON chunk`);
  const chunk = (at: number): { length: number; type: number } => {
    if (at + 8 > length) {
      throw new RelightError('format-truncated', `${NAME}: the GLB ends inside a chunk header at byte ${count(at)}`);
    }
    const chunkLength = u32(bytes, at);
    if (at + 8 + chunkLength > length) {
      throw new RelightError(
        'format-truncated',
        `${NAME}: a GLB chunk at byte ${count(at)} declares ` +
          `${count(chunkLength)} bytes, past the end of the ${count(length)}-byte file`,
      );
    }
    return { length: chunkLength, type: u32(bytes, at + 4) };
  };
  const json = chunk(12);
  if (json.type !== CHUNK_JSON) malformed('the first GLB chunk is not the JSON chunk');
  const doc = parseJson(bytes.subarray(20, 20 + json.length), 'the GLB JSON chunk');
  let bin: Uint8Array | null = null;
  for (let at = 20 + json.length; at < length; ) {
    const c = chunk(at);
    if (c.type === CHUNK_BIN && bin === null) bin = bytes.subarray(at + 8, at + 8 + c.length);
    at += 8 + c.length;
  }
  return { doc, bin, glb: true };
}

function parseContainer(bytes: Uint8Array): Container {
  if (bytes.length === 0) throw new RelightError('format-truncated', `${NAME}: the file is empty`);
  // A file shorter than the magic but matching it so far is a cut GLB, not JSON.
  const glb = bytes.length >= 4 ? u32(bytes, 0) === GLB_MAGIC : bytes.every((b, i) => b === GLB_MAGIC_BYTES[i]);
  if (glb) return parseGlb(bytes);
  return { doc: parseJson(bytes, 'the .gltf file'), bin: null, glb: false };
}

/** asset.version "2.x" (a later minor version stays readable, spec §3.2); minVersion above 2.0 is refused. */
function checkAsset(doc: JsonObject): void {
  const asset = asObject(doc.asset, 'asset');
  const version = asset.version;
  const match = typeof version === 'string' ? /^(\d+)\.(\d+)$/.exec(version) : null;
  if (!match) malformed(`asset.version is ${shown(version)}; it must be "major.minor"`);
  if (match![1] !== '2') {
    throw new RelightError('format-unsupported-version', `${NAME}: asset.version ${version}; only glTF 2.x is read`);
  }
  if (asset.minVersion !== undefined && asset.minVersion !== '2.0') {
    throw new RelightError(
      'format-unsupported-version',
      `${NAME}: asset.minVersion ${shown(asset.minVersion)} needs a reader newer than glTF 2.0`,
    );
  }
  const required = asArray(doc.extensionsRequired, 'extensionsRequired');
  const missing = required.filter((e) => typeof e !== 'string' || !SUPPORTED_REQUIRED.has(e));
  if (missing.length > 0) {
    const names = missing.slice(0, 10).map((e) => (typeof e === 'string' ? e.slice(0, 60) : shown(e)));
    unsupported(
      `the file requires extensions this reader lacks: ${names.join(', ')}` +
        (missing.length > 10 ? ` and ${missing.length - 10} more` : ''),
    );
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Buffers: the GLB BIN chunk, data: URIs, or sibling files through options.resolve.

function decodeDataUri(uri: string, declared: number, what: string): Uint8Array {
  const comma = uri.indexOf(',');
  if (comma < 0) malformed(`${what}'s data: URI has no ","`);
  if (!/;base64$/i.test(uri.slice(0, comma))) unsupported(`${what}'s data: URI is not base64`);
  const payload = uri.slice(comma + 1).replace(/\s+/g, '');
  const padding = payload.endsWith('==') ? 2 : payload.endsWith('=') ? 1 : 0;
  const size = Math.floor((payload.length * 3) / 4) - padding;
  if (size < declared) {
    throw new RelightError(
      'format-truncated',
      `${NAME}: ${what} declares ${count(declared)} bytes; its data: URI holds ${count(size)}`,
    );
  }
  let binary: string;
  try {
    binary = atob(payload);
  } catch {
    return malformed(`${what}'s data: URI is not valid base64`);
  }
  const out = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) out[i] = binary.charCodeAt(i);
  return out;
}

function bufferLoader(c: Container, options: FormatDecodeOptions): (index: number) => Promise<Uint8Array> {
  const cache = new Map<number, Promise<Uint8Array>>();
  const load = async (index: number): Promise<Uint8Array> => {
    const what = `buffers[${index}]`;
    const buffer = item(c.doc, 'buffers', index, what);
    const declared = asIndex(buffer.byteLength, `${what}.byteLength`);
    const uri = buffer.uri;
    let bytes: Uint8Array;
    if (uri === undefined) {
      if (!c.glb || index !== 0) malformed(`${what} has no uri and is not a GLB's binary chunk`);
      if (!c.bin) malformed(`${what} is the GLB's binary chunk, but the GLB has none`);
      bytes = c.bin!;
    } else if (typeof uri !== 'string') {
      return malformed(`${what}.uri is not a string`);
    } else if (/^data:/i.test(uri)) {
      bytes = decodeDataUri(uri, declared, what);
    } else {
      // The uri is passed as the file writes it (a relative URI reference, possibly percent-encoded).
      if (!options.resolve) {
        throw new RelightError(
          'format-missing-resource',
          `${NAME}: ${what} is the external file "${uri.slice(0, 200)}", and no resolver was given to fetch it`,
        );
      }
      try {
        bytes = await options.resolve(uri);
      } catch (e) {
        if (e instanceof RelightError && e.code === 'aborted') throw e;
        throw new RelightError(
          'format-missing-resource',
          `${NAME}: ${what}'s file "${uri.slice(0, 200)}" could not be fetched (${oneLine(e)})`,
        );
      }
      throwIfAborted(options.signal);
    }
    if (bytes.length < declared) {
      throw new RelightError(
        'format-truncated',
        `${NAME}: ${what} declares ${count(declared)} bytes, but only ${count(bytes.length)} are present`,
      );
    }
    return bytes;
  };
  return (index) => {
    let bytes = cache.get(index);
    if (!bytes) {
      bytes = load(index);
      cache.set(index, bytes);
    }
    return bytes;
  };
}

// ---------------------------------------------------------------------------------------------------------------
// Scene graph: which meshes are drawn, each with its node's world matrix (column-major 4 × 4).

type Mat4 = Float64Array;

interface Instance {
  readonly mesh: number;
  readonly matrix: Mat4;
  /** "node 3", or "mesh 0" where the file has no nodes. */
  readonly where: string;
}

const identity4 = (): Mat4 => Float64Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);

function multiply(a: Mat4, b: Mat4): Mat4 {
  const out = new Float64Array(16);
  for (let col = 0; col < 4; col++) {
    for (let row = 0; row < 4; row++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + row] * b[col * 4 + k];
      out[col * 4 + row] = s;
    }
  }
  return out;
}

function numbers(value: unknown, n: number, what: string): number[] {
  if (!Array.isArray(value) || value.length !== n || !value.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    return malformed(`${what} must be ${n} finite numbers`);
  }
  return value as number[];
}

/** A node's local matrix: `matrix`, else T · R · S (spec §3.5.3). */
function localMatrix(node: JsonObject, what: string): Mat4 {
  if (node.matrix !== undefined) return Float64Array.from(numbers(node.matrix, 16, `${what}.matrix`));
  const [tx, ty, tz] = node.translation === undefined ? [0, 0, 0] : numbers(node.translation, 3, `${what}.translation`);
  let [x, y, z, w] = node.rotation === undefined ? [0, 0, 0, 1] : numbers(node.rotation, 4, `${what}.rotation`);
  const [sx, sy, sz] = node.scale === undefined ? [1, 1, 1] : numbers(node.scale, 3, `${what}.scale`);
  const n = Math.hypot(x, y, z, w);
  if (!(n > 0)) malformed(`${what}.rotation is a zero quaternion`);
  x /= n;
  y /= n;
  z /= n;
  w /= n;
  return Float64Array.of(
    (1 - 2 * (y * y + z * z)) * sx,
    2 * (x * y + w * z) * sx,
    2 * (x * z - w * y) * sx,
    0,
    2 * (x * y - w * z) * sy,
    (1 - 2 * (x * x + z * z)) * sy,
    2 * (y * z + w * x) * sy,
    0,
    2 * (x * z + w * y) * sz,
    2 * (y * z - w * x) * sz,
    (1 - 2 * (x * x + y * y)) * sz,
    0,
    tx,
    ty,
    tz,
    1,
  );
}

/**
 * The meshes the file draws: the nodes of `scene` (else of scenes[0], else every root node), depth first in
 * document order, with world matrices. A file with no nodes at all draws each mesh once, untransformed.
 */
function sceneInstances(doc: JsonObject): Instance[] {
  const nodes = asArray(doc.nodes, 'nodes');
  const scenes = asArray(doc.scenes, 'scenes');
  if (nodes.length === 0) {
    return asArray(doc.meshes, 'meshes').map((_, mesh) => ({ mesh, matrix: identity4(), where: `mesh ${mesh}` }));
  }
  let roots: readonly unknown[];
  if (doc.scene !== undefined || scenes.length > 0) {
    const scene = item(doc, 'scenes', doc.scene ?? 0, 'scene');
    roots = asArray(scene.nodes, 'scene.nodes');
  } else {
    const children = new Set<unknown>();
    nodes.forEach((node, i) => {
      for (const c of asArray(asObject(node, `nodes[${i}]`).children, `nodes[${i}].children`)) children.add(c);
    });
    roots = nodes.map((_, i) => i).filter((i) => !children.has(i));
  }
  const instances: Instance[] = [];
  const seen = new Set<number>();
  const stack: { node: unknown; parent: Mat4 }[] = roots.map((node) => ({ node, parent: identity4() })).reverse();
  while (stack.length > 0) {
    const { node: ref, parent } = stack.pop()!;
    const index = asIndex(ref, 'a node reference');
    const node = item(doc, 'nodes', index, `node ${index}`);
    // A node reached twice is a cycle or a node with two parents: glTF's hierarchy is a forest (spec §3.5.2).
    if (seen.has(index)) malformed(`node ${index} is reached twice; the node hierarchy must be a forest`);
    seen.add(index);
    const world = multiply(parent, localMatrix(node, `nodes[${index}]`));
    if (node.mesh !== undefined) {
      instances.push({ mesh: asIndex(node.mesh, `nodes[${index}].mesh`), matrix: world, where: `node ${index}` });
    }
    const children = asArray(node.children, `nodes[${index}].children`);
    for (let i = children.length - 1; i >= 0; i--) stack.push({ node: children[i], parent: world });
  }
  return instances;
}

// ---------------------------------------------------------------------------------------------------------------
// Transforms: a node's similarity transform applied to canonical rows, SH bands rotated with it.

/** A world matrix as the row edits it needs. */
interface SplatTransform {
  readonly identity: boolean;
  /** Linear part, column-major 3 × 3 (rotation times the uniform scale). */
  readonly linear: Float64Array;
  readonly translation: readonly [number, number, number];
  readonly logScale: number;
  /** The rotation as w, x, y, z, or null for none. */
  readonly rotation: readonly [number, number, number, number] | null;
  /** D matrices for bands 1…degree, empty without a rotation. */
  readonly shBands: readonly Float64Array[];
}

/** Rotation matrix (column-major) to a unit quaternion w, x, y, z (Shepperd's method). */
function quaternionOf(r: Float64Array): [number, number, number, number] {
  const m = (row: number, col: number) => r[col * 3 + row];
  const trace = m(0, 0) + m(1, 1) + m(2, 2);
  let q: [number, number, number, number];
  if (trace > 0) {
    const s = 2 * Math.sqrt(trace + 1);
    q = [s / 4, (m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s];
  } else if (m(0, 0) > m(1, 1) && m(0, 0) > m(2, 2)) {
    const s = 2 * Math.sqrt(1 + m(0, 0) - m(1, 1) - m(2, 2));
    q = [(m(2, 1) - m(1, 2)) / s, s / 4, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s];
  } else if (m(1, 1) > m(2, 2)) {
    const s = 2 * Math.sqrt(1 + m(1, 1) - m(0, 0) - m(2, 2));
    q = [(m(0, 2) - m(2, 0)) / s, (m(0, 1) + m(1, 0)) / s, s / 4, (m(1, 2) + m(2, 1)) / s];
  } else {
    const s = 2 * Math.sqrt(1 + m(2, 2) - m(0, 0) - m(1, 1));
    q = [(m(1, 0) - m(0, 1)) / s, (m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, s / 4];
  }
  const n = Math.hypot(...q);
  return [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
}

/** Relative tolerance for "uniform" scale and "orthonormal" axes (float32 matrices written by tools). */
const DECOMPOSE_TOLERANCE = 1e-4;

/**
 * Splits a world matrix into translation, rotation and one positive scale, as the spec's ellipse kernel
 * expects of it. Non-uniform scale would need every splat's covariance re-decomposed, and shear, mirroring or
 * projective rows are undefined by the spec: those are refused.
 */
function splatTransform(w: Mat4, shDegree: number, where: string): SplatTransform {
  if (Math.abs(w[3]) > 1e-9 || Math.abs(w[7]) > 1e-9 || Math.abs(w[11]) > 1e-9 || Math.abs(w[15] - 1) > 1e-9) {
    unsupported(`${where}'s world matrix is projective (its last row is not 0, 0, 0, 1)`);
  }
  const lengths = [0, 1, 2].map((c) => Math.hypot(w[c * 4], w[c * 4 + 1], w[c * 4 + 2]));
  if (!lengths.every((s) => s > 0)) unsupported(`${where}'s world matrix has a zero scale`);
  const scale = (lengths[0] + lengths[1] + lengths[2]) / 3;
  if (lengths.some((s) => Math.abs(s - scale) > DECOMPOSE_TOLERANCE * scale)) {
    unsupported(
      `${where} scales its splats non-uniformly (${lengths.map((s) => s.toPrecision(4)).join(', ')}); ` +
        'only uniform node scale is supported',
    );
  }
  const linear = Float64Array.of(w[0], w[1], w[2], w[4], w[5], w[6], w[8], w[9], w[10]);
  const r = linear.map((v, i) => v / lengths[Math.floor(i / 3)]);
  const dot = (a: number, b: number) => r[a * 3] * r[b * 3] + r[a * 3 + 1] * r[b * 3 + 1] + r[a * 3 + 2] * r[b * 3 + 2];
  if ([dot(0, 1), dot(0, 2), dot(1, 2)].some((d) => Math.abs(d) > DECOMPOSE_TOLERANCE)) {
    unsupported(`${where}'s world matrix shears (its axes are not orthogonal)`);
  }
  const det =
    r[0] * (r[4] * r[8] - r[5] * r[7]) - r[3] * (r[1] * r[8] - r[2] * r[7]) + r[6] * (r[1] * r[5] - r[2] * r[4]);
  if (det < 0) unsupported(`${where}'s world matrix mirrors (negative determinant); the spec leaves that undefined`);
  const rotated = [1, 0, 0, 0, 1, 0, 0, 0, 1].some((v, i) => Math.abs(r[i] - v) > 1e-12);
  const translation = [w[12], w[13], w[14]] as const;
  return {
    identity: !rotated && scale === 1 && translation.every((t) => t === 0),
    linear,
    translation,
    logScale: Math.log(scale),
    rotation: rotated ? quaternionOf(r) : null,
    shBands: rotated ? Array.from({ length: shDegree }, (_, l) => shBandRotation(l + 1, r)) : [],
  };
}

/** Applies `t` to a canonical row in place. */
function transformRow(row: Float64Array, layout: CanonicalRowLayout, t: SplatTransform, scratch: Float64Array): void {
  if (t.identity) return;
  const m = t.linear;
  const x = row[0],
    y = row[1],
    z = row[2];
  row[0] = m[0] * x + m[3] * y + m[6] * z + t.translation[0];
  row[1] = m[1] * x + m[4] * y + m[7] * z + t.translation[1];
  row[2] = m[2] * x + m[5] * y + m[8] * z + t.translation[2];
  for (let a = 0; a < layout.rotation - layout.scale; a++) row[layout.scale + a] += t.logScale;
  if (t.rotation) {
    const [w1, x1, y1, z1] = t.rotation;
    const r = layout.rotation;
    const w2 = row[r],
      x2 = row[r + 1],
      y2 = row[r + 2],
      z2 = row[r + 3];
    row[r] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2;
    row[r + 1] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2;
    row[r + 2] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2;
    row[r + 3] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2;
  }
  const k = layout.shRestPerChannel;
  for (let l = 1; l <= t.shBands.length; l++) {
    const d = t.shBands[l - 1];
    const n = 2 * l + 1;
    for (let c = 0; c < 3; c++) {
      const base = layout.shRest + c * k + l * l - 1;
      for (let i = 0; i < n; i++) scratch[i] = row[base + i];
      for (let i = 0; i < n; i++) {
        let s = 0;
        for (let j = 0; j < n; j++) s += d[i * n + j] * scratch[j];
        row[base + i] = s;
      }
    }
  }
}

/** SPZ stores RUB; glTF is LUF. The SPZ draft requires unpacking to LUF: a half turn about +Y (x, z negated). */
const RUB_TO_LUF = Float64Array.of(-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1);

// ---------------------------------------------------------------------------------------------------------------
// Splat primitives.

const storage = (componentType: number, normalized: boolean): AccessorStorage => ({ componentType, normalized });
const FLOAT = storage(COMPONENT.FLOAT, false);
const QUANTIZED_TYPES = [COMPONENT.BYTE, COMPONENT.UNSIGNED_BYTE, COMPONENT.SHORT, COMPONENT.UNSIGNED_SHORT];
/** Each component type, raw and normalised. */
const both = (types: readonly number[]) => types.flatMap((t) => [storage(t, false), storage(t, true)]);
/** The extension's attribute table; POSITION is the base spec's float unless KHR_mesh_quantization is used. */
const RULES = {
  position: { type: 'VEC3', storages: [FLOAT] },
  quantizedPosition: { type: 'VEC3', storages: [FLOAT, ...both(QUANTIZED_TYPES)] },
  rotation: { type: 'VEC4', storages: [FLOAT, storage(COMPONENT.BYTE, true), storage(COMPONENT.SHORT, true)] },
  scale: {
    type: 'VEC3',
    storages: [FLOAT, ...both([COMPONENT.UNSIGNED_BYTE, COMPONENT.UNSIGNED_SHORT])],
  },
  opacity: {
    type: 'SCALAR',
    storages: [FLOAT, storage(COMPONENT.UNSIGNED_BYTE, true), storage(COMPONENT.UNSIGNED_SHORT, true)],
  },
  sh: { type: 'VEC3', storages: [FLOAT] },
} as const satisfies Record<string, AccessorRule>;

const shName = (l: number, n: number): string => `${ATTR}SH_DEGREE_${l}_COEF_${n}`;

/** A splat primitive as the JSON describes it, before any bytes are read. */
interface PrimitivePlan {
  readonly where: string;
  readonly attributes: JsonObject;
  /** Set for SPZ-compressed primitives: the buffer view holding the SPZ file. */
  readonly spzView: number | null;
  /** Accessor primitives: POSITION's count and the SH degree the attributes define. */
  readonly count: number;
  readonly shDegree: number;
  /** RELIGHT_gaussian_splatting_material: surfels, and the material's accessors (null: plain 3DGS). */
  readonly relight: RelightPrimitivePlan | null;
}

const SH_ATTRIBUTE = new RegExp(`^${ATTR}SH_DEGREE_(\\d+)_COEF_(\\d+)$`);

/** The SH degree a primitive's attributes define: every coefficient of every band up to it, none above. */
function attributeShDegree(attributes: JsonObject, where: string): number {
  let top = -1;
  for (const name of Object.keys(attributes)) {
    const m = SH_ATTRIBUTE.exec(name);
    if (!m) continue;
    const l = Number(m[1]),
      n = Number(m[2]);
    if (l > MAX_SH_DEGREE) unsupported(`${where} has SH degree ${l}; up to ${MAX_SH_DEGREE} is read`);
    if (n > 2 * l) malformed(`${where} has ${name}, but degree ${l} has only coefficients 0–${2 * l}`);
    top = Math.max(top, l);
  }
  if (attributes[shName(0, 0)] === undefined) malformed(`${where} lacks the required ${shName(0, 0)}`);
  for (let l = 1; l <= top; l++) {
    for (let n = 0; n <= 2 * l; n++) {
      if (attributes[shName(l, n)] === undefined) {
        malformed(`${where} defines SH degree ${top} but lacks ${shName(l, n)} (degrees must be complete)`);
      }
    }
  }
  return Math.max(top, 0);
}

function planPrimitive(doc: JsonObject, primitive: JsonObject, extension: JsonObject, where: string): PrimitivePlan {
  const mode = primitive.mode ?? 4;
  if (mode !== 0) malformed(`${where} has mode ${shown(mode)}; ${EXT} primitives must be POINTS (0)`);
  // Kernel: only "ellipse" is defined, and the spec says an unknown kernel falls back to it.
  // colorSpace is required by the spec; the SPZ draft's own example omits it, so absent means the 3DGS default.
  const colorSpace = extension.colorSpace ?? 'srgb_rec709_display';
  if (colorSpace !== 'srgb_rec709_display') {
    unsupported(
      `${where} has colorSpace ${shown(colorSpace)}; only "srgb_rec709_display" (the ` +
        '3DGS convention the renderer assumes) is read',
    );
  }
  const attributes = asObject(primitive.attributes, `${where}.attributes`);
  const inner =
    extension.extensions === undefined ? {} : asObject(extension.extensions, `${where}'s ${EXT}.extensions`);
  const spzName = SPZ_EXTENSIONS.find((n) => inner[n] !== undefined);
  if (spzName) {
    const spz = asObject(inner[spzName], `${where}'s ${spzName}`);
    const spzView = asIndex(spz.bufferView, `${where}'s ${spzName}.bufferView`);
    return { where, attributes, spzView, count: 0, shDegree: 0, relight: null };
  }
  for (const name of ['POSITION', `${ATTR}ROTATION`, `${ATTR}SCALE`, `${ATTR}OPACITY`]) {
    if (attributes[name] === undefined) malformed(`${where} lacks the required attribute ${name}`);
  }
  const shDegree = attributeShDegree(attributes, where);
  const position = item(doc, 'accessors', attributes.POSITION, `${where}'s POSITION`);
  const n = asIndex(position.count, `${where}'s POSITION accessor count`);
  // An accessor without a buffer view is all zeros by the spec: positions must come from bytes in the file, so
  // a few hundred bytes of JSON cannot declare millions of splats and have them allocated.
  if (position.bufferView === undefined && position.sparse === undefined && n > 0) {
    malformed(`${where}'s POSITION has no buffer view: its ${n} splats would all sit at the origin`);
  }
  const relight = planRelightMaterial(extension, attributes, where);
  return { where, attributes, spzView: null, count: n, shDegree, relight };
}

/** The splat primitives of one mesh (others, e.g. triangle meshes beside the splats, are skipped). */
function meshPlans(doc: JsonObject, mesh: number): PrimitivePlan[] {
  const m = item(doc, 'meshes', mesh, `mesh ${mesh}`);
  const plans: PrimitivePlan[] = [];
  asArray(m.primitives, `meshes[${mesh}].primitives`).forEach((p, i) => {
    const where = `meshes[${mesh}].primitives[${i}]`;
    const primitive = asObject(p, where);
    const extensions = primitive.extensions === undefined ? {} : asObject(primitive.extensions, `${where}.extensions`);
    if (extensions[EXT] === undefined) return;
    plans.push(planPrimitive(doc, primitive, asObject(extensions[EXT], `${where}'s ${EXT}`), where));
  });
  return plans;
}

/** An accessor primitive's opened, checked attributes (decoded only when its rows are written). */
interface AccessorSource {
  readonly kind: 'accessors';
  readonly count: number;
  readonly shDegree: number;
  readonly position: AccessorReader;
  readonly rotation: AccessorReader;
  readonly scale: AccessorReader;
  readonly opacity: AccessorReader;
  /** SH_DEGREE_0_COEF_0, then the rest coefficients in PLY's order (degree 1 coef 0…2, degree 2 …). */
  readonly sh: readonly AccessorReader[];
  readonly splatKind: SplatKind;
  /** RELIGHT_gaussian_splatting_material's attributes, checked (null without material). */
  readonly material: { readonly [name in keyof RelightMaterialAccessors]: AccessorReader } | null;
}

/** An SPZ primitive's decoded rows (canonical, float32, in its own degree's layout). */
interface SpzSource {
  readonly kind: 'spz';
  readonly count: number;
  readonly shDegree: number;
  readonly rows: Float32Array;
  readonly layout: CanonicalRowLayout;
}

type PrimitiveSource = AccessorSource | SpzSource;

async function openAccessors(
  doc: JsonObject,
  plan: PrimitivePlan,
  views: BufferViews,
  maxCount: number,
): Promise<AccessorSource> {
  const quantized = asArray(doc.extensionsUsed, 'extensionsUsed').includes(QUANTIZATION);
  const open = async (name: string, rule: AccessorRule): Promise<AccessorReader> => {
    const reader = await openAccessor(doc, plan.attributes[name], views, rule, maxCount, `${plan.where} ${name}`);
    if (reader.count !== plan.count) {
      malformed(`${plan.where}'s ${name} has ${count(reader.count)} elements but POSITION has ${count(plan.count)}`);
    }
    return reader;
  };
  const position = await open('POSITION', quantized ? RULES.quantizedPosition : RULES.position);
  const rotation = await open(`${ATTR}ROTATION`, RULES.rotation);
  const scale = await open(`${ATTR}SCALE`, RULES.scale);
  const opacity = await open(`${ATTR}OPACITY`, RULES.opacity);
  const sh: AccessorReader[] = [];
  for (let l = 0; l <= plan.shDegree; l++) {
    for (let n = 0; n <= 2 * l; n++) sh.push(await open(shName(l, n), RULES.sh));
  }
  const m = plan.relight?.material;
  let material: AccessorSource['material'] = null;
  if (m) {
    material = {
      albedo: await open(RELIGHT_NAMES.albedo, RELIGHT_MATERIAL_RULES.albedo),
      reflectance: await open(RELIGHT_NAMES.reflectance, RELIGHT_MATERIAL_RULES.reflectance),
      roughness: await open(RELIGHT_NAMES.roughness, RELIGHT_MATERIAL_RULES.roughness),
    };
    checkRelightMaterial(material, plan.count, plan.where);
  }
  const splatKind = plan.relight?.kind ?? '3dgs';
  return {
    kind: 'accessors',
    count: plan.count,
    shDegree: plan.shDegree,
    position,
    rotation,
    scale,
    opacity,
    sh,
    splatKind,
    material,
  };
}

/** Collects readSpz's rows as they come, so the whole scene's count is known before the real sink is made. */
class RowCollector implements SplatSink<RowCollector> {
  readonly propertyOrder: readonly number[];
  readonly dropped: DroppedCounts = { nan: 0, zeroQuaternion: 0 };
  readonly width: number;
  rows: Float32Array;
  private n = 0;

  constructor(
    readonly map: SplatFieldMap,
    capacity: number | null,
  ) {
    if (map.kind !== '3dgs' || map.material) unsupported(`an SPZ primitive decoded to ${map.kind} splats`);
    // The same order SplatCloudBuilder reads, so `add` receives the canonical row of this map's degree.
    this.propertyOrder = [...map.position, ...map.dc, map.opacity, ...map.scale, ...map.rotation, ...map.shRest];
    this.width = this.propertyOrder.length;
    this.rows = new Float32Array(Math.max(1, capacity ?? 4096) * this.width);
  }

  get size(): number {
    return this.n;
  }

  add(v: Float64Array): void {
    if ((this.n + 1) * this.width > this.rows.length) {
      const grown = new Float32Array(this.rows.length * 2);
      grown.set(this.rows);
      this.rows = grown;
    }
    for (let j = 0; j < this.width; j++) this.rows[this.n * this.width + j] = v[j];
    this.n++;
  }

  build(): RowCollector {
    return this;
  }
}

async function decodeSpz(
  doc: JsonObject,
  plan: PrimitivePlan,
  views: BufferViews,
  budget: number,
  options: FormatDecodeOptions,
): Promise<SpzSource> {
  const view = await views.get(plan.spzView!, `${plan.where}'s SPZ bufferView`);
  if (budget < 1) {
    throw new RelightError('format-too-many-splats', `${NAME}: ${plan.where}'s SPZ splats exceed the splat limit`);
  }
  const result = await readSpz(view.bytes, (map, capacity) => new RowCollector(map, capacity), {
    maxSplats: budget,
    signal: options.signal,
  }).catch((e: unknown) => {
    if (e instanceof RelightError && e.code !== 'aborted') {
      throw new RelightError(e.code, `${NAME}: ${plan.where}'s SPZ data: ${e.message}`);
    }
    throw e;
  });
  // Inside glTF the extension fixes SPZ's frame as RUB; only a record naming another frame is refused.
  if (result.upAxis !== null && result.upAxis !== 'y') {
    unsupported(`${plan.where}'s SPZ data declares a frame other than SPZ's RUB`);
  }
  // The draft requires each placeholder accessor's count to match the SPZ splat count; POSITION stands for them.
  if (plan.attributes.POSITION !== undefined) {
    const position = item(doc, 'accessors', plan.attributes.POSITION, `${plan.where}'s POSITION`);
    if (position.count !== result.declaredCount) {
      malformed(
        `${plan.where}'s POSITION accessor declares ${String(position.count)} splats, ` +
          `its SPZ data ${count(result.declaredCount)}`,
      );
    }
  }
  const collector = result.cloud;
  return {
    kind: 'spz',
    count: collector.size,
    shDegree: result.shDegree,
    rows: collector.rows,
    layout: canonicalRowLayout('3dgs', result.shDegree),
  };
}

/** log(c) and 2^−23 / c for c = 1 + t / 1024, the table of logScales' logarithm (t: a float's top mantissa bits). */
const LOG_TABLE = new Float64Array(1024);
const LOG_STEP = new Float64Array(1024);
for (let t = 0; t < 1024; t++) {
  LOG_TABLE[t] = Math.log(1 + t / 1024);
  LOG_STEP[t] = 2 ** -23 / (1 + t / 1024);
}

/**
 * logScale of the first `components` components of each (float32) scale, tightly packed. Math.log per value is
 * most of a float file's decode, so the logarithm is taken from the float's bits instead: for x = 2^e · c · (1 + r),
 * c from the top 10 mantissa bits, log x = e·ln 2 + log c + log1p(r), and r < 2^−10 makes four series terms exact
 * to double rounding. Zeros, subnormals, infinities, NaN and negatives go through logScale itself.
 */
function logScales(values: AccessorValues, count: number, components: number): Float64Array {
  const { data, stride } = values;
  const bits = new Int32Array(data.buffer, data.byteOffset, data.length);
  const out = new Float64Array(count * components);
  for (let i = 0, o = 0; i < count; i++) {
    for (let c = 0; c < components; c++, o++) {
      const p = i * stride + c;
      const u = bits[p];
      const e = u >>> 23; // with the sign bit: a negative value has e ≥ 256
      if (e === 0 || e >= 255) {
        out[o] = logScale(data[p]);
        continue;
      }
      const t = (u >>> 13) & 0x3ff;
      const r = (u & 0x1fff) * LOG_STEP[t];
      out[o] = (e - 127) * Math.LN2 + LOG_TABLE[t] + r * (1 - r * (0.5 - r * (1 / 3 - r * 0.25)));
    }
  }
  return out;
}

/** A splat's position, f_dc and rotation (glTF's x, y, z, w → the row's w, x, y, z), read at the given offsets. */
function copyShared(
  row: Float64Array,
  out: CanonicalRowLayout,
  P: Float32Array,
  p: number,
  D: Float32Array,
  d: number,
  R: Float32Array,
  r: number,
): void {
  const pos = out.position,
    dc = out.dc,
    rot = out.rotation;
  row[pos] = P[p];
  row[pos + 1] = P[p + 1];
  row[pos + 2] = P[p + 2];
  row[dc] = D[d];
  row[dc + 1] = D[d + 1];
  row[dc + 2] = D[d + 2];
  row[rot] = R[r + 3];
  row[rot + 1] = R[r];
  row[rot + 2] = R[r + 1];
  row[rot + 3] = R[r + 2];
}

/** Splats whose SH rest emitActivatedRows interleaves at once (48 KB of scratch at degree 3). */
const STORED_REST_BLOCK = 256;

/** Splats [from, to) of the tightly packed per-coefficient arrays as stored triplets (k·3 + c per splat) in `dst`. */
function interleaveRest(
  coefficients: readonly Float32Array[],
  k: number,
  from: number,
  to: number,
  dst: Float32Array,
): void {
  const width = 3 * k;
  for (let j = 0; j < k; j++) {
    const d = coefficients[j];
    for (let i = from, o = j * 3; i < to; i++, o += width) {
      const p = i * 3;
      dst[o] = d[p];
      dst[o + 1] = d[p + 1];
      dst[o + 2] = d[p + 2];
    }
  }
}

/**
 * emitAccessorRows for an untransformed primitive whose SH coefficients are tightly packed, into a sink that takes
 * activated values: opacity, material and scales go in as decoded (no logit or log for the sink to undo), the SH
 * as stored triplets interleaved a block at a time.
 */
function emitActivatedRows(
  src: AccessorSource,
  restData: readonly Float32Array[],
  out: CanonicalRowLayout,
  add: NonNullable<SplatSink<unknown>['addActivated']>,
  row: Float64Array,
  emitted: number,
  signal: AbortSignal | undefined,
): number {
  const n = src.count;
  const { data: P, stride: pStep } = src.position.values();
  const { data: D, stride: dStep } = src.sh[0].values();
  const { data: R, stride: rStep } = src.rotation.values();
  const { data: O, stride: oStep } = src.opacity.values();
  const { data: S, stride: sStep } = src.scale.values();
  const mat = out.map.material && src.material ? out.map.material : null;
  const m = mat ? src.material : null;
  const { data: F, stride: fStep } = m ? m.reflectance.values() : { data: new Float32Array(0), stride: 0 };
  const { data: G, stride: gStep } = m ? m.roughness.values() : { data: new Float32Array(0), stride: 0 };
  const { data: A, stride: aStep } = m ? m.albedo.values() : { data: new Float32Array(0), stride: 0 };
  const k = out.shRestPerChannel;
  const rest = new Float32Array(Math.max(1, STORED_REST_BLOCK * 3 * k));
  const opacity = out.opacity,
    scale = out.scale;
  const scales = out.rotation - scale;
  for (let i = 0; i < n; i++) {
    if ((++emitted & 0xffff) === 0) throwIfAborted(signal);
    copyShared(row, out, P, i * pStep, D, i * dStep, R, i * rStep);
    row[opacity] = O[i * oStep];
    let p = i * sStep;
    row[scale] = S[p];
    row[scale + 1] = S[p + 1];
    if (scales === 3) row[scale + 2] = S[p + 2];
    if (mat) {
      row[mat.reflectance] = F[i * fStep];
      row[mat.roughness] = G[i * gStep];
      p = i * aStep;
      row[mat.albedo[0]] = A[p];
      row[mat.albedo[1]] = A[p + 1];
      row[mat.albedo[2]] = A[p + 2];
    }
    const inBlock = i % STORED_REST_BLOCK;
    if (k > 0 && inBlock === 0) interleaveRest(restData, k, i, Math.min(n, i + STORED_REST_BLOCK), rest);
    add(row, rest, inBlock * 3 * k);
  }
  return emitted;
}

/**
 * Writes every splat of an accessor primitive as a canonical row (layout `out`, whose degree ≤ the source's),
 * transformed by `t`, into `sink`. Each attribute is decoded once into a typed array here, and dropped when the
 * primitive is done; the loop then only reads arrays. Returns the running row count (abort checks).
 */
function emitAccessorRows(
  src: AccessorSource,
  out: CanonicalRowLayout,
  t: SplatTransform,
  sink: Pick<SplatSink<unknown>, 'add'>,
  row: Float64Array,
  scratch: Float64Array,
  emitted: number,
  signal: AbortSignal | undefined,
): number {
  const n = src.count;
  const { data: P, stride: pStep } = src.position.values();
  const { data: D, stride: dStep } = src.sh[0].values();
  const { data: R, stride: rStep } = src.rotation.values();
  // Opacity and material become the logits the row holds (a table per normalised integer storage).
  const O = src.opacity.mapped(logit);
  const m = out.map.material ? src.material : null;
  const mat = m ? out.map.material : null;
  const reflectance = m ? m.reflectance.mapped(logit) : null;
  const roughness = m ? m.roughness.mapped(logit) : null;
  const albedo = m ? m.albedo.mapped(logit) : null;
  const k = out.shRestPerChannel;
  const rest = src.sh.slice(1, k + 1).map((a) => a.values());
  const restData = rest.map((v) => v.data);
  const restStep = Int32Array.from(rest, (v) => v.stride);
  // The usual case: every SH coefficient tightly packed, so one index serves them all; at degree 3 the 15 arrays
  // are also held in locals, so the copy does not look each one up per splat.
  const restUniform = rest.every((v) => v.stride === 3);
  const degree3 = restUniform && k === 15;
  const none = new Float32Array(3);
  const [
    c0 = none,
    c1 = none,
    c2 = none,
    c3 = none,
    c4 = none,
    c5 = none,
    c6 = none,
    c7 = none,
    c8 = none,
    c9 = none,
    c10 = none,
    c11 = none,
    c12 = none,
    c13 = none,
    c14 = none,
  ] = restData;
  const opacity = out.opacity,
    scale = out.scale;
  const scales = out.rotation - scale,
    sh = out.shRest,
    sh2 = sh + k,
    sh3 = sh + 2 * k;
  const S = logScales(src.scale.values(), n, scales);
  for (let i = 0; i < n; i++) {
    if ((++emitted & 0xffff) === 0) throwIfAborted(signal);
    copyShared(row, out, P, i * pStep, D, i * dStep, R, i * rStep);
    row[opacity] = O[i];
    let p = i * scales;
    row[scale] = S[p];
    row[scale + 1] = S[p + 1];
    if (scales === 3) row[scale + 2] = S[p + 2];
    if (mat) {
      row[mat.reflectance] = reflectance![i];
      row[mat.roughness] = roughness![i];
      p = i * 3;
      row[mat.albedo[0]] = albedo![p];
      row[mat.albedo[1]] = albedo![p + 1];
      row[mat.albedo[2]] = albedo![p + 2];
    }
    if (degree3) {
      p = i * 3;
      row[sh] = c0[p];
      row[sh2] = c0[p + 1];
      row[sh3] = c0[p + 2];
      row[sh + 1] = c1[p];
      row[sh2 + 1] = c1[p + 1];
      row[sh3 + 1] = c1[p + 2];
      row[sh + 2] = c2[p];
      row[sh2 + 2] = c2[p + 1];
      row[sh3 + 2] = c2[p + 2];
      row[sh + 3] = c3[p];
      row[sh2 + 3] = c3[p + 1];
      row[sh3 + 3] = c3[p + 2];
      row[sh + 4] = c4[p];
      row[sh2 + 4] = c4[p + 1];
      row[sh3 + 4] = c4[p + 2];
      row[sh + 5] = c5[p];
      row[sh2 + 5] = c5[p + 1];
      row[sh3 + 5] = c5[p + 2];
      row[sh + 6] = c6[p];
      row[sh2 + 6] = c6[p + 1];
      row[sh3 + 6] = c6[p + 2];
      row[sh + 7] = c7[p];
      row[sh2 + 7] = c7[p + 1];
      row[sh3 + 7] = c7[p + 2];
      row[sh + 8] = c8[p];
      row[sh2 + 8] = c8[p + 1];
      row[sh3 + 8] = c8[p + 2];
      row[sh + 9] = c9[p];
      row[sh2 + 9] = c9[p + 1];
      row[sh3 + 9] = c9[p + 2];
      row[sh + 10] = c10[p];
      row[sh2 + 10] = c10[p + 1];
      row[sh3 + 10] = c10[p + 2];
      row[sh + 11] = c11[p];
      row[sh2 + 11] = c11[p + 1];
      row[sh3 + 11] = c11[p + 2];
      row[sh + 12] = c12[p];
      row[sh2 + 12] = c12[p + 1];
      row[sh3 + 12] = c12[p + 2];
      row[sh + 13] = c13[p];
      row[sh2 + 13] = c13[p + 1];
      row[sh3 + 13] = c13[p + 2];
      row[sh + 14] = c14[p];
      row[sh2 + 14] = c14[p + 1];
      row[sh3 + 14] = c14[p + 2];
    } else if (restUniform) {
      p = i * 3;
      for (let j = 0; j < k; j++) {
        const d = restData[j];
        row[sh + j] = d[p];
        row[sh2 + j] = d[p + 1];
        row[sh3 + j] = d[p + 2];
      }
    } else {
      for (let j = 0; j < k; j++) {
        const d = restData[j];
        p = i * restStep[j];
        row[sh + j] = d[p];
        row[sh2 + j] = d[p + 1];
        row[sh3 + j] = d[p + 2];
      }
    }
    if (!t.identity) transformRow(row, out, t, scratch);
    sink.add(row);
  }
  return emitted;
}

/** Copies SPZ row `i` into `row`, dropping SH bands above the output degree. */
function spzRow(src: SpzSource, i: number, out: CanonicalRowLayout, row: Float64Array): void {
  const inner = src.layout;
  const base = i * inner.width;
  for (let j = 0; j < inner.rotation + 4; j++) row[j] = src.rows[base + j];
  const kIn = inner.shRestPerChannel,
    kOut = out.shRestPerChannel;
  for (let c = 0; c < 3; c++) {
    for (let j = 0; j < kOut; j++) row[out.shRest + c * kOut + j] = src.rows[base + inner.shRest + c * kIn + j];
  }
}

/** Reads a glTF 2.0 asset's Gaussian-splat primitives into canonical rows; see the top of this file. */
export const readGltf: SplatFormatReader = async (bytes, makeSink, options) => {
  const maxSplats = maxSplatsOf(options);
  throwIfAborted(options.signal);
  const container = parseContainer(bytes);
  const { doc } = container;
  checkAsset(doc);

  // Which primitives are drawn, and how often: from the JSON alone, before any buffer is read.
  const plansByMesh = new Map<number, PrimitivePlan[]>();
  const drawn: { instance: Instance; plans: PrimitivePlan[] }[] = [];
  for (const instance of sceneInstances(doc)) {
    let plans = plansByMesh.get(instance.mesh);
    if (!plans) {
      plans = meshPlans(doc, instance.mesh);
      plansByMesh.set(instance.mesh, plans);
    }
    if (plans.length > 0) drawn.push({ instance, plans });
  }
  if (drawn.length === 0) unsupported(`the scene draws no ${EXT} primitive`);
  let accessorTotal = 0;
  for (const { plans } of drawn) for (const p of plans) accessorTotal += p.count;
  const tooMany = (n: number) =>
    new RelightError(
      'format-too-many-splats',
      `${NAME}: the scene draws ${count(n)} splats, more than the limit of ${count(maxSplats)}`,
    );
  if (accessorTotal > maxSplats) throw tooMany(accessorTotal);

  // Open every drawn primitive once (an instanced mesh shares its source).
  const views = new BufferViews(doc, bufferLoader(container, options), maxSplats);
  const sources = new Map<PrimitivePlan, PrimitiveSource>();
  let spzTotal = 0;
  for (const { plans } of drawn) {
    for (const plan of plans) {
      if (sources.has(plan)) continue;
      let source: PrimitiveSource;
      if (plan.spzView === null) {
        source = await openAccessors(doc, plan, views, maxSplats);
      } else {
        source = await decodeSpz(doc, plan, views, maxSplats - accessorTotal - spzTotal, options);
        spzTotal += source.count;
      }
      throwIfAborted(options.signal);
      sources.set(plan, source);
    }
  }
  let total = 0;
  for (const { plans } of drawn) for (const p of plans) total += sources.get(p)!.count;
  if (total > maxSplats) throw tooMany(total);

  // All primitives share one row layout: a primitive with more SH bands than another contributes only the bands
  // they have in common (the lowest degree), since a splat scene has one SH degree.
  let shDegree = MAX_SH_DEGREE;
  for (const source of sources.values()) shDegree = Math.min(shDegree, source.shDegree);
  // One kind for the scene: surfels and material only where every primitive has them.
  const kinds = new Set([...sources.values()].map((s) => (s.kind === 'spz' ? '3dgs' : s.splatKind)));
  const kind: SplatKind = kinds.size === 1 ? [...kinds][0] : kinds.has('3dgs') ? '3dgs' : '2dgs';
  const layout = canonicalRowLayout(kind, shDegree);
  const jobs = drawn.flatMap(({ instance, plans }) =>
    plans.map((plan) => {
      const source = sources.get(plan)!;
      const matrix = source.kind === 'spz' ? multiply(instance.matrix, RUB_TO_LUF) : instance.matrix;
      return { source, transform: splatTransform(matrix, shDegree, instance.where) };
    }),
  );

  const sink = makeSink(layout.map, total);
  const row = new Float64Array(layout.width);
  const tmp = new Float64Array(8);
  let emitted = 0;
  for (const { source, transform } of jobs) {
    if (source.kind === 'accessors') {
      const rest = source.sh.slice(1, layout.shRestPerChannel + 1).map((a) => a.values());
      emitted =
        transform.identity && rest.every((v) => v.stride === 3) && sink.addActivated
          ? emitActivatedRows(
              source,
              rest.map((v) => v.data),
              layout,
              sink.addActivated.bind(sink),
              row,
              emitted,
              options.signal,
            )
          : emitAccessorRows(source, layout, transform, sink, row, tmp, emitted, options.signal);
      continue;
    }
    for (let i = 0; i < source.count; i++) {
      if ((++emitted & 0xffff) === 0) throwIfAborted(options.signal);
      spzRow(source, i, layout, row);
      transformRow(row, layout, transform, tmp);
      sink.add(row);
    }
  }
  // Every splat dropped (an accessor without a buffer view reads as zeros: zero quaternions): an error, as for the
  // other readers, never an empty scene.
  if (sink.size === 0) throw noUsableSplats(NAME, sink.dropped);
  return {
    format: 'gltf',
    cloud: sink.build(),
    kind,
    declaredCount: total,
    shDegree,
    upAxis: 'y',
  };
};
