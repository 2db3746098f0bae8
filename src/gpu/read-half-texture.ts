import { fromHalf } from '../util/half.ts';

/**
 * Copies one mip level of `texture` to the CPU (copyTextureToBuffer with 256-byte row padding) and hands each
 * unpadded row of `bytesPerTexel`·width bytes to `decode`, rows in order (every layer, top row first).
 */
async function readTextureRows(
  device: GPUDevice,
  texture: GPUTexture,
  bytesPerTexel: number,
  level: number,
  decode: (row: DataView, index: number) => void,
): Promise<void> {
  const width = Math.max(1, texture.width >> level),
    height = Math.max(1, texture.height >> level);
  const layers = texture.depthOrArrayLayers;
  const bytesPerRow = Math.ceil((width * bytesPerTexel) / 256) * 256;
  const staging = device.createBuffer({
    label: 'readTextureRows.staging',
    size: bytesPerRow * height * layers,
    usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
  });
  try {
    const encoder = device.createCommandEncoder({ label: 'readTextureRows.encoder' });
    encoder.copyTextureToBuffer({ texture, mipLevel: level }, { buffer: staging, bytesPerRow, rowsPerImage: height }, [
      width,
      height,
      layers,
    ]);
    device.queue.submit([encoder.finish()]);
    await staging.mapAsync(GPUMapMode.READ);
    const raw = staging.getMappedRange().slice(0);
    for (let row = 0; row < height * layers; row++)
      decode(new DataView(raw, row * bytesPerRow, width * bytesPerTexel), row);
  } finally {
    staging.destroy();
  }
}

/**
 * Reads one mip level of a half-float texture back and decodes it: `channels` values per texel, every layer, index
 * ((layer·height + row)·width + col)·channels + c.
 */
export async function readHalfTextureLevel(
  device: GPUDevice,
  texture: GPUTexture,
  channels: number,
  level = 0,
): Promise<Float32Array> {
  const width = Math.max(1, texture.width >> level),
    height = Math.max(1, texture.height >> level);
  const out = new Float32Array(width * height * texture.depthOrArrayLayers * channels);
  await readTextureRows(device, texture, channels * 2, level, (row, r) => {
    const dst = r * width * channels;
    for (let i = 0; i < width * channels; i++) out[dst + i] = fromHalf(row.getUint16(2 * i, true));
  });
  return out;
}

/**
 * Reads mip 0 of an rgb10a2unorm texture back as four floats per texel (r, g, b in 1/1023 steps, a in 1/3), every
 * layer, index ((layer·height + row)·width + col)·4 + c.
 */
export async function readRgb10a2Texture(device: GPUDevice, texture: GPUTexture): Promise<Float32Array> {
  const width = texture.width;
  const out = new Float32Array(width * texture.height * texture.depthOrArrayLayers * 4);
  await readTextureRows(device, texture, 4, 0, (row, r) => {
    for (let x = 0; x < width; x++) {
      const v = row.getUint32(4 * x, true),
        o = (r * width + x) * 4;
      out[o] = (v & 0x3ff) / 1023;
      out[o + 1] = ((v >>> 10) & 0x3ff) / 1023;
      out[o + 2] = ((v >>> 20) & 0x3ff) / 1023;
      out[o + 3] = (v >>> 30) / 3;
    }
  });
  return out;
}
