// Gain-map (UltraHDR / Adobe) JPEGs: a file written here from known HDR values (SDR base + gain map by the inverse
// of the spec's math, MPF index, hdrgm XMP) decodes back to those values at full HDR capacity; bad metadata fails as
// gainmap-malformed; the largest boost allowed stays finite.
import { describe, expect, it } from 'vitest';
import { decodeEnvironmentBytes } from '../../src/ibl/environment-decode.ts';
import { findGainMap, parseGainMapXmp } from '../../src/ibl/gainmap/gainmap-container.ts';
import { type GainMapParams, writeGainMapJpeg } from '../helpers/environment-writers.ts';

const W = 64,
  H = 32;
const BLOCK = 16; // flat 16×16 regions: JPEG's 4:2:0 chroma and 8×8 DCT keep them near exact

/** Known radiance per region: from deep shadow through a white wall to a 40× lamp, coloured. */
const REGIONS: readonly [number, number, number][] = [
  [0.02, 0.03, 0.05],
  [0.2, 0.2, 0.2],
  [0.9, 0.7, 0.5],
  [1, 1, 1],
  [3, 2.5, 2],
  [8, 8, 8],
  [20, 12, 6],
  [40, 40, 40],
];

const PARAMS: GainMapParams = {
  gainMapMin: 0,
  gainMapMax: Math.log2(41),
  gamma: 1,
  offsetSdr: 1 / 64,
  offsetHdr: 1 / 64,
  hdrCapacityMin: 0,
  hdrCapacityMax: Math.log2(41),
};

function hdrPicture(): Float32Array {
  const data = new Float32Array(W * H * 3);
  for (let y = 0; y < H; y++) {
    for (let x = 0; x < W; x++) {
      const region = REGIONS[Math.floor(y / BLOCK) * (W / BLOCK) + Math.floor(x / BLOCK)]!;
      data.set(region, (y * W + x) * 3);
    }
  }
  return data;
}

describe('gain-map JPEG environments', () => {
  it('finds the gain map through MPF and reads its hdrgm parameters', () => {
    const file = writeGainMapJpeg(hdrPicture(), W, H, PARAMS);
    const found = findGainMap(file);
    expect(found).not.toBeNull();
    expect(found!.metadata.gainMapMax[0]).toBeCloseTo(PARAMS.gainMapMax, 6);
    expect(found!.metadata.offsetSdr).toEqual([1 / 64, 1 / 64, 1 / 64]);
    expect(found!.metadata.baseRenditionIsHdr).toBe(false);
  });

  it('decodes to the HDR values it was written from, within 3% at every region centre', async () => {
    const image = await decodeEnvironmentBytes(writeGainMapJpeg(hdrPicture(), W, H, PARAMS));
    expect([image.format, image.width, image.height]).toEqual(['gainmap-jpeg', W, H]);
    REGIONS.forEach((want, r) => {
      const x = (r % (W / BLOCK)) * BLOCK + BLOCK / 2,
        y = Math.floor(r / (W / BLOCK)) * BLOCK + BLOCK / 2;
      for (let c = 0; c < 3; c++) {
        const got = image.data[(y * W + x) * 3 + c]!;
        expect(Math.abs(got - want[c]!) / want[c]!, `region ${r} channel ${c}: ${got} for ${want[c]}`).toBeLessThan(
          0.03,
        );
      }
    });
    // The same file's base alone (a plain JPEG reader) tops out at 1: the gain map is what brings the lamp back.
    expect(Math.max(...image.data)).toBeGreaterThan(35);
  });

  it('stays finite at the largest boost the metadata may ask for (2^32), clamping nothing to NaN', async () => {
    const params = { ...PARAMS, gainMapMin: 0, gainMapMax: 32, hdrCapacityMax: 32 };
    const bright = new Float32Array(W * H * 3).fill(2 ** 31);
    const image = await decodeEnvironmentBytes(writeGainMapJpeg(bright, W, H, params));
    expect(image.data.every((v) => Number.isFinite(v) && v >= 0)).toBe(true);
    expect(Math.max(...image.data)).toBeGreaterThan(2 ** 30);
  });

  it('reads rdf:Seq per-channel values and rejects metadata that breaks the spec', () => {
    const seq = (name: string, v: number[]) =>
      `<hdrgm:${name}><rdf:Seq>${v.map((x) => `<rdf:li>${x}</rdf:li>`).join('')}</rdf:Seq></hdrgm:${name}>`;
    const meta = parseGainMapXmp(
      `<rdf:Description hdrgm:Version="1.0" hdrgm:HDRCapacityMax="3">${seq('GainMapMax', [1, 2, 3])}${seq('GainMapMin', [0, 0.5, 1])}</rdf:Description>`,
    );
    expect(meta?.gainMapMax).toEqual([1, 2, 3]);
    expect(meta?.gainMapMin).toEqual([0, 0.5, 1]);
    expect(meta?.gamma).toEqual([1, 1, 1]);
    expect(parseGainMapXmp('<x hdrgm:Other="1"/>')).toBeNull();
    for (const bad of [
      'hdrgm:GainMapMax="1" hdrgm:GainMapMin="2"',
      'hdrgm:GainMapMax="40"',
      'hdrgm:GainMapMax="2" hdrgm:Gamma="0"',
      'hdrgm:GainMapMax="2" hdrgm:HDRCapacityMax="0"',
      'hdrgm:GainMapMax="x"',
      'hdrgm:GainMapMax="2" hdrgm:BaseRenditionIsHDR="maybe"',
    ]) {
      expect(() => parseGainMapXmp(`<x hdrgm:Version="1.0" ${bad}/>`), bad).toThrow(
        expect.objectContaining({ code: 'gainmap-malformed' }),
      );
    }
  });

  it('fails as gainmap-malformed when the MPF index points past the file', async () => {
    const file = writeGainMapJpeg(hdrPicture(), W, H, PARAMS);
    const cut = file.subarray(0, file.length - 100);
    await expect(decodeEnvironmentBytes(cut)).rejects.toMatchObject({ code: 'gainmap-malformed' });
  });
});
