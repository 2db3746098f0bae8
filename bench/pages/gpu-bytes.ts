// GPU memory accounting for bench pages: wraps GPUDevice.createBuffer / createTexture (and destroy) so a page can
// read how many bytes of buffers and textures each device holds, whichever library allocated them. Installed
// before any device exists; texture sizes are texel counts over every mip and layer times the format's texel size.

const TEXEL_BYTES: Readonly<Record<string, number>> = {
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
  r32float: 4,
  r32uint: 4,
  rg16float: 4,
  rg16uint: 4,
  rgb10a2unorm: 4,
  rg11b10ufloat: 4,
  depth24plus: 4,
  'depth24plus-stencil8': 4,
  depth32float: 4,
  rgba16float: 8,
  rgba16uint: 8,
  rg32float: 8,
  rg32uint: 8,
  rgba32float: 16,
  rgba32uint: 16,
  depth16unorm: 2,
};

const live = new WeakMap<GPUDevice, Map<object, number>>();
/** Formats whose texel size the table does not know (counted as 4 bytes). */
export const unknownFormats = new Set<string>();

function record(device: GPUDevice, resource: object, bytes: number): void {
  let m = live.get(device);
  if (!m) live.set(device, (m = new Map()));
  m.set(resource, bytes);
}

function textureBytes(d: GPUTextureDescriptor): number {
  const size = d.size as GPUExtent3DDict | number[];
  const [w, h, layers] = Array.isArray(size)
    ? [size[0], size[1] ?? 1, size[2] ?? 1]
    : [size.width, size.height ?? 1, size.depthOrArrayLayers ?? 1];
  const texel = TEXEL_BYTES[d.format];
  if (texel === undefined) unknownFormats.add(d.format);
  let texels = 0;
  for (let m = 0; m < (d.mipLevelCount ?? 1); m++)
    texels += Math.max(1, w >> m) * Math.max(1, h >> m) * (d.dimension === '3d' ? Math.max(1, layers >> m) : layers);
  return texels * (texel ?? 4) * (d.sampleCount ?? 1);
}

export function installGpuByteCounter(): void {
  const proto = GPUDevice.prototype as GPUDevice & { __counted?: boolean };
  if (proto.__counted) return;
  proto.__counted = true;
  const createBuffer = proto.createBuffer,
    createTexture = proto.createTexture;
  proto.createBuffer = function (this: GPUDevice, d: GPUBufferDescriptor) {
    const b = createBuffer.call(this, d);
    const device = this;
    record(device, b, d.size);
    const destroy = b.destroy.bind(b);
    b.destroy = () => {
      live.get(device)?.delete(b);
      destroy();
    };
    return b;
  };
  proto.createTexture = function (this: GPUDevice, d: GPUTextureDescriptor) {
    const t = createTexture.call(this, d);
    const device = this;
    record(device, t, textureBytes(d));
    const destroy = t.destroy.bind(t);
    t.destroy = () => {
      live.get(device)?.delete(t);
      destroy();
    };
    return t;
  };
}

/** Bytes of the buffers and textures `device` created and has not destroyed. */
export function liveGpuBytes(device: GPUDevice): number {
  let sum = 0;
  for (const v of live.get(device)?.values() ?? []) sum += v;
  return sum;
}
