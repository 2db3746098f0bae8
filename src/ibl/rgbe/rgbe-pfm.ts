import type { HdrImage } from './rgbe-image.ts';

/**
 * Writes a colour Portable Float Map: `PF\n<w> <h>\n-1.0\n` (a negative scale means little-endian), then float32
 * RGB scanlines from the bottom row to the top, as that format defines. Values are written as they are, NaN and
 * Inf included, so the file can be compared with other decoders' output.
 */
export function encodePfm(image: HdrImage): Uint8Array {
  const { width, height, data } = image;
  const header = new TextEncoder().encode(`PF\n${width} ${height}\n-1.0\n`);
  const rowBytes = width * 3 * 4;
  const out = new Uint8Array(header.length + rowBytes * height);
  out.set(header);
  const view = new DataView(out.buffer);
  const littleEndianHost = new Uint8Array(Uint16Array.of(1).buffer)[0] === 1;
  for (let row = 0; row < height; row++) {
    const src = data.subarray((height - 1 - row) * width * 3, (height - row) * width * 3);
    const at = header.length + row * rowBytes;
    if (littleEndianHost) {
      out.set(new Uint8Array(src.buffer, src.byteOffset, rowBytes), at);
    } else {
      for (let i = 0; i < src.length; i++) view.setFloat32(at + i * 4, src[i], true);
    }
  }
  return out;
}
