// A glTF 2.0 writer for KHR_gaussian_splatting test assets, written independently of the reader so the two cannot
// share a mistake. It builds the JSON as a plain object, so a test can break any part of it before serialising.
import { MeshoptEncoder } from 'meshoptimizer/encoder';
import { rng } from './ply-writer.ts';

export const GL = {
  BYTE: 5120,
  UNSIGNED_BYTE: 5121,
  SHORT: 5122,
  UNSIGNED_SHORT: 5123,
  UNSIGNED_INT: 5125,
  FLOAT: 5126,
} as const;

/** The meshopt encoder must be ready before a builder compresses a view. */
export const meshoptEncoderReady: Promise<void> = MeshoptEncoder.ready;

/** Splats as glTF stores them: linear scale and opacity, x-y-z-w unit quaternions. */
export interface GltfSplats {
  count: number;
  shDegree: number;
  /** 3 per splat. */
  positions: Float64Array;
  /** x, y, z, w per splat. */
  rotations: Float64Array;
  /** Linear, 3 per splat. */
  scales: Float64Array;
  /** [0, 1]. */
  opacities: Float64Array;
  /** Per splat (degree + 1)² RGB coefficients, coefficient-major: k = 0 is SH_DEGREE_0_COEF_0, then degree 1 … */
  sh: Float64Array;
}

/** Seeded random splats: positions in ±2, scales in [0.01, 0.5], opacities in (0, 1), SH in ±0.5. */
export function randomSplats(count: number, shDegree: number, seed = 1): GltfSplats {
  const r = rng(seed);
  const coefs = (shDegree + 1) ** 2;
  const s: GltfSplats = {
    count,
    shDegree,
    positions: new Float64Array(count * 3),
    rotations: new Float64Array(count * 4),
    scales: new Float64Array(count * 3),
    opacities: new Float64Array(count),
    sh: new Float64Array(count * coefs * 3),
  };
  for (let i = 0; i < count; i++) {
    for (let a = 0; a < 3; a++) {
      s.positions[i * 3 + a] = (r() - 0.5) * 4;
      s.scales[i * 3 + a] = 0.01 + r() * 0.49;
    }
    const q = [r() - 0.5, r() - 0.5, r() - 0.5, r() - 0.5];
    const n = Math.hypot(...q);
    for (let a = 0; a < 4; a++) s.rotations[i * 4 + a] = q[a] / n;
    s.opacities[i] = 0.02 + r() * 0.96;
    for (let k = 0; k < coefs * 3; k++) s.sh[i * coefs * 3 + k] = (r() - 0.5) * (k < 3 ? 2 : 1);
  }
  return s;
}

/** How one attribute is stored. */
export interface Storage {
  componentType?: number;
  normalized?: boolean;
  /** Extra bytes after each element, which gives the view a byteStride. */
  padding?: number;
  /** Bytes before the first element inside the view (the accessor's byteOffset). */
  offset?: number;
  /** Compress the view with EXT_meshopt_compression (the stride must then be a multiple of 4). */
  meshopt?: boolean;
}

export interface SplatPrimitiveOptions {
  position?: Storage;
  rotation?: Storage;
  scale?: Storage;
  opacity?: Storage;
  sh?: Storage;
  /** Replaces the KHR_gaussian_splatting object. */
  extension?: Record<string, unknown>;
  /** Adds a COLOR_0 fallback (unsigned byte normalized RGBA), which readers must ignore. */
  color0?: boolean;
}

/** The parts of a glTF document the builder writes; tests edit them to build hostile files. */
export interface GltfAccessor {
  bufferView?: number;
  byteOffset?: number;
  componentType: number;
  normalized?: boolean;
  count: number;
  type: string;
  sparse?: Record<string, unknown>;
}
export interface GltfBufferView {
  buffer: number;
  byteOffset?: number;
  byteLength: number;
  byteStride?: number;
  extensions?: Record<string, Record<string, unknown>>;
}
export interface GltfPrimitive {
  attributes: Record<string, number>;
  mode?: number;
  extensions?: Record<string, Record<string, unknown>>;
}
export interface GltfNode {
  mesh?: number;
  children?: number[];
  matrix?: number[];
  translation?: number[];
  rotation?: number[];
  scale?: number[];
}
export interface GltfJson {
  asset: { version: string; minVersion?: string; generator?: string };
  extensionsUsed: string[];
  extensionsRequired?: string[];
  buffers: { byteLength: number; uri?: string; extensions?: Record<string, unknown> }[];
  bufferViews: GltfBufferView[];
  accessors: GltfAccessor[];
  meshes: { primitives: GltfPrimitive[] }[];
  nodes: GltfNode[];
  scenes?: { nodes: number[] }[];
  scene?: number;
}

const SIZE: Record<number, number> = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const RANGE: Record<number, [number, number]> = {
  5120: [-127, 127],
  5121: [0, 255],
  5122: [-32767, 32767],
  5123: [0, 65535],
  5125: [0, 4294967295],
};
const COMPONENTS: Record<string, number> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
const align4 = (n: number) => (n + 3) & ~3;

/** Writes `value` as one component: float32, or an integer (normalised: value × max), rounded and clamped. */
function writeComponent(view: DataView, at: number, componentType: number, normalized: boolean, value: number): void {
  if (componentType === GL.FLOAT) {
    view.setFloat32(at, value, true);
    return;
  }
  const [lo, hi] = RANGE[componentType];
  const v = Math.min(hi, Math.max(lo, Math.round(normalized ? value * hi : value)));
  switch (componentType) {
    case GL.BYTE:
      view.setInt8(at, v);
      break;
    case GL.UNSIGNED_BYTE:
      view.setUint8(at, v);
      break;
    case GL.SHORT:
      view.setInt16(at, v, true);
      break;
    case GL.UNSIGNED_SHORT:
      view.setUint16(at, v, true);
      break;
    default:
      view.setUint32(at, v, true);
  }
}

export class GltfBuilder {
  readonly json: GltfJson = {
    asset: { version: '2.0', generator: 'relight-viewer test writer' },
    extensionsUsed: ['KHR_gaussian_splatting'],
    buffers: [{ byteLength: 0 }],
    bufferViews: [],
    accessors: [],
    meshes: [],
    nodes: [],
  };
  private bin = new Uint8Array(1024);
  private binLength = 0;
  /** Bytes reserved in the meshopt fallback buffer (buffer 1, no data). */
  private fallbackLength = 0;

  /** Appends bytes to buffer 0 at a 4-byte boundary; returns their offset. */
  append(bytes: Uint8Array): number {
    const at = align4(this.binLength);
    if (at + bytes.length > this.bin.length) {
      const grown = new Uint8Array(Math.max(this.bin.length * 2, at + bytes.length));
      grown.set(this.bin.subarray(0, this.binLength));
      this.bin = grown;
    }
    this.bin.set(bytes, at);
    this.binLength = at + bytes.length;
    this.json.buffers[0].byteLength = this.binLength;
    return at;
  }

  /** A buffer view over new bytes in buffer 0. */
  addView(bytes: Uint8Array, extra: Partial<GltfBufferView> = {}): number {
    const byteOffset = this.append(bytes);
    this.json.bufferViews.push({ buffer: 0, byteOffset, byteLength: bytes.length, ...extra });
    return this.json.bufferViews.length - 1;
  }

  /** A buffer view whose bytes are stored meshopt-compressed (ATTRIBUTES mode) in buffer 0. */
  addMeshoptView(bytes: Uint8Array, count: number, byteStride: number): number {
    const compressed = MeshoptEncoder.encodeGltfBuffer(bytes, count, byteStride, 'ATTRIBUTES');
    const at = this.append(compressed);
    if (this.json.buffers.length < 2) {
      this.json.buffers.push({ byteLength: 0, extensions: { EXT_meshopt_compression: { fallback: true } } });
      this.useExtension('EXT_meshopt_compression', true);
    }
    const fallbackOffset = align4(this.fallbackLength);
    this.fallbackLength = fallbackOffset + bytes.length;
    this.json.buffers[1].byteLength = this.fallbackLength;
    this.json.bufferViews.push({
      buffer: 1,
      byteOffset: fallbackOffset,
      byteLength: bytes.length,
      byteStride,
      extensions: {
        EXT_meshopt_compression: {
          buffer: 0,
          byteOffset: at,
          byteLength: compressed.length,
          byteStride,
          count,
          mode: 'ATTRIBUTES',
        },
      },
    });
    return this.json.bufferViews.length - 1;
  }

  useExtension(name: string, required = false): void {
    if (!this.json.extensionsUsed.includes(name)) this.json.extensionsUsed.push(name);
    if (required) {
      this.json.extensionsRequired ??= [];
      if (!this.json.extensionsRequired.includes(name)) this.json.extensionsRequired.push(name);
    }
  }

  /** An accessor of `count` elements of `type` holding `values` (flat), stored as `storage` says. */
  addAccessor(values: ArrayLike<number>, type: string, storage: Storage = {}): number {
    const componentType = storage.componentType ?? GL.FLOAT;
    const normalized = storage.normalized ?? false;
    const components = COMPONENTS[type];
    const count = values.length / components;
    const elementSize = components * SIZE[componentType];
    const stride = elementSize + (storage.padding ?? 0);
    const offset = storage.offset ?? 0;
    const bytes = new Uint8Array(offset + stride * count);
    bytes.fill(0xcd); // padding bytes a reader must skip
    const view = new DataView(bytes.buffer);
    for (let i = 0; i < count; i++) {
      for (let c = 0; c < components; c++) {
        const at = offset + i * stride + c * SIZE[componentType];
        writeComponent(view, at, componentType, normalized, values[i * components + c]);
      }
    }
    const strided = stride !== elementSize ? { byteStride: stride } : {};
    const bufferView = storage.meshopt ? this.addMeshoptView(bytes, count, stride) : this.addView(bytes, strided);
    const accessor: GltfAccessor = { bufferView, byteOffset: offset, componentType, count, type };
    if (normalized) accessor.normalized = true;
    this.json.accessors.push(accessor);
    return this.json.accessors.length - 1;
  }

  /** A mesh with one splat primitive holding `s` (or a primitive added to mesh `mesh`); returns the mesh index. */
  addSplatPrimitive(s: GltfSplats, options: SplatPrimitiveOptions = {}, mesh?: number): number {
    const n = s.count;
    const coefs = (s.shDegree + 1) ** 2;
    const attributes: Record<string, number> = {
      POSITION: this.addAccessor(s.positions, 'VEC3', options.position),
      'KHR_gaussian_splatting:ROTATION': this.addAccessor(s.rotations, 'VEC4', options.rotation),
      'KHR_gaussian_splatting:SCALE': this.addAccessor(s.scales, 'VEC3', options.scale),
      'KHR_gaussian_splatting:OPACITY': this.addAccessor(s.opacities, 'SCALAR', options.opacity),
    };
    let k = 0;
    for (let l = 0; l <= s.shDegree; l++) {
      for (let m = 0; m <= 2 * l; m++, k++) {
        const values = new Float64Array(n * 3);
        for (let i = 0; i < n; i++) for (let c = 0; c < 3; c++) values[i * 3 + c] = s.sh[(i * coefs + k) * 3 + c];
        attributes[`KHR_gaussian_splatting:SH_DEGREE_${l}_COEF_${m}`] = this.addAccessor(values, 'VEC3', options.sh);
      }
    }
    if (options.color0) {
      const rgba = new Float64Array(n * 4);
      for (let i = 0; i < n; i++) rgba.set([0.2, 0.4, 0.6, s.opacities[i]], i * 4);
      attributes.COLOR_0 = this.addAccessor(rgba, 'VEC4', { componentType: GL.UNSIGNED_BYTE, normalized: true });
    }
    return this.addPrimitive(
      {
        attributes,
        mode: 0,
        extensions: {
          KHR_gaussian_splatting: options.extension ?? { kernel: 'ellipse', colorSpace: 'srgb_rec709_display' },
        },
      },
      mesh,
    );
  }

  /**
   * A primitive whose splats are the SPZ file `spz` (KHR_gaussian_splatting_compression_spz_2), with placeholder
   * accessors (no buffer view) of `count` elements, as the draft's example has them.
   */
  addSpzPrimitive(
    spz: Uint8Array,
    count: number,
    mesh?: number,
    name = 'KHR_gaussian_splatting_compression_spz_2',
  ): number {
    const bufferView = this.addView(spz);
    const placeholder = (type: string) => {
      this.json.accessors.push({ componentType: GL.FLOAT, count, type });
      return this.json.accessors.length - 1;
    };
    this.useExtension(name, true);
    return this.addPrimitive(
      {
        attributes: {
          POSITION: placeholder('VEC3'),
          'KHR_gaussian_splatting:ROTATION': placeholder('VEC4'),
          'KHR_gaussian_splatting:SCALE': placeholder('VEC3'),
          'KHR_gaussian_splatting:OPACITY': placeholder('SCALAR'),
          'KHR_gaussian_splatting:SH_DEGREE_0_COEF_0': placeholder('VEC3'),
        },
        mode: 0,
        extensions: {
          KHR_gaussian_splatting: {
            kernel: 'ellipse',
            colorSpace: 'srgb_rec709_display',
            extensions: { [name]: { bufferView } },
          },
        },
      },
      mesh,
    );
  }

  addPrimitive(primitive: GltfPrimitive, mesh?: number): number {
    if (mesh === undefined) {
      this.json.meshes.push({ primitives: [primitive] });
      return this.json.meshes.length - 1;
    }
    this.json.meshes[mesh].primitives.push(primitive);
    return mesh;
  }

  addNode(node: GltfNode): number {
    this.json.nodes.push(node);
    return this.json.nodes.length - 1;
  }

  /** Sets the default scene to these root nodes (or, with none given, one node per mesh, untransformed). */
  scene(roots?: number[]): this {
    const nodes = roots ?? this.json.meshes.map((_, mesh) => this.addNode({ mesh }));
    this.json.scenes = [{ nodes }];
    this.json.scene = 0;
    return this;
  }

  /** Buffer 0's bytes. */
  binary(): Uint8Array {
    return this.bin.slice(0, this.binLength);
  }

  /** A .glb; `lie` bends its structure for hostile tests. */
  glb(lie: { jsonChunkLength?: number; binChunkBytes?: number; version?: number; jsonText?: string } = {}): Uint8Array {
    if (!this.json.scenes) this.scene();
    const text = lie.jsonText ?? JSON.stringify(this.json);
    const jsonBytes = new TextEncoder().encode(text);
    const jsonLength = align4(jsonBytes.length);
    const bin = this.binary().subarray(0, lie.binChunkBytes ?? this.binLength);
    const binLength = align4(bin.length);
    const total = 12 + 8 + jsonLength + (bin.length > 0 ? 8 + binLength : 0);
    const out = new Uint8Array(total);
    const view = new DataView(out.buffer);
    view.setUint32(0, 0x46546c67, true);
    view.setUint32(4, lie.version ?? 2, true);
    view.setUint32(8, total, true);
    view.setUint32(12, lie.jsonChunkLength ?? jsonLength, true);
    view.setUint32(16, 0x4e4f534a, true);
    out.fill(0x20, 20, 20 + jsonLength);
    out.set(jsonBytes, 20);
    if (bin.length > 0) {
      const at = 20 + jsonLength;
      view.setUint32(at, binLength, true);
      view.setUint32(at + 4, 0x004e4942, true);
      out.set(bin, at + 8);
    }
    return out;
  }

  /** A .gltf (JSON) whose buffer 0 is a base64 data: URI or the external file `uri` (returned in `files`). */
  gltf(mode: 'data-uri' | 'external', uri = 'splats.bin'): { json: Uint8Array; files: Map<string, Uint8Array> } {
    if (!this.json.scenes) this.scene();
    const doc: GltfJson = structuredClone(this.json);
    const files = new Map<string, Uint8Array>();
    if (mode === 'external') {
      doc.buffers[0].uri = uri;
      files.set(uri, this.binary());
    } else {
      doc.buffers[0].uri = `data:application/octet-stream;base64,${Buffer.from(this.binary()).toString('base64')}`;
    }
    return { json: new TextEncoder().encode(JSON.stringify(doc, null, 2)), files };
  }
}
