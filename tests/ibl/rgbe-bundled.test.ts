import { describe, expect, it } from 'vitest';
import { readFileSync, readdirSync } from 'node:fs';
import { resolve } from 'node:path';
import { decodeRgbe, RgbeStreamDecoder } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { sanitizeRadiance } from '../../src/ibl/rgbe/rgbe-sanitize.ts';
import { radianceStats } from '../../src/ibl/rgbe/rgbe-stats.ts';

const dir = resolve(import.meta.dirname, '../../public/hdri');

// Peak radiance per file, from ../shared/hdri/README.md (also in public/hdri/ATTRIBUTION.md).
const PEAKS: Record<string, number> = {
  'studio.hdr': 3730,
  'apartment.hdr': 20.9,
  'city.hdr': 11.0,
  'park.hdr': 11800,
  'sunset.hdr': 801,
  'warehouse.hdr': 214,
  'night.hdr': 24.8,
  'forest.hdr': 64.6,
};

describe('bundled HDR environments', () => {
  it('ships the eight panoramas with their attribution', () => {
    const files = readdirSync(dir);
    expect(files.filter((f) => f.endsWith('.hdr')).sort()).toEqual(Object.keys(PEAKS).sort());
    const attribution = readFileSync(resolve(dir, 'ATTRIBUTION.md'), 'utf8');
    expect(attribution).toContain('CC0');
    expect(attribution).toContain('@pmndrs/assets');
    expect(attribution).toContain('1.7.0');
    for (const f of Object.keys(PEAKS)) expect(attribution).toContain(f);
  });

  it.each(Object.entries(PEAKS))(
    'decodes %s as a 512 × 256 standard-orientation panorama peaking at %s within 1 %',
    (file, peak) => {
      const img = decodeRgbe(readFileSync(resolve(dir, file)));
      expect([img.width, img.height]).toEqual([512, 256]);
      expect(img.header.orientation).toBe('-Y +X');
      expect(img.header.exposure).toBe(1);
      // RGBE holds neither NaN/Inf nor negatives (the source's negatives were clamped to 0 in the conversion).
      expect(sanitizeRadiance(img.data)).toEqual({ nan: 0, inf: 0, negative: 0 });
      const { min, max } = radianceStats(img);
      expect(Math.min(...min)).toBe(0);
      expect(Math.abs(Math.max(...max) - peak) / peak).toBeLessThan(0.01);
    },
  );

  it('finds the pure-blue sun of park.hdr in the upper half (the sky), so rows come out top first', () => {
    const img = decodeRgbe(readFileSync(resolve(dir, 'park.hdr')));
    let best = 0;
    for (let i = 0; i < img.width * img.height; i++) if (img.data[i * 3 + 2] > img.data[best * 3 + 2]) best = i;
    const [r, g, b] = img.data.subarray(best * 3, best * 3 + 3);
    expect(b).toBeGreaterThan(11000);
    expect(Math.max(r, g)).toBeLessThan(b / 100);
    expect(Math.floor(best / img.width)).toBeLessThan(img.height / 2);
  });

  it('decodes a bundled file identically from an ArrayBuffer and whatever the chunk size', () => {
    const bytes = readFileSync(resolve(dir, 'sunset.hdr'));
    const whole = decodeRgbe(bytes).data;
    const copy = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length);
    expect(decodeRgbe(copy).data).toEqual(whole); // a whole ArrayBuffer works too
    for (const size of [3, 4093, 65536]) {
      const d = new RgbeStreamDecoder({ totalBytes: bytes.length });
      for (let i = 0; i < bytes.length; i += size) d.push(bytes.subarray(i, i + size));
      expect(d.finish().data).toEqual(whole);
    }
  });
});
