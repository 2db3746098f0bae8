// The environment dispatcher (src/ibl/environment-decode.ts) and the LDR path in Node: formats are told apart by
// their bytes (never a name), PNG / JPEG / WebP decode to the sRGB EOTF of their code values with the documented
// highlight expansion above the knee, saturated photos stay finite, and bad input fails with its code.
import { describe, expect, it } from 'vitest';
import { encode as encodePng } from 'fast-png';
import { encode as encodeJpeg } from 'jpeg-js';
import { decodeEnvironmentBytes, detectEnvironmentFormat } from '../../src/ibl/environment-decode.ts';
import { DEFAULT_HIGHLIGHT_PEAK, HIGHLIGHT_KNEE } from '../../src/ibl/ldr/ldr-linearize.ts';
import { srgbDecode, writeExr, writeWebp } from '../helpers/environment-writers.ts';

const W = 32,
  H = 16;

/** Code values: a ramp of every 8th level across, one row per channel mix, and a clipped white corner. */
function codes(): Uint8Array {
  const rgba = new Uint8Array(W * H * 4);
  for (let y = 0; y < H; y++) {
    for (let x = 0; x < W; x++) {
      const v = Math.min(255, x * 8 + (y % 4));
      const i = (y * W + x) * 4;
      rgba.set([v, (v * 3) % 256, 255 - v, 255], i);
    }
  }
  rgba.set([255, 255, 255, 255], 0);
  return rgba;
}

/** The documented inverse display transform, derived here again: EOTF, then f(Y) = Y + (peak − 1)·t³ above the knee. */
function expected(r: number, g: number, b: number, peak = DEFAULT_HIGHLIGHT_PEAK): [number, number, number] {
  const lin = [r, g, b].map((c) => srgbDecode(c / 255));
  const m = 0.2126 * lin[0]! + 0.7152 * lin[1]! + 0.0722 * lin[2]!;
  if (m <= HIGHLIGHT_KNEE || peak === 1) return lin as [number, number, number];
  const t = (m - HIGHLIGHT_KNEE) / (1 - HIGHLIGHT_KNEE);
  const k = (m + (peak - 1) * t ** 3) / m;
  return lin.map((v) => v * k) as [number, number, number];
}

function worstRelative(data: Float32Array, rgba: Uint8Array, peak?: number): number {
  let worst = 0;
  for (let i = 0; i < W * H; i++) {
    const want = expected(rgba[i * 4]!, rgba[i * 4 + 1]!, rgba[i * 4 + 2]!, peak);
    for (let c = 0; c < 3; c++)
      worst = Math.max(worst, Math.abs(data[i * 3 + c]! - want[c]!) / Math.max(want[c]!, 1e-3));
  }
  return worst;
}

describe('environment format detection', () => {
  it('tells every format by its first bytes', async () => {
    const rgba = codes();
    expect(detectEnvironmentFormat(new TextEncoder().encode('#?RADIANCE\n'))).toBe('rgbe');
    expect(detectEnvironmentFormat(writeExr(1, 1, [{ name: 'R', type: 'half', values: [1] }]))).toBe('exr');
    expect(detectEnvironmentFormat(encodePng({ width: W, height: H, data: rgba, channels: 4 }))).toBe('png');
    expect(detectEnvironmentFormat(new Uint8Array(encodeJpeg({ width: W, height: H, data: rgba }).data))).toBe('jpeg');
    expect(detectEnvironmentFormat(await writeWebp(W, H, rgba, true))).toBe('webp');
    const avif = new Uint8Array(32);
    avif.set([0, 0, 0, 24, ...new TextEncoder().encode('ftypavif'), 0, 0, 0, 0, ...new TextEncoder().encode('mif1')]);
    expect(detectEnvironmentFormat(avif)).toBe('avif');
    expect(detectEnvironmentFormat(new TextEncoder().encode('<html>'))).toBeNull();
  });

  it('fails on unknown bytes with image-unknown, showing what they start with', async () => {
    await expect(decodeEnvironmentBytes(new Uint8Array([1, 2, 3, 4]))).rejects.toMatchObject({
      code: 'image-unknown',
      message: expect.stringContaining('01 02 03 04'),
    });
    await expect(decodeEnvironmentBytes(new Uint8Array(0))).rejects.toMatchObject({ code: 'image-unknown' });
  });
});

describe('LDR environments in Node', () => {
  it('PNG (8-bit RGBA): the sRGB EOTF of each code value, highlights expanded above the knee', async () => {
    const rgba = codes();
    const image = await decodeEnvironmentBytes(encodePng({ width: W, height: H, data: rgba, channels: 4 }));
    expect([image.format, image.width, image.height]).toEqual(['png', W, H]);
    expect(worstRelative(image.data, rgba)).toBeLessThan(1e-6);
    expect(Array.from(image.data.subarray(0, 3))).toEqual(Array(3).fill(DEFAULT_HIGHLIGHT_PEAK)); // the clipped corner
  });

  it('highlightPeak 1 is the plain EOTF; the expansion is continuous at the knee and monotonic', async () => {
    const rgba = codes();
    const png = encodePng({ width: W, height: H, data: rgba, channels: 4 });
    const plain = await decodeEnvironmentBytes(png, { highlightPeak: 1 });
    expect(worstRelative(plain.data, rgba, 1)).toBeLessThan(1e-6);
    expect(plain.data[0]).toBe(1);
    // A grey ramp through every code: strictly increasing after expansion, and equal to the EOTF up to the knee.
    const ramp = new Uint8Array(256 * 3).map((_, i) => Math.floor(i / 3));
    const grey = await decodeEnvironmentBytes(encodePng({ width: 256, height: 1, data: ramp, channels: 3 }));
    for (let v = 1; v < 256; v++) expect(grey.data[v * 3]!).toBeGreaterThan(grey.data[(v - 1) * 3]!);
    const knee = Math.floor(255 * 0.906); // sRGB code just below linear 0.8
    expect(grey.data[knee * 3]).toBeCloseTo(srgbDecode(knee / 255), 6);
    await expect(decodeEnvironmentBytes(png, { highlightPeak: 0.5 })).rejects.toMatchObject({ code: 'bad-option' });
  });

  it('PNG 16-bit grey keeps its precision', async () => {
    const data = new Uint16Array(W * H).map((_, i) => (i * 97) % 60000);
    const image = await decodeEnvironmentBytes(encodePng({ width: W, height: H, data, channels: 1, depth: 16 }), {
      highlightPeak: 1,
    });
    for (const i of [0, 5, 77, 300]) expect(image.data[i * 3]).toBeCloseTo(srgbDecode(data[i]! / 65535), 6);
  });

  it('JPEG (jpeg-js) of flat regions decodes within two code values of what was written', async () => {
    const rgba = new Uint8Array(W * H * 4);
    for (let i = 0; i < W * H; i++) rgba.set(i % W < 16 ? [40, 120, 200, 255] : [250, 250, 250, 255], i * 4);
    const image = await decodeEnvironmentBytes(
      new Uint8Array(encodeJpeg({ width: W, height: H, data: rgba }, 100).data),
    );
    expect(image.format).toBe('jpeg');
    const at = (x: number) => Array.from(image.data.subarray((8 * W + x) * 3, (8 * W + x) * 3 + 3));
    const tol = (want: number[]) => want.map((v) => v * 0.05 + 1e-3);
    at(4).forEach((v, c) =>
      expect(Math.abs(v - expected(40, 120, 200)[c]!)).toBeLessThan(tol(expected(40, 120, 200))[c]!),
    );
    at(28).forEach((v, c) =>
      expect(Math.abs(v - expected(250, 250, 250)[c]!)).toBeLessThan(tol(expected(250, 250, 250))[c]!),
    );
  });

  it('WebP (libwebp, lossless) decodes exactly', async () => {
    const rgba = codes();
    const image = await decodeEnvironmentBytes(await writeWebp(W, H, rgba, true));
    expect(image.format).toBe('webp');
    expect(worstRelative(image.data, rgba)).toBeLessThan(1e-6);
  });

  it('an all-white (saturated) photo stays finite: every texel at the peak', async () => {
    const white = new Uint8Array(W * H * 4).fill(255);
    const image = await decodeEnvironmentBytes(encodePng({ width: W, height: H, data: white, channels: 4 }));
    expect(image.data.every((v) => v === DEFAULT_HIGHLIGHT_PEAK)).toBe(true);
  });

  it('refuses a declared size over the limit before decoding, and names AVIF as browser-only', async () => {
    const png = encodePng({ width: W, height: H, data: codes(), channels: 4 });
    await expect(decodeEnvironmentBytes(png, { maxPixels: 100 })).rejects.toMatchObject({ code: 'image-too-large' });
    const huge = png.slice();
    new DataView(huge.buffer).setUint32(16, 1 << 16); // IHDR width and height: 2^32 pixels declared
    new DataView(huge.buffer).setUint32(20, 1 << 16);
    await expect(decodeEnvironmentBytes(huge)).rejects.toMatchObject({ code: 'image-too-large' });
    const jpeg = new Uint8Array(encodeJpeg({ width: W, height: H, data: codes() }).data);
    await expect(decodeEnvironmentBytes(jpeg, { maxPixels: 100 })).rejects.toMatchObject({ code: 'image-too-large' });
    const avif = new Uint8Array(64);
    avif.set([0, 0, 0, 16, ...new TextEncoder().encode('ftypavif'), 0, 0, 0, 0]);
    avif.set([0, 0, 0, 20, ...new TextEncoder().encode('ispe'), 0, 0, 0, 0, 0, 0, 0, 32, 0, 0, 0, 16], 16);
    await expect(decodeEnvironmentBytes(avif)).rejects.toMatchObject({ code: 'image-unsupported' });
  });

  it('corrupt image bodies fail as image-malformed', async () => {
    const png = encodePng({ width: W, height: H, data: codes(), channels: 4 });
    const bad = png.slice();
    bad.fill(0x42, 40, bad.length - 12);
    await expect(decodeEnvironmentBytes(bad)).rejects.toMatchObject({ code: 'image-malformed' });
    const jpeg = new Uint8Array(encodeJpeg({ width: W, height: H, data: codes() }).data);
    await expect(decodeEnvironmentBytes(jpeg.subarray(0, 200))).rejects.toMatchObject({ code: 'image-malformed' });
  });
});
