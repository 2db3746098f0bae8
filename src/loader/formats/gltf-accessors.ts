import { RelightError } from '../../errors.ts';

/**
 * glTF 2.0 buffer views and typed accessors, as the splat reader needs them: every offset and length is checked
 * against the JSON's own declarations ('format-malformed') and against the bytes actually present
 * ('format-truncated') before anything is read, and nothing is allocated in proportion to a declared count
 * before that count is capped. Spec: https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html#accessors
 */

/** A parsed JSON object (glTF properties); arrays and null are not objects here. */
export type JsonObject = { readonly [key: string]: unknown };

const fail = (message: string): never => {
  throw new RelightError('format-malformed', `glTF: ${message}`);
};

/** An exception's message on one line and of bounded length, for the messages of wrapped errors. */
export function oneLine(e: unknown): string {
  const text = e instanceof Error ? e.message : String(e);
  return text.replace(/\s+/g, ' ').trim().slice(0, 200);
}

/** A JSON value as a message quotes it: at most 40 characters of its JSON, or "nothing" when absent. */
export function shown(value: unknown): string {
  return JSON.stringify(value)?.slice(0, 40) ?? 'nothing';
}

export function isObject(value: unknown): value is JsonObject {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

/** `value` as a glTF property object, or a 'format-malformed' error naming `what`. */
export function asObject(value: unknown, what: string): JsonObject {
  return isObject(value) ? value : fail(`${what} is not a JSON object`);
}

/** `value` as an array (absent: empty). */
export function asArray(value: unknown, what: string): readonly unknown[] {
  if (value === undefined) return [];
  return Array.isArray(value) ? value : fail(`${what} is not an array`);
}

/** A non-negative integer (absent: `fallback`, or an error when there is none). */
export function asIndex(value: unknown, what: string, fallback?: number): number {
  if (value === undefined && fallback !== undefined) return fallback;
  if (typeof value === 'number' && Number.isSafeInteger(value) && value >= 0) return value;
  return fail(`${what} must be a non-negative integer (found ${shown(value)})`);
}

/** Element `index` of the top-level array `list` (e.g. "accessors"), checked. */
export function item(doc: JsonObject, list: string, index: unknown, what: string): JsonObject {
  const items = asArray(doc[list], list);
  const i = asIndex(index, what);
  if (i >= items.length) fail(`${what} refers to ${list}[${i}], but the file has ${items.length}`);
  return asObject(items[i], `${list}[${i}]`);
}

/** Component types (WebGL enums) and their sizes. */
export const COMPONENT = {
  BYTE: 5120,
  UNSIGNED_BYTE: 5121,
  SHORT: 5122,
  UNSIGNED_SHORT: 5123,
  UNSIGNED_INT: 5125,
  FLOAT: 5126,
} as const;
const COMPONENT_SIZE: Readonly<Record<number, number>> = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const COMPONENT_NAME: Readonly<Record<number, string>> = {
  5120: 'signed byte',
  5121: 'unsigned byte',
  5122: 'signed short',
  5123: 'unsigned short',
  5125: 'unsigned int',
  5126: 'float',
};
const TYPE_COMPONENTS: Readonly<Record<string, number>> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };

/** One allowed storage of an attribute: a component type, normalised or not. */
export interface AccessorStorage {
  readonly componentType: number;
  readonly normalized: boolean;
}

/** What an attribute may be (KHR_gaussian_splatting's table): its accessor type and the allowed storages. */
export interface AccessorRule {
  readonly type: 'SCALAR' | 'VEC3' | 'VEC4';
  readonly storages: readonly AccessorStorage[];
}

const describeStorage = (s: AccessorStorage): string =>
  `${COMPONENT_NAME[s.componentType] ?? `component type ${s.componentType}`}${s.normalized ? ' normalized' : ''}`;

/**
 * An accessor's elements decoded in one pass, normalised integers mapped to ±1: component `c` of element `i` is
 * `data[i·stride + c]`. Aligned float views are typed arrays over the view's bytes (no copy, any stride); other
 * storages are copied tightly (stride = components); stride 0 repeats one element (an all-zero accessor).
 */
export interface AccessorValues {
  readonly data: Float32Array;
  readonly stride: number;
}

/** An opened, checked accessor. */
export interface AccessorReader {
  readonly count: number;
  readonly components: number;
  /**
   * Every element, decoded now (one pass over the bytes). Each call decodes afresh and nothing is kept, so the
   * caller decides how long the arrays live.
   */
  values(): AccessorValues;
  /**
   * Every component of every element through `f`, tightly packed: what `values()` holds, mapped, in one pass. A
   * normalised byte or short takes at most 65,536 values, so there `f` runs once per integer that occurs.
   */
  mapped(f: (value: number) => number): Float64Array;
  /** Element `i`'s components into `out` at `at`, for callers that read one element at a time (decodes once). */
  read(i: number, out: Float64Array, at: number): void;
}

/** Bytes of one buffer view, after any decompression, and its declared stride. */
export interface ViewBytes {
  readonly bytes: Uint8Array;
  readonly byteStride: number | undefined;
}

/**
 * The meshopt bitstreams cannot expand a compressed byte by more than this: the cheapest block, an all-zero byte
 * lane in version 1, still costs 2 control bits per 256 elements.
 */
const MESHOPT_MAX_RATIO = 1024;
/** Largest meshopt ATTRIBUTES stride (the codec's limit). */
const MESHOPT_MAX_STRIDE = 256;
const MESHOPT_EXTENSIONS = ['EXT_meshopt_compression', 'KHR_meshopt_compression'] as const;
const MESHOPT_MODES = ['ATTRIBUTES', 'TRIANGLES', 'INDICES'];
const MESHOPT_FILTERS = ['NONE', 'OCTAHEDRAL', 'QUATERNION', 'EXPONENTIAL', 'COLOR'];

interface MeshoptDecoderApi {
  readonly ready: Promise<void>;
  decodeGltfBuffer(
    target: Uint8Array,
    count: number,
    size: number,
    source: Uint8Array,
    mode: string,
    filter?: string,
  ): void;
}

/** Loaded on first use only, so files without meshopt views never fetch the decoder's WebAssembly. */
let meshoptDecoder: Promise<MeshoptDecoderApi> | null = null;
function loadMeshoptDecoder(): Promise<MeshoptDecoderApi> {
  meshoptDecoder ??= import('meshoptimizer/decoder')
    .then(async (m) => {
      await m.MeshoptDecoder.ready;
      return m.MeshoptDecoder;
    })
    .catch((e: unknown) => {
      meshoptDecoder = null;
      throw new RelightError(
        'format-unsupported',
        `glTF: meshopt-compressed buffer views need the meshoptimizer decoder, which did not load (${oneLine(e)})`,
      );
    });
  return meshoptDecoder;
}

/**
 * The document's buffer views, resolved on demand (only the views the splat accessors use are ever loaded) and
 * decompressed where EXT_/KHR_meshopt_compression says so. `loadBuffer` returns a buffer's bytes, already checked
 * to hold its declared byteLength; `maxElements` caps a compressed view's element count before decoding.
 */
export class BufferViews {
  private readonly cache = new Map<number, Promise<ViewBytes>>();

  constructor(
    private readonly doc: JsonObject,
    private readonly loadBuffer: (index: number) => Promise<Uint8Array>,
    private readonly maxElements: number,
  ) {}

  get(index: number, what: string): Promise<ViewBytes> {
    let view = this.cache.get(index);
    if (!view) {
      view = this.resolve(index, what);
      this.cache.set(index, view);
    }
    return view;
  }

  /** A byte range of a buffer, checked against the buffer's declared byteLength and its bytes. */
  async range(bufferRef: unknown, byteOffset: number, byteLength: number, what: string): Promise<Uint8Array> {
    const buffer = item(this.doc, 'buffers', bufferRef, `${what}.buffer`);
    const declared = asIndex(buffer.byteLength, `buffers[${bufferRef}].byteLength`);
    if (byteOffset + byteLength > declared) {
      fail(
        `${what} spans bytes ${byteOffset}–${byteOffset + byteLength} of buffer ${bufferRef}, ` +
          `whose byteLength is ${declared}`,
      );
    }
    const bytes = await this.loadBuffer(bufferRef as number);
    return bytes.subarray(byteOffset, byteOffset + byteLength);
  }

  private async resolve(index: number, what: string): Promise<ViewBytes> {
    const view = item(this.doc, 'bufferViews', index, what);
    const name = `bufferViews[${index}]`;
    const byteOffset = asIndex(view.byteOffset, `${name}.byteOffset`, 0);
    const byteLength = asIndex(view.byteLength, `${name}.byteLength`);
    let byteStride: number | undefined;
    if (view.byteStride !== undefined) {
      byteStride = asIndex(view.byteStride, `${name}.byteStride`);
      if (byteStride < 4 || byteStride > 252) fail(`${name}.byteStride is ${byteStride}; glTF allows 4 to 252`);
    }
    const extensions = view.extensions === undefined ? {} : asObject(view.extensions, `${name}.extensions`);
    const meshoptName = MESHOPT_EXTENSIONS.find((n) => extensions[n] !== undefined);
    if (meshoptName) {
      const bytes = await this.decodeMeshopt(
        asObject(extensions[meshoptName], `${name}.extensions.${meshoptName}`),
        byteLength,
        `${name}.extensions.${meshoptName}`,
      );
      return { bytes, byteStride };
    }
    const bytes = await this.range(view.buffer, byteOffset, byteLength, name);
    return { bytes, byteStride };
  }

  private async decodeMeshopt(ext: JsonObject, viewLength: number, what: string): Promise<Uint8Array> {
    const byteOffset = asIndex(ext.byteOffset, `${what}.byteOffset`, 0);
    const byteLength = asIndex(ext.byteLength, `${what}.byteLength`);
    const stride = asIndex(ext.byteStride, `${what}.byteStride`);
    const count = asIndex(ext.count, `${what}.count`);
    const mode = ext.mode;
    const filter = ext.filter ?? 'NONE';
    if (typeof mode !== 'string' || !MESHOPT_MODES.includes(mode)) {
      fail(`${what}.mode ${shown(mode)} is unknown`);
    }
    if (typeof filter !== 'string' || !MESHOPT_FILTERS.includes(filter)) {
      fail(`${what}.filter ${shown(filter)} is unknown`);
    }
    if (stride === 0 || stride > MESHOPT_MAX_STRIDE || (mode === 'ATTRIBUTES' && stride % 4 !== 0)) {
      fail(`${what}.byteStride ${stride} is not a stride the codec allows`);
    }
    if (count * stride !== viewLength) {
      fail(`${what} decodes ${count} × ${stride} bytes, but its bufferView's byteLength is ${viewLength}`);
    }
    if (count > this.maxElements) {
      throw new RelightError(
        'format-too-many-splats',
        `glTF: ${what} decodes ${count.toLocaleString('en-US')} elements, more than the limit of ` +
          `${this.maxElements.toLocaleString('en-US')} splats`,
      );
    }
    // No splat attribute needs more than 64 bytes an element (an SH triplet is 12, a float quaternion 16).
    if (viewLength > this.maxElements * 64) {
      throw new RelightError(
        'format-too-many-splats',
        `glTF: ${what} decodes to ${viewLength} bytes, more than ${this.maxElements.toLocaleString('en-US')} splats need`,
      );
    }
    const source = await this.range(ext.buffer, byteOffset, byteLength, what);
    if (viewLength > source.length * MESHOPT_MAX_RATIO + 4096) {
      throw new RelightError(
        'archive-corrupt',
        `glTF: ${what} claims ${viewLength} bytes from ${source.length} compressed bytes, ` +
          'more than the codec can expand',
      );
    }
    const decoder = await loadMeshoptDecoder();
    const target = new Uint8Array(viewLength);
    try {
      decoder.decodeGltfBuffer(target, count, stride, source, mode as string, filter as string);
    } catch (e) {
      throw new RelightError('archive-corrupt', `glTF: ${what} does not decode (${oneLine(e)})`);
    }
    return target;
  }
}

const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** Where a dense accessor's elements lie: `stride` bytes apart from byte `base` of `bytes`, all of them checked. */
interface DenseLayout {
  readonly bytes: Uint8Array;
  readonly base: number;
  readonly stride: number;
  readonly componentType: number;
  readonly normalized: boolean;
}

type IntegerArray = Int8Array | Uint8Array | Int16Array | Uint16Array | Uint32Array;
type IntegerArrayType = new (buffer: ArrayBuffer, byteOffset: number, length: number) => IntegerArray;
const INTEGER_ARRAY: Readonly<Record<number, IntegerArrayType>> = {
  5120: Int8Array,
  5121: Uint8Array,
  5122: Int16Array,
  5123: Uint16Array,
  5125: Uint32Array,
};
/** glTF's normalisation divisors (spec §3.11): unsigned c / max, signed max(c / max, −1). */
const NORMALIZED_MAX: Readonly<Record<number, number>> = { 5120: 127, 5121: 255, 5122: 32767, 5123: 65535 };
const SIGNED = new Set<number>([COMPONENT.BYTE, COMPONENT.SHORT]);

/** Reads component `c` of element `i` (raw, before normalisation) through a DataView: any alignment, any stride. */
type ComponentGetter = (i: number, c: number) => number;

function getter(bytes: Uint8Array, base: number, stride: number, componentType: number): ComponentGetter {
  const size = COMPONENT_SIZE[componentType];
  const view = new DataView(bytes.buffer, bytes.byteOffset + base, bytes.length - base);
  switch (componentType) {
    case COMPONENT.BYTE:
      return (i, c) => view.getInt8(i * stride + c);
    case COMPONENT.UNSIGNED_BYTE:
      return (i, c) => view.getUint8(i * stride + c);
    case COMPONENT.SHORT:
      return (i, c) => view.getInt16(i * stride + c * size, true);
    case COMPONENT.UNSIGNED_SHORT:
      return (i, c) => view.getUint16(i * stride + c * size, true);
    case COMPONENT.UNSIGNED_INT:
      return (i, c) => view.getUint32(i * stride + c * size, true);
    default:
      return (i, c) => view.getFloat32(i * stride + c * size, true);
  }
}

/** `span` bytes from `base` as (buffer, byte offset) aligned to `size`, copying them only where they are not. */
function aligned(bytes: Uint8Array, base: number, span: number, size: number): { buffer: ArrayBuffer; at: number } {
  const at = bytes.byteOffset + base;
  if (at % size === 0 && bytes.buffer instanceof ArrayBuffer) return { buffer: bytes.buffer, at };
  return { buffer: bytes.slice(base, base + span).buffer, at: 0 };
}

/** Integer components `step` elements apart into `out`, tightly, divided by `max` (1: raw) and clamped if signed. */
function copyIntegers(
  src: IntegerArray,
  step: number,
  count: number,
  components: number,
  out: Float32Array,
  max: number,
  signed: boolean,
): void {
  let o = 0;
  if (max === 1) {
    for (let i = 0, p = 0; i < count; i++, p += step) for (let c = 0; c < components; c++) out[o++] = src[p + c];
  } else if (signed) {
    for (let i = 0, p = 0; i < count; i++, p += step) {
      for (let c = 0; c < components; c++) out[o++] = Math.max(src[p + c] / max, -1);
    }
  } else {
    for (let i = 0, p = 0; i < count; i++, p += step) for (let c = 0; c < components; c++) out[o++] = src[p + c] / max;
  }
}

/** Decodes `count` elements laid out as `layout` says, in one pass (see AccessorValues). */
function decodeDense(layout: DenseLayout, count: number, components: number): AccessorValues {
  const { bytes, base, stride, componentType, normalized } = layout;
  const size = COMPONENT_SIZE[componentType];
  const span = stride * (count - 1) + components * size;
  if (componentType === COMPONENT.FLOAT && LITTLE_ENDIAN && stride % 4 === 0) {
    const { buffer, at } = aligned(bytes, base, span, 4);
    return { data: new Float32Array(buffer, at, span / 4), stride: stride / 4 };
  }
  const out = new Float32Array(count * components);
  const max = normalized ? NORMALIZED_MAX[componentType] : 1;
  if (componentType !== COMPONENT.FLOAT && (size === 1 || (LITTLE_ENDIAN && stride % size === 0))) {
    const { buffer, at } = aligned(bytes, base, span, size);
    const src = new INTEGER_ARRAY[componentType](buffer, at, span / size);
    copyIntegers(src, stride / size, count, components, out, max, SIGNED.has(componentType));
  } else {
    // A stride that is not a multiple of the component size (or a big-endian host): element by element.
    const get = getter(bytes, base, stride, componentType);
    const signed = SIGNED.has(componentType);
    for (let i = 0, o = 0; i < count; i++) {
      for (let c = 0; c < components; c++, o++) {
        const v = get(i, c);
        out[o] = max === 1 ? v : signed ? Math.max(v / max, -1) : v / max;
      }
    }
  }
  return { data: out, stride: components };
}

/** Every decoded value through `f` (see AccessorReader.mapped). */
function mapDense(layout: DenseLayout, count: number, components: number, f: (value: number) => number): Float64Array {
  const { bytes, base, stride, componentType, normalized } = layout;
  const size = COMPONENT_SIZE[componentType];
  const max = NORMALIZED_MAX[componentType];
  const out = new Float64Array(count * components);
  // A table pays where the values outnumber its entries; else (and for floats) `f` runs once per value.
  const tabulate =
    normalized &&
    max !== undefined &&
    (size === 1 || (LITTLE_ENDIAN && stride % size === 0)) &&
    count * components >= (max + 1) / 4;
  if (!tabulate) {
    const { data, stride: step } = decodeDense(layout, count, components);
    for (let i = 0, o = 0; i < count; i++) for (let c = 0; c < components; c++) out[o++] = f(data[i * step + c]);
    return out;
  }
  const signed = SIGNED.has(componentType);
  const shift = signed ? max + 1 : 0; // integer q sits at table[q + shift]
  const table = new Float64Array(shift + max + 1).fill(NaN);
  const span = stride * (count - 1) + components * size;
  const { buffer, at } = aligned(bytes, base, span, size);
  const src = new INTEGER_ARRAY[componentType](buffer, at, span / size);
  const step = stride / size;
  for (let i = 0, p = 0, o = 0; i < count; i++, p += step) {
    for (let c = 0; c < components; c++) {
      const q = src[p + c];
      let x = table[q + shift];
      if (x !== x) {
        // The float32 value `values()` holds for q, so both paths give `f` the same argument.
        x = f(Math.fround(signed ? Math.max(q / max, -1) : q / max));
        table[q + shift] = x;
      }
      out[o++] = x;
    }
  }
  return out;
}

/**
 * Opens accessor `index`, checking it against `rule` and every byte it covers against its buffer view (and a
 * sparse accessor's indices against its count), so that `values()` can no longer fail. `maxCount` caps the count
 * before anything is allocated. `what` names the attribute in messages.
 */
export async function openAccessor(
  doc: JsonObject,
  index: unknown,
  views: BufferViews,
  rule: AccessorRule,
  maxCount: number,
  what: string,
): Promise<AccessorReader> {
  const accessor = item(doc, 'accessors', index, what);
  const name = `accessors[${index}] (${what})`;
  const count = asIndex(accessor.count, `${name}.count`);
  if (count < 1) fail(`${name}.count must be at least 1`);
  const componentType = asIndex(accessor.componentType, `${name}.componentType`);
  const normalized = accessor.normalized ?? false;
  if (typeof normalized !== 'boolean') fail(`${name}.normalized must be true or false`);
  const allowed = rule.storages.some((s) => s.componentType === componentType && s.normalized === normalized);
  if (accessor.type !== rule.type || !allowed) {
    const found = `${String(accessor.type)} of ${describeStorage({ componentType, normalized: normalized === true })}`;
    fail(`${name} must be ${rule.type} of ${rule.storages.map(describeStorage).join(', ')} (found ${found})`);
  }
  if (count > maxCount) {
    throw new RelightError(
      'format-too-many-splats',
      `glTF: ${name} holds ${count.toLocaleString('en-US')} elements, more than the limit of ` +
        `${maxCount.toLocaleString('en-US')} splats`,
    );
  }
  if (normalized === true && NORMALIZED_MAX[componentType] === undefined) {
    fail('normalized accessors must be of byte or short components');
  }
  const components = TYPE_COMPONENTS[rule.type];
  const size = COMPONENT_SIZE[componentType];
  const elementSize = components * size;

  let dense: DenseLayout | null = null;
  if (accessor.bufferView !== undefined) {
    const view = await views.get(asIndex(accessor.bufferView, `${name}.bufferView`), `${name}.bufferView`);
    const byteOffset = asIndex(accessor.byteOffset, `${name}.byteOffset`, 0);
    const stride = view.byteStride ?? elementSize;
    if (stride < elementSize) {
      fail(`${name}: its bufferView's byteStride ${stride} is less than one element (${elementSize} bytes)`);
    }
    const end = byteOffset + stride * (count - 1) + elementSize;
    if (end > view.bytes.length) {
      fail(`${name} needs bytes ${byteOffset}–${end} of its bufferView, which holds ${view.bytes.length}`);
    }
    dense = { bytes: view.bytes, base: byteOffset, stride, componentType, normalized: normalized as boolean };
  }
  const sparse =
    accessor.sparse === undefined
      ? null
      : await openSparse(
          doc,
          asObject(accessor.sparse, `${name}.sparse`),
          views,
          count,
          components,
          componentType,
          normalized as boolean,
          name,
        );
  return new CheckedAccessor(count, components, dense, sparse);
}

/** An accessor whose every byte has been checked: decoding it cannot fail. */
class CheckedAccessor implements AccessorReader {
  private kept: AccessorValues | null = null;

  constructor(
    readonly count: number,
    readonly components: number,
    /** Where its elements lie, or null: without a buffer view the spec makes every element zero… */
    private readonly dense: DenseLayout | null,
    /** …before any sparse substitution. */
    private readonly sparse: SparseSubstitution | null,
  ) {}

  values(): AccessorValues {
    if (this.sparse) return applySparse(this.dense, this.sparse, this.count, this.components);
    if (this.dense) return decodeDense(this.dense, this.count, this.components);
    return { data: new Float32Array(this.components), stride: 0 };
  }

  mapped(f: (value: number) => number): Float64Array {
    if (this.dense && !this.sparse) return mapDense(this.dense, this.count, this.components, f);
    const { data, stride } = this.values();
    const components = this.components;
    const out = new Float64Array(this.count * components);
    for (let i = 0, o = 0; i < this.count; i++) {
      for (let c = 0; c < components; c++) out[o++] = f(data[i * stride + c]);
    }
    return out;
  }

  read(i: number, out: Float64Array, at: number): void {
    const kept = (this.kept ??= this.values());
    const from = i * kept.stride;
    for (let c = 0; c < this.components; c++) out[at + c] = kept.data[from + c];
  }
}

/** A sparse accessor's substitutions, checked: element `indices[k]` becomes element `k` of `values`. */
interface SparseSubstitution {
  readonly indices: Uint32Array;
  readonly values: DenseLayout;
}

/** Checks a sparse accessor and reads its indices, which must increase strictly and stay below `count`. */
async function openSparse(
  doc: JsonObject,
  sparse: JsonObject,
  views: BufferViews,
  count: number,
  components: number,
  componentType: number,
  normalized: boolean,
  name: string,
): Promise<SparseSubstitution> {
  const n = asIndex(sparse.count, `${name}.sparse.count`);
  if (n < 1 || n > count) fail(`${name}.sparse.count ${n} must be between 1 and the accessor's count ${count}`);
  const indices = asObject(sparse.indices, `${name}.sparse.indices`);
  const values = asObject(sparse.values, `${name}.sparse.values`);
  const indexType = asIndex(indices.componentType, `${name}.sparse.indices.componentType`);
  if (![COMPONENT.UNSIGNED_BYTE, COMPONENT.UNSIGNED_SHORT, COMPONENT.UNSIGNED_INT].some((t) => t === indexType)) {
    fail(`${name}.sparse.indices.componentType must be an unsigned byte, short or int`);
  }
  const indexSize = COMPONENT_SIZE[indexType];
  const elementSize = components * COMPONENT_SIZE[componentType];
  const viewOf = (part: JsonObject, what: string) =>
    views.get(asIndex(part.bufferView, `${name}.sparse.${what}.bufferView`), `${name}.sparse.${what}`);
  const indexView = await viewOf(indices, 'indices');
  const valueView = await viewOf(values, 'values');
  const indexOffset = asIndex(indices.byteOffset, `${name}.sparse.indices.byteOffset`, 0);
  const valueOffset = asIndex(values.byteOffset, `${name}.sparse.values.byteOffset`, 0);
  if (indexOffset + n * indexSize > indexView.bytes.length) fail(`${name}.sparse.indices run past their bufferView`);
  if (valueOffset + n * elementSize > valueView.bytes.length) fail(`${name}.sparse.values run past their bufferView`);
  const index = getter(indexView.bytes, indexOffset, indexSize, indexType);
  const read = new Uint32Array(n);
  let previous = -1;
  for (let k = 0; k < n; k++) {
    const i = index(k, 0);
    if (i <= previous || i >= count) {
      fail(`${name}.sparse.indices must increase strictly and stay below ${count} (found ${i})`);
    }
    read[k] = previous = i;
  }
  return {
    indices: read,
    values: { bytes: valueView.bytes, base: valueOffset, stride: elementSize, componentType, normalized },
  };
}

/** Materialises a sparse accessor: the base values (or zeros) with the substituted elements replaced. */
function applySparse(
  base: DenseLayout | null,
  sparse: SparseSubstitution,
  count: number,
  components: number,
): AccessorValues {
  const dense = new Float32Array(count * components);
  if (base) {
    const b = decodeDense(base, count, components);
    for (let i = 0, o = 0; i < count; i++) {
      const from = i * b.stride;
      for (let c = 0; c < components; c++) dense[o++] = b.data[from + c];
    }
  }
  const n = sparse.indices.length;
  const v = decodeDense(sparse.values, n, components);
  for (let k = 0; k < n; k++) {
    const to = sparse.indices[k] * components,
      from = k * v.stride;
    for (let c = 0; c < components; c++) dense[to + c] = v.data[from + c];
  }
  return { data: dense, stride: components };
}
