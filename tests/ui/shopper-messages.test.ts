import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { ERROR_FAMILY } from '../../src/ui/error-families.ts';
import { errorType } from '../../src/ui/error-types.ts';
import { shopperMessage } from '../../src/ui/shopper-messages.ts';
import type { RelightErrorCode } from '../../src/viewer/index.ts';

/**
 * Defect 5 of issue 17: what a shopper reads over the view never holds a code or a technical term, and a lost
 * device never says the browser lacks WebGPU. The codes come from src/errors.ts's text, so a new code is walked
 * here with no edit.
 */
const ERRORS_TS = readFileSync(join(import.meta.dirname, '../../src/errors.ts'), 'utf8');
const union = ERRORS_TS.slice(
  ERRORS_TS.indexOf('export type RelightErrorCode'),
  ERRORS_TS.indexOf(';', ERRORS_TS.indexOf('export type RelightErrorCode')),
);
const CODES = [...union.matchAll(/\|\s*'([a-z0-9-]+)'/g)].map((m) => m[1]) as RelightErrorCode[];

/** Words a shopper should never meet: formats, APIs, programmer terms, and anything code-shaped. */
const TECHNICAL = [
  /\b(WebGPU|WebGL|GPU|PLY|SPZ|SOG|glTF|HDR|RGBE|EXR|URL|HTTP|CORS|JSON|JS)\b/i,
  /\b(fetch|parse|parser|decode|decoder|shader|buffer|texture|worker|attribute|option|exception|undefined|null|NaN|code|error)\b/i,
  /[a-z]+-[a-z]+/i, // a code's spelling (ply-not-ply), or any hyphenated jargon
  /[(){}[\]<>=_/\\`$]/, // codes in brackets, markup, paths
  /\d/, // numbers (a status, a size); "3D" is taken out first, as plain words
];

describe('shopper messages', () => {
  it('reads every code from src/errors.ts (and each has a family)', () => {
    expect(CODES.length).toBeGreaterThan(30);
    expect(CODES).toContain('ply-not-ply');
    expect(CODES).toContain('device-lost');
    expect([...CODES].sort()).toEqual(Object.keys(ERROR_FAMILY).sort());
  });

  it('no message holds a code or a technical token', () => {
    const bad: string[] = [];
    for (const code of CODES) {
      for (const fatal of [true, false]) {
        const words = shopperMessage(code, fatal);
        if (words === null) continue;
        for (const other of CODES) if (words.includes(other)) bad.push(`${code}: "${words}" names ${other}`);
        for (const token of TECHNICAL)
          if (token.test(words.replaceAll('3D', ''))) bad.push(`${code}: "${words}" matches ${token}`);
        if (!/^[A-Z].*[.…]$/.test(words)) bad.push(`${code}: "${words}" is not a sentence`);
      }
    }
    expect(bad).toEqual([]);
  });

  it('every failure a shopper should know of has words; settings and replaced loads have none', () => {
    for (const code of CODES) {
      const quiet = ['bad-attribute', 'bad-option', 'bad-camera', 'aborted'].includes(code);
      for (const fatal of [true, false]) expect(shopperMessage(code, fatal) === null, code).toBe(quiet);
    }
  });

  it('a lost device says the display was reset, never that the browser lacks something', () => {
    for (const fatal of [true, false]) {
      const words = shopperMessage('device-lost', fatal)!;
      expect(words).toMatch(/reset/);
      expect(words).not.toMatch(/needs|browser|WebGPU/i);
    }
    expect(shopperMessage('device-lost', false)).toMatch(/coming back/);
    expect(shopperMessage('device-lost', true)).toMatch(/[Rr]eload/);
  });

  it('one message per family: file, network, lighting, device reset, no WebGPU, too large are all different', () => {
    const samples: RelightErrorCode[] = [
      'ply-not-ply',
      'fetch-failed',
      'rgbe-truncated',
      'device-lost',
      'webgpu-unavailable',
      'ply-too-many-splats',
    ];
    const words = samples.map((c) => shopperMessage(c, true));
    expect(new Set(words).size).toBe(samples.length);
    // A new environment that fails while the product stays on screen is about the lighting only.
    expect(shopperMessage('fetch-failed', false)).toMatch(/lighting/);
    expect(shopperMessage('rgbe-truncated', false)).toMatch(/lighting/);
    expect(shopperMessage('fetch-failed', true)).not.toMatch(/lighting/);
  });
});

describe('error event types (model-viewer names where the meaning is the same)', () => {
  it('maps each code family onto one type', () => {
    expect(errorType('fetch-failed', true)).toBe('loadfailure');
    expect(errorType('ply-not-ply', true)).toBe('loadfailure');
    expect(errorType('rgbe-bad-scanline', false)).toBe('loadfailure');
    expect(errorType('archive-too-large', true)).toBe('loadfailure');
    expect(errorType('device-lost', false)).toBe('webglcontextlost');
    expect(errorType('webgpu-unavailable', true)).toBe('webgpuunavailable');
    expect(errorType('bad-attribute', false)).toBe('invalidsetting');
    expect(errorType('internal', true)).toBe('renderfailure');
    for (const code of CODES) expect(typeof errorType(code, true)).toBe('string');
  });
});
