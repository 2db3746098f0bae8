// Read-back of half-float textures for the IBL tests: copyTextureToBuffer with 256-byte row padding, halves
// decoded to float32.
import { fromHalf } from '../../src/loader/half.ts';
import { readBuffer, withErrorScopes } from '../gpu/webgpu-common.ts';

/**
 * The halves of one mip level of `texture` (`channels` halves per texel), every layer, unpadded and decoded:
 * index ((layer·height + row)·width + col)·channels + c.
 */
export async function readHalfTexture(device: GPUDevice, texture: GPUTexture, channels: number, level = 0): Promise<Float32Array> {
  const width = Math.max(1, texture.width >> level), height = Math.max(1, texture.height >> level);
  const layers = texture.depthOrArrayLayers;
  const rowBytes = width * channels * 2;
  const bytesPerRow = Math.ceil(rowBytes / 256) * 256;
  const buffer = device.createBuffer({ label: 'readHalfTexture', size: bytesPerRow * height * layers, usage: GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST });
  try {
    await withErrorScopes(device, 'readHalfTexture copy', () => {
      const enc = device.createCommandEncoder({ label: 'readHalfTexture' });
      enc.copyTextureToBuffer({ texture, mipLevel: level }, { buffer, bytesPerRow, rowsPerImage: height }, [width, height, layers]);
      device.queue.submit([enc.finish()]);
    });
    const raw = new Uint16Array(await readBuffer(device, buffer, buffer.size));
    const out = new Float32Array(width * height * layers * channels);
    for (let layer = 0; layer < layers; layer++) {
      for (let row = 0; row < height; row++) {
        const src = ((layer * height + row) * bytesPerRow) / 2;
        const dst = (layer * height + row) * width * channels;
        for (let i = 0; i < width * channels; i++) out[dst + i] = fromHalf(raw[src + i]);
      }
    }
    return out;
  } finally {
    buffer.destroy();
  }
}
