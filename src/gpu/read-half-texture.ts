import { fromHalf } from '../loader/half.ts';

/**
 * Reads one mip level of a half-float texture back (copyTextureToBuffer with 256-byte row padding) and decodes it:
 * `channels` values per texel, every layer, index ((layer·height + row)·width + col)·channels + c.
 */
export async function readHalfTextureLevel(device: GPUDevice, texture: GPUTexture, channels: number, level = 0): Promise<Float32Array> {
  const width = Math.max(1, texture.width >> level), height = Math.max(1, texture.height >> level);
  const layers = texture.depthOrArrayLayers;
  const bytesPerRow = Math.ceil((width * channels * 2) / 256) * 256;
  const size = bytesPerRow * height * layers;
  const staging = device.createBuffer({ label: 'readHalfTextureLevel.staging', size, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
  try {
    const encoder = device.createCommandEncoder({ label: 'readHalfTextureLevel.encoder' });
    encoder.copyTextureToBuffer({ texture, mipLevel: level }, { buffer: staging, bytesPerRow, rowsPerImage: height }, [width, height, layers]);
    device.queue.submit([encoder.finish()]);
    await staging.mapAsync(GPUMapMode.READ);
    const raw = new Uint16Array(staging.getMappedRange().slice(0));
    const out = new Float32Array(width * height * layers * channels);
    for (let row = 0; row < height * layers; row++) {
      const src = (row * bytesPerRow) / 2, dst = row * width * channels;
      for (let i = 0; i < width * channels; i++) out[dst + i] = fromHalf(raw[src + i]);
    }
    return out;
  } finally {
    staging.destroy();
  }
}
