// The OpenEXR reader (src/ibl/exr/exr-decoder.ts) through the environment dispatcher: every supported
// compression and sample type gives back the written values, unsupported files fail with a code naming why, and
// sizes are checked before anything is allocated; non-finite samples never reach the IBL's input.
import { describe, expect, it } from 'vitest';
import { decodeEnvironmentBytes } from '../../src/ibl/environment-decode.ts';
import { sanitizeRadiance } from '../../src/ibl/rgbe/rgbe-sanitize.ts';
import { fromHalf, toHalf } from '../../src/util/half.ts';
import { writeExr, type ExrCompression } from '../helpers/environment-writers.ts';

const W = 37,
  H = 21; // not multiples of the 16-line ZIP block or of anything else

/** A smooth gradient with a sun (values from 0.01 to 2000) plus a flat run, so RLE and zlib both have work. */
function pixel(x: number, y: number, c: number): number {
  if (x < 6) return 0.25;
  const sun = (x - 25) ** 2 + (y - 8) ** 2 < 6 ? 2000 : 0;
  return 0.01 + ((x + 3 * y + 7 * c) % 50) / 10 + sun;
}

function channelValues(c: number): Float32Array {
  const v = new Float32Array(W * H);
  for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) v[y * W + x] = pixel(x, y, c);
  return v;
}

async function expectCode(p: Promise<unknown>, code: string, message?: RegExp) {
  const e = await p.then(
    () => null,
    (err: unknown) => err as { code?: string; message?: string },
  );
  expect(e?.code).toBe(code);
  if (message) expect(e?.message).toMatch(message);
}

describe('OpenEXR environments', () => {
  for (const compression of ['none', 'rle', 'zips', 'zip'] as ExrCompression[]) {
    for (const type of ['half', 'float'] as const) {
      it(`reads ${type} RGBA with ${compression}: every sample as written, top row first, alpha dropped`, async () => {
        const channels = ['R', 'G', 'B'].map((name, c) => ({ name, type, values: channelValues(c) }));
        channels.push({ name: 'A', type, values: new Float32Array(W * H).fill(0.5) });
        const image = await decodeEnvironmentBytes(writeExr(W, H, channels, compression));
        expect([image.format, image.width, image.height]).toEqual(['exr', W, H]);
        let worst = 0;
        for (let y = 0; y < H; y++) {
          for (let x = 0; x < W; x++) {
            for (let c = 0; c < 3; c++) {
              const want = type === 'half' ? fromHalf(toHalf(pixel(x, y, c))) : Math.fround(pixel(x, y, c));
              worst = Math.max(worst, Math.abs(image.data[(y * W + x) * 3 + c]! - want));
            }
          }
        }
        expect(worst).toBe(0);
      });
    }
  }

  it('reads a luminance-only (Y) file as grey', async () => {
    const image = await decodeEnvironmentBytes(writeExr(W, H, [{ name: 'Y', type: 'half', values: channelValues(0) }]));
    expect(Array.from(image.data.subarray(3 * 10, 3 * 11))).toEqual(Array(3).fill(fromHalf(toHalf(pixel(10, 0, 0)))));
  });

  it('passes NaN, ±Inf and negative half samples through, and sanitising leaves only finite, non-negative radiance', async () => {
    const r = channelValues(0);
    r[0] = NaN;
    r[1] = Infinity;
    r[2] = -Infinity;
    r[3] = -5;
    r[4] = 65504; // HALF_MAX
    const channels = [
      { name: 'R', type: 'half' as const, values: r },
      { name: 'G', type: 'half' as const, values: channelValues(1) },
      { name: 'B', type: 'half' as const, values: channelValues(2) },
    ];
    const image = await decodeEnvironmentBytes(writeExr(W, H, channels, 'zip'));
    expect(Number.isNaN(image.data[0])).toBe(true);
    expect(image.data[3]).toBe(Infinity);
    const counts = sanitizeRadiance(image.data);
    expect(counts).toEqual({ nan: 1, inf: 2, negative: 1 });
    expect(image.data.every((v) => Number.isFinite(v) && v >= 0)).toBe(true);
    expect(image.data[3]).toBe(65504); // +Inf → the channel's largest finite value
  });

  it('names the compression it does not read, and refuses tiled files', async () => {
    const rgb = ['R', 'G', 'B'].map((name, c) => ({ name, type: 'half' as const, values: channelValues(c) }));
    const piz = writeExr(W, H, rgb, 'none');
    const at = findAttributeValue(piz, 'compression');
    for (const [code, name] of [
      [4, 'PIZ'],
      [5, 'PXR24'],
      [8, 'DWAA'],
      [9, 'DWAB'],
    ] as const) {
      piz[at] = code;
      await expectCode(decodeEnvironmentBytes(piz), 'exr-unsupported', new RegExp(name));
    }
    const tiled = writeExr(W, H, rgb, 'none');
    tiled[5] |= 0x02;
    await expectCode(decodeEnvironmentBytes(tiled), 'exr-unsupported', /tiled/);
  });

  it('refuses a data window over the pixel limit before allocating, and reports truncation and corrupt chunks', async () => {
    const rgb = ['R', 'G', 'B'].map((name, c) => ({ name, type: 'half' as const, values: channelValues(c) }));
    const file = writeExr(W, H, rgb, 'zip');
    const huge = file.slice();
    const box = findAttributeValue(huge, 'dataWindow');
    new DataView(huge.buffer).setInt32(box + 8, 1 << 20, true);
    new DataView(huge.buffer).setInt32(box + 12, 1 << 20, true);
    await expectCode(decodeEnvironmentBytes(huge), 'exr-too-large');
    await expectCode(decodeEnvironmentBytes(file, { maxPixels: 100 }), 'exr-too-large');
    await expectCode(decodeEnvironmentBytes(file.subarray(0, file.length - 20)), 'exr-truncated');
    await expectCode(decodeEnvironmentBytes(file.subarray(0, 40)), 'exr-truncated');
    const corrupt = file.slice();
    corrupt.fill(0x55, corrupt.length - 30, corrupt.length - 4);
    await expectCode(decodeEnvironmentBytes(corrupt), 'exr-malformed');
  });

  it('names the channels of a file with no colour', async () => {
    const file = writeExr(W, H, [{ name: 'Z', type: 'float', values: channelValues(0) }]);
    await expectCode(decodeEnvironmentBytes(file), 'exr-unsupported', /has Z/);
  });
});

/** Offset of an attribute's value in a written header. */
function findAttributeValue(file: Uint8Array, name: string): number {
  const key = new TextEncoder().encode(`${name}\0`);
  for (let i = 8; i < file.length; i++) {
    if (key.every((b, k) => file[i + k] === b)) {
      let at = i + key.length;
      while (file[at] !== 0) at++;
      return at + 1 + 4;
    }
  }
  throw new Error(`no attribute ${name}`);
}
