// Counts the GPU buffers and textures a page or a Node process holds, and their bytes, by wrapping the device's
// create and destroy methods. Tests use it to prove that loads, environment switches and device losses give
// back what they took (issue 18: "live GPU bytes back to the baseline"). Test-only: nothing under src/ imports it.
//
// A resource counts as live from its creation until destroy() is called on it, or its device is destroyed or lost
// (the GPU frees everything of a lost device). One dropped without destroy() is freed only when the garbage
// collector gets to it, so it stays counted as live, and is also listed as `collectedUndestroyed` once collected:
// a viewer should destroy what it made, not leave it to GC timing.

/** Bytes per texel (per block for compressed formats) of the formats this project and its tests create. */
const FORMAT_BYTES: Readonly<Record<string, number>> = {
  r8unorm: 1,
  r8uint: 1,
  rg8unorm: 2,
  r16float: 2,
  r16uint: 2,
  rgba8unorm: 4,
  'rgba8unorm-srgb': 4,
  bgra8unorm: 4,
  'bgra8unorm-srgb': 4,
  rgba8uint: 4,
  rg16float: 4,
  rg16uint: 4,
  r32float: 4,
  r32uint: 4,
  rgb10a2unorm: 4,
  rg11b10ufloat: 4,
  rgb9e5ufloat: 4,
  depth16unorm: 2,
  depth24plus: 4,
  'depth24plus-stencil8': 4,
  depth32float: 4,
  rgba16float: 8,
  rgba16uint: 8,
  rg32float: 8,
  rg32uint: 8,
  rgba32float: 16,
  rgba32uint: 16,
};

export type GpuResourceKind = 'buffer' | 'texture';

export interface GpuMemorySnapshot {
  readonly buffers: number;
  readonly textures: number;
  readonly bufferBytes: number;
  readonly textureBytes: number;
  /** bufferBytes + textureBytes. */
  readonly bytes: number;
  /** Resources the garbage collector took without destroy() having been called (still counted in the above). */
  readonly collectedUndestroyed: number;
  /** Texture formats missing from the size table (their textures are counted at 4 B a texel). */
  readonly unknownFormats: readonly string[];
}

export interface GpuMemoryTracker {
  /** What is live now, on one device or (by default) on every device the tracker has seen. */
  snapshot(device?: GPUDevice): GpuMemorySnapshot;
  /** Live bytes grouped by resource label (unlabelled ones under '(no label)'), largest first. */
  byLabel(device?: GPUDevice): { label: string; kind: GpuResourceKind; count: number; bytes: number }[];
  /** Puts the original methods back. */
  uninstall(): void;
}

interface Tracked {
  readonly kind: GpuResourceKind;
  readonly device: GPUDevice;
  readonly bytes: number;
  readonly label: string;
  /** Weak, so that a resource dropped without destroy() can be seen to be collected. */
  readonly resource: WeakRef<object>;
}

function extentOf(size: GPUExtent3D): [number, number, number] {
  if (Symbol.iterator in Object(size)) {
    const [w = 1, h = 1, d = 1] = [...(size as Iterable<number>)];
    return [w, h, d];
  }
  const s = size as GPUExtent3DDict;
  return [s.width, s.height ?? 1, s.depthOrArrayLayers ?? 1];
}

/** Bytes a texture of this descriptor occupies: every mip level, layer and sample. */
export function textureByteSize(desc: GPUTextureDescriptor, unknown?: Set<string>): number {
  const [width, height, depth] = extentOf(desc.size);
  let perTexel = FORMAT_BYTES[desc.format];
  if (perTexel === undefined) {
    unknown?.add(desc.format);
    perTexel = 4;
  }
  const is3d = desc.dimension === '3d';
  let texels = 0;
  for (let level = 0; level < (desc.mipLevelCount ?? 1); level++) {
    const w = Math.max(1, width >> level);
    const h = desc.dimension === '1d' ? 1 : Math.max(1, height >> level);
    const d = is3d ? Math.max(1, depth >> level) : depth;
    texels += w * h * d;
  }
  return texels * perTexel * (desc.sampleCount ?? 1);
}

/**
 * Wraps createBuffer, createTexture and destroy on `deviceProto` (GPUDevice.prototype in a page; in Node the
 * prototype of a Dawn device), and destroy on the buffer and texture prototypes as soon as the first of each is
 * made. Install it before the code under test creates anything.
 */
export function installGpuMemoryTracker(deviceProto: object): GpuMemoryTracker {
  const live = new Map<number, Tracked>();
  const ids = new WeakMap<object, number>();
  let nextId = 0;
  const unknownFormats = new Set<string>();
  const watchedDevices = new WeakSet<GPUDevice>();
  const restores: (() => void)[] = [];

  const patch = <T extends object>(proto: T, name: string, wrap: (orig: Function) => Function): void => {
    const own = Object.getOwnPropertyDescriptor(proto, name);
    const orig = (proto as Record<string, unknown>)[name];
    if (typeof orig !== 'function') throw new Error(`gpu-memory-tracker: ${name} is not a method here`);
    Object.defineProperty(proto, name, { value: wrap(orig), writable: true, configurable: true });
    restores.push(() => {
      if (own) Object.defineProperty(proto, name, own);
      else delete (proto as Record<string, unknown>)[name];
    });
  };

  const forgetDevice = (device: GPUDevice): void => {
    for (const [id, t] of live) if (t.device === device) live.delete(id);
  };
  const watch = (device: GPUDevice): void => {
    if (watchedDevices.has(device)) return;
    watchedDevices.add(device);
    void device.lost.then(() => forgetDevice(device));
  };

  const patchedResourceProtos = new WeakSet<object>();
  const trackDestroy = (resource: object): void => {
    const proto = Object.getPrototypeOf(resource) as object;
    if (patchedResourceProtos.has(proto)) return;
    patchedResourceProtos.add(proto);
    patch(
      proto,
      'destroy',
      (orig) =>
        function (this: object, ...args: unknown[]) {
          const id = ids.get(this);
          if (id !== undefined) live.delete(id);
          return orig.apply(this, args);
        },
    );
  };

  const record = (device: GPUDevice, resource: object, kind: GpuResourceKind, bytes: number, label?: string): void => {
    watch(device);
    trackDestroy(resource);
    const id = nextId++;
    ids.set(resource, id);
    live.set(id, { kind, device, bytes, label: label || '(no label)', resource: new WeakRef(resource) });
  };

  patch(
    deviceProto,
    'createBuffer',
    (orig) =>
      function (this: GPUDevice, desc: GPUBufferDescriptor) {
        const buffer = orig.call(this, desc) as GPUBuffer;
        record(this, buffer, 'buffer', desc.size, desc.label);
        return buffer;
      },
  );
  patch(
    deviceProto,
    'createTexture',
    (orig) =>
      function (this: GPUDevice, desc: GPUTextureDescriptor) {
        const texture = orig.call(this, desc) as GPUTexture;
        record(this, texture, 'texture', textureByteSize(desc, unknownFormats), desc.label);
        return texture;
      },
  );
  patch(
    deviceProto,
    'destroy',
    (orig) =>
      function (this: GPUDevice, ...args: unknown[]) {
        forgetDevice(this);
        return orig.apply(this, args);
      },
  );

  const entries = (device?: GPUDevice): Tracked[] =>
    [...live.values()].filter((t) => device === undefined || t.device === device);

  return {
    snapshot(device) {
      let buffers = 0;
      let textures = 0;
      let bufferBytes = 0;
      let textureBytes = 0;
      for (const t of entries(device)) {
        if (t.kind === 'buffer') {
          buffers++;
          bufferBytes += t.bytes;
        } else {
          textures++;
          textureBytes += t.bytes;
        }
      }
      const collectedUndestroyed = entries(device).filter((t) => t.resource.deref() === undefined).length;
      return {
        buffers,
        textures,
        bufferBytes,
        textureBytes,
        bytes: bufferBytes + textureBytes,
        collectedUndestroyed,
        unknownFormats: [...unknownFormats],
      };
    },
    byLabel(device) {
      const groups = new Map<string, { label: string; kind: GpuResourceKind; count: number; bytes: number }>();
      for (const t of entries(device)) {
        const key = `${t.kind}:${t.label}`;
        const g = groups.get(key) ?? { label: t.label, kind: t.kind, count: 0, bytes: 0 };
        g.count++;
        g.bytes += t.bytes;
        groups.set(key, g);
      }
      return [...groups.values()].sort((a, b) => b.bytes - a.bytes);
    },
    uninstall() {
      for (const restore of restores.reverse()) restore();
      restores.length = 0;
      live.clear();
    },
  };
}
