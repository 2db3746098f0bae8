import { describe, expect, it } from 'vitest';
import { encodePfm } from '../../src/ibl/rgbe/rgbe-pfm.ts';

/** A minimal PFM reader, written from the format's definition: text header, then rows bottom to top. */
function readPfm(bytes: Uint8Array): { width: number; height: number; data: Float32Array } {
  // Three whitespace-terminated tokens, the last followed by exactly one whitespace byte.
  const tokens: string[] = [];
  let i = 0;
  while (tokens.length < 3) {
    let t = '';
    while (bytes[i] !== 0x0a && bytes[i] !== 0x20) t += String.fromCharCode(bytes[i++]);
    i++;
    if (t) tokens.push(t);
  }
  const [magic, w, h] = tokens;
  expect(magic).toBe('PF');
  let scale = '';
  while (bytes[i] !== 0x0a) scale += String.fromCharCode(bytes[i++]);
  i++;
  const width = Number(w);
  const height = Number(h);
  const little = Number(scale) < 0;
  const view = new DataView(bytes.buffer, bytes.byteOffset + i);
  expect(bytes.length - i).toBe(width * height * 12);
  const data = new Float32Array(width * height * 3);
  for (let row = 0; row < height; row++) {
    for (let k = 0; k < width * 3; k++) {
      // File row `row` is picture row height−1−row (bottom first).
      data[(height - 1 - row) * width * 3 + k] = view.getFloat32((row * width * 3 + k) * 4, little);
    }
  }
  return { width, height, data };
}

describe('PFM writer', () => {
  it('writes a little-endian colour PFM with rows bottom to top that an independent reader gets back exactly', () => {
    const width = 3;
    const height = 2;
    const data = Float32Array.from({ length: width * height * 3 }, (_, i) => (i + 1) * 0.1);
    data[4] = Infinity; // written as it is: the PFM is for comparing raw decoder output
    data[5] = NaN;
    const bytes = encodePfm({ width, height, data });
    const head = new TextDecoder().decode(bytes.subarray(0, 12));
    expect(head).toBe('PF\n3 2\n-1.0\n');
    const back = readPfm(bytes);
    expect([back.width, back.height]).toEqual([3, 2]);
    expect(Array.from(back.data)).toEqual(Array.from(data));
    // The first float in the file is the bottom-left texel's red.
    expect(new DataView(bytes.buffer, 12).getFloat32(0, true)).toBe(data[3 * width * (height - 1)]);
  });
});
