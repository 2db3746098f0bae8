import { describe, expect, it } from 'vitest';
import { ATTRIBUTE_PROPERTIES, propertyTypeText } from '../../src/ui/element-properties.ts';
import { ELEMENT_ATTRIBUTES, OBSERVED_ATTRIBUTES } from '../../src/ui/element-attributes.ts';
import { DOWNLOAD_SHARE, LoadProgress } from '../../src/ui/load-progress.ts';
import { cropToAspect, idealAspect } from '../../src/ui/snapshot-crop.ts';
import { DEFAULT_OPTIONS, OPTION_ATTRIBUTES } from '../../src/viewer/options.ts';

/**
 * The property table is derived from both attribute tables (rows others add are covered with no edit here); the
 * browser test (tests/browser/element-api.test.ts) checks the accessors on the element.
 */
describe('attribute properties', () => {
  it('one property per observed attribute, named in camelCase, each name once', () => {
    expect(ATTRIBUTE_PROPERTIES.map((p) => p.attribute).sort()).toEqual([...OBSERVED_ATTRIBUTES].sort());
    for (const p of ATTRIBUTE_PROPERTIES) {
      expect(p.property).toMatch(/^[a-z][A-Za-z0-9]*$/);
      expect(p.property.replace(/[A-Z]/g, (c) => `-${c.toLowerCase()}`)).toBe(p.attribute);
    }
    expect(new Set(ATTRIBUTE_PROPERTIES.map((p) => p.property)).size).toBe(ATTRIBUTE_PROPERTIES.length);
  });

  it("an option's kind is its value's type; the element's own attributes declare theirs", () => {
    for (const [option, attribute] of Object.entries(OPTION_ATTRIBUTES)) {
      const p = ATTRIBUTE_PROPERTIES.find((q) => q.attribute === attribute)!;
      expect(p.option).toBe(option);
      const value: unknown = DEFAULT_OPTIONS[option as keyof typeof DEFAULT_OPTIONS];
      expect(p.kind).toBe(typeof value === 'number' || typeof value === 'boolean' ? typeof value : 'string');
    }
    for (const [attribute, row] of Object.entries(ELEMENT_ATTRIBUTES)) {
      expect(ATTRIBUTE_PROPERTIES.find((q) => q.attribute === attribute)!.kind).toBe(row.kind);
    }
    const kind = (a: string) => ATTRIBUTE_PROPERTIES.find((p) => p.attribute === a)!;
    expect(propertyTypeText(kind('exposure'))).toBe('number');
    expect(propertyTypeText(kind('camera-orbit'))).toBe('string');
    expect(propertyTypeText(kind('background'))).toBe('string | null');
    expect(propertyTypeText(kind('auto-rotate'))).toBe('boolean');
    expect(propertyTypeText(kind('camera-controls'))).toBe('boolean');
    expect(propertyTypeText(kind('src'))).toBe('string | null');
  });
});

describe('load progress (totalProgress)', () => {
  it('rises with the bytes to the download share, never falls, and ends at 1', () => {
    const p = new LoadProgress();
    const seen = [p.bytes(0, 1000), p.bytes(250, 1000), p.bytes(200, 1000), p.bytes(1000, 1000), p.done()];
    expect(seen).toEqual([0, 0.25 * DOWNLOAD_SHARE, 0.25 * DOWNLOAD_SHARE, DOWNLOAD_SHARE, 1]);
    p.reset();
    expect(p.current).toBe(0);
  });

  it('without a size it approaches the download share and never reaches it', () => {
    const p = new LoadProgress();
    let last = 0;
    for (const bytes of [1, 1e5, 1e6, 1e7, 1e8, 1e9]) {
      const v = p.bytes(bytes, null);
      expect(v).toBeGreaterThan(last);
      expect(v).toBeLessThan(DOWNLOAD_SHARE);
      last = v;
    }
  });
});

describe('idealAspect crop', () => {
  it("the scene's aspect is its widest horizontal extent over its height along the up axis", () => {
    const bounds = { min: [-2, -1, -0.5], max: [2, 1, 0.5] };
    expect(idealAspect(bounds, 'y')).toBeCloseTo(4 / 2);
    expect(idealAspect(bounds, '-y')).toBeCloseTo(4 / 2);
    expect(idealAspect(bounds, 'z')).toBeCloseTo(4 / 1);
    expect(idealAspect({ min: [0, 0, 0], max: [1, 0, 1] }, 'y')).toBeNull();
  });

  it('crops a wider frame to the aspect in width, a taller one in height, centred', () => {
    expect(cropToAspect(320, 240, 1)).toEqual({ x: 40, y: 0, width: 240, height: 240 });
    expect(cropToAspect(320, 240, 2)).toEqual({ x: 0, y: 40, width: 320, height: 160 });
    expect(cropToAspect(320, 240, 320 / 240)).toEqual({ x: 0, y: 0, width: 320, height: 240 });
    expect(cropToAspect(320, 240, null)).toEqual({ x: 0, y: 0, width: 320, height: 240 });
    expect(cropToAspect(100, 100, 1e-9)).toEqual({ x: 49, y: 0, width: 1, height: 100 });
  });
});
