import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { encode as encodePng } from 'fast-png';
import { encode as encodeJpeg } from 'jpeg-js';
import { describe, expect, it } from 'vitest';
import { RelightError } from '../../src/errors.ts';
import { decodeEnvironmentBytes } from '../../src/ibl/environment-decode.ts';
import { checkLdrDensity, readLdrSize } from '../../src/ibl/ldr/ldr-size.ts';

/**
 * A photo's header may declare a picture far larger than its data can fill (found by the fuzzer: a 1.2 kB JPEG
 * whose frame said tens of megapixels made jpeg-js allocate 177 MB before failing; a PNG's IHDR does the same to
 * fast-png). Such sizes are refused as image-malformed when the size is read, before any decoder allocates.
 */
const fixture = (name: string) =>
  new Uint8Array(readFileSync(resolve(import.meta.dirname, '../fixtures/environments', name)));

const code = (fn: () => unknown): string => {
  try {
    fn();
    return 'ok';
  } catch (e) {
    return e instanceof RelightError ? e.code : `untyped: ${String(e)}`;
  }
};

/** The PNG with its IHDR's width and height replaced and every chunk's CRC recomputed (so only the size is wrong). */
function pngSized(png: Uint8Array, width: number, height: number): Uint8Array {
  const out = png.slice();
  const view = new DataView(out.buffer);
  view.setUint32(16, width);
  view.setUint32(20, height);
  // CRC-32 of IHDR's type and data (bytes 12 to 29), written after it.
  let c = 0xffffffff;
  for (let i = 12; i < 29; i++) {
    c ^= out[i];
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  }
  view.setUint32(29, (c ^ 0xffffffff) >>> 0);
  return out;
}

/** The JPEG with its first frame header's height and width replaced. */
function jpegSized(jpeg: Uint8Array, width: number, height: number): Uint8Array {
  const out = jpeg.slice();
  for (let at = 2; at + 9 <= out.length; at += 2 + ((out[at + 2] << 8) | out[at + 3])) {
    if (out[at + 1] >= 0xc0 && out[at + 1] <= 0xc2) {
      new DataView(out.buffer).setUint16(at + 5, height);
      new DataView(out.buffer).setUint16(at + 7, width);
      return out;
    }
  }
  throw new Error('no SOF');
}

describe('LDR environments: declared sizes the data cannot fill', () => {
  it('a PNG declaring 8000 × 8000 in 381 bytes is refused before decoding; the same size in honest data is read', async () => {
    const png = fixture('sky.png');
    const edited = pngSized(png, 8000, 8000);
    expect(code(() => checkLdrDensity(readLdrSize(edited, 'png'), edited, 'png'))).toBe('image-malformed');
    await expect(decodeEnvironmentBytes(pngSized(png, 8000, 8000))).rejects.toMatchObject({ code: 'image-malformed' });
    // A flat 2048 × 2048 RGB picture deflates far below the bound (1032 : 1) and is only checked against it.
    const flat = encodePng({ width: 2048, height: 2048, channels: 3, data: new Uint8Array(2048 * 2048 * 3) });
    expect(code(() => checkLdrDensity(readLdrSize(flat, 'png'), flat, 'png'))).toBe('ok');
  });

  it('a JPEG declaring 60 Mpx in 1.2 kB is refused; a flat 1024 × 1024 JPEG is within the bound and decodes', async () => {
    const jpeg = fixture('sky.jpg');
    const edited = jpegSized(jpeg, 8000, 7500);
    expect(code(() => checkLdrDensity(readLdrSize(edited, 'jpeg'), edited, 'jpeg'))).toBe('image-malformed');
    const flat = new Uint8Array(
      encodeJpeg({ width: 1024, height: 1024, data: new Uint8Array(1024 * 1024 * 4).fill(200) }, 100).data,
    );
    expect(flat.length * 512).toBeGreaterThan(1024 * 1024);
    const image = await decodeEnvironmentBytes(flat);
    expect([image.width, image.height]).toEqual([1024, 1024]);
  });
});
