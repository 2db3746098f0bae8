import { describe, expect, it } from 'vitest';
import { PlyStreamParser, parsePly } from '../../src/loader/ply-parser.ts';
import { RelightError } from '../../src/errors.ts';
import { SH_C0 } from '../../src/loader/splat-cloud.ts';
import {
  floatElement,
  gaussianProperties,
  randomRow,
  rng,
  writePly,
  type TestElement,
  type TestFormat,
} from '../helpers/ply-writer.ts';
import { expectCode } from '../helpers/expect-code.ts';

const sigmoid = (x: number) => 1 / (1 + Math.exp(-x));
const FORMATS: TestFormat[] = ['binary_little_endian', 'binary_big_endian', 'ascii'];

function sceneRows(names: string[], n: number, seed = 1): number[][] {
  const r = rng(seed);
  return Array.from({ length: n }, () => randomRow(names, r));
}

describe('PLY parser', () => {
  it('applies the reference activations: sigmoid opacity, exp scale, normalised quaternion, 0.5 + C0·f_dc', () => {
    const names = gaussianProperties();
    const row = names.map(() => 0);
    const set = (n: string, v: number) => (row[names.indexOf(n)] = v);
    set('x', 1.5);
    set('y', -2);
    set('z', 3);
    set('f_dc_0', 1);
    set('f_dc_1', -1);
    set('f_dc_2', 0.25);
    set('opacity', 0.7);
    set('scale_0', -3);
    set('scale_1', -2);
    set('scale_2', 0.5);
    set('rot_0', 2);
    set('rot_1', 0);
    set('rot_2', 0);
    set('rot_3', 2);
    const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, [row])]));
    expect(cloud.kind).toBe('3dgs');
    expect(Array.from(cloud.positions)).toEqual([1.5, -2, 3]);
    expect(cloud.opacities[0]).toBeCloseTo(sigmoid(0.7), 6);
    expect(cloud.scales[0]).toBeCloseTo(Math.exp(-3), 7);
    expect(cloud.scales[2]).toBeCloseTo(Math.exp(0.5), 6);
    expect(cloud.rotations[0]).toBeCloseTo(Math.SQRT1_2, 6);
    expect(cloud.rotations[3]).toBeCloseTo(Math.SQRT1_2, 6);
    expect(cloud.colors[0]).toBeCloseTo(0.5 + SH_C0, 6);
    expect(cloud.colors[1]).toBeCloseTo(0.5 - SH_C0, 6);
    expect(cloud.colors[2]).toBeCloseTo(0.5 + 0.25 * SH_C0, 6);
  });

  it.each(FORMATS)('reads every scalar type and alias in %s', (format) => {
    // One property of each type carries a field the loader uses; values fit every type exactly.
    const types: [string, string, number][] = [
      ['x', 'char', -7],
      ['y', 'uchar', 200],
      ['z', 'short', -3000],
      ['f_dc_0', 'ushort', 60000],
      ['f_dc_1', 'int', -100000],
      ['f_dc_2', 'uint', 3000000000],
      ['opacity', 'float', 0.25],
      ['scale_0', 'double', -1.125],
      ['scale_1', 'int8', -2],
      ['scale_2', 'uint8', 1],
      ['rot_0', 'int16', 3],
      ['rot_1', 'uint16', 0],
      ['rot_2', 'int32', 0],
      ['rot_3', 'uint32', 4],
      ['nx', 'float32', 0],
      ['ny', 'float64', 0],
    ];
    const element: TestElement = {
      name: 'vertex',
      properties: types.map(([name, type]) => ({ name, type })),
      rows: [types.map(([, , v]) => v)],
    };
    const { cloud } = parsePly(writePly(format, [element]));
    expect(Array.from(cloud.positions)).toEqual([-7, 200, -3000]);
    expect(cloud.colors[0]).toBeCloseTo(0.5 + SH_C0 * 60000, 2);
    expect(cloud.colors[1]).toBeCloseTo(0.5 - SH_C0 * 100000, 2);
    expect(cloud.colors[2]).toBeCloseTo(0.5 + SH_C0 * 3e9, -3);
    expect(cloud.opacities[0]).toBeCloseTo(sigmoid(0.25), 6);
    expect(cloud.scales[0]).toBeCloseTo(Math.exp(-1.125), 6);
    expect(cloud.scales[1]).toBeCloseTo(Math.exp(-2), 6);
    expect(cloud.rotations[0]).toBeCloseTo(0.6, 6);
    expect(cloud.rotations[3]).toBeCloseTo(0.8, 6);
  });

  it('gives identical splats for little-endian, big-endian and ASCII files of the same data', () => {
    const names = gaussianProperties({ shRest: 9 });
    const rows = sceneRows(names, 50).map((r) => r.map((v) => Math.fround(v)));
    const clouds = FORMATS.map((f) => parsePly(writePly(f, [floatElement(names, rows)])).cloud);
    for (const c of clouds.slice(1)) {
      expect(Array.from(c.positions)).toEqual(Array.from(clouds[0].positions));
      expect(Array.from(c.shRest!)).toEqual(Array.from(clouds[0].shRest!));
      expect(Array.from(c.rotations)).toEqual(Array.from(clouds[0].rotations));
    }
  });

  it('maps properties by name, not by position', () => {
    const names = gaussianProperties({ shRest: 24 });
    const rows = sceneRows(names, 20);
    const shuffled = [...names.keys()].sort((a, b) => ((a * 7919) % 31) - ((b * 7919) % 31));
    const a = parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud;
    const b = parsePly(
      writePly('binary_little_endian', [
        floatElement(
          shuffled.map((i) => names[i]),
          rows.map((r) => shuffled.map((i) => r[i])),
        ),
      ]),
    ).cloud;
    expect(Array.from(b.positions)).toEqual(Array.from(a.positions));
    expect(Array.from(b.colors)).toEqual(Array.from(a.colors));
    expect(Array.from(b.shRest!)).toEqual(Array.from(a.shRest!));
    expect(Array.from(b.scales)).toEqual(Array.from(a.scales));
  });

  it('reorders f_rest from channel-major (file) to per-coefficient RGB triplets', () => {
    const names = gaussianProperties({ shRest: 9 });
    const row = names.map(() => 0);
    row[names.indexOf('rot_0')] = 1;
    for (let c = 0; c < 3; c++) for (let k = 0; k < 3; k++) row[names.indexOf(`f_rest_${c * 3 + k}`)] = 10 * c + k;
    const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, [row])]));
    expect(Array.from(cloud.shRest!)).toEqual([0, 10, 20, 1, 11, 21, 2, 12, 22]);
  });

  it.each([
    [0, 0],
    [9, 1],
    [24, 2],
    [45, 3],
  ])('reports SH degree from %i f_rest properties', (rest, degree) => {
    const names = gaussianProperties({ shRest: rest });
    const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, sceneRows(names, 3))]));
    expect(cloud.shDegree).toBe(degree);
    expect(cloud.shRest?.length ?? 0).toBe(rest * 3);
  });

  it('rejects an f_rest count that is no SH degree', () => {
    const names = gaussianProperties({ shRest: 12 });
    expectCode(
      () => parsePly(writePly('binary_little_endian', [floatElement(names, sceneRows(names, 2))])),
      'ply-bad-sh-count',
    );
  });

  it('recognises 3DGS, 2DGS surfels and Ref-Gaussian by their properties', () => {
    const kinds: [string[], string][] = [
      [gaussianProperties(), '3dgs'],
      [gaussianProperties({ scales: 2 }), '2dgs'],
      [gaussianProperties({ scales: 2, material: true, shRest: 45 }), 'ref-gaussian'],
    ];
    for (const [names, kind] of kinds) {
      const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, sceneRows(names, 4))]));
      expect(cloud.kind).toBe(kind);
      expect(cloud.scaleComponents).toBe(kind === '3dgs' ? 3 : 2);
      expect(cloud.material !== null).toBe(kind === 'ref-gaussian');
    }
  });

  it('keeps only the material the renderer uses, activated by sigmoid', () => {
    const names = gaussianProperties({ scales: 2, material: true });
    const row = sceneRows(names, 1)[0];
    const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, [row.map(Math.fround)])]));
    const v = (n: string) => Math.fround(row[names.indexOf(n)]);
    expect(cloud.material!.reflectance[0]).toBeCloseTo(sigmoid(v('refl_strength')), 6);
    expect(cloud.material!.roughness[0]).toBeCloseTo(sigmoid(v('roughness')), 6);
    expect(cloud.material!.albedo[2]).toBeCloseTo(sigmoid(v('ori_color_2')), 6);
    expect(Object.keys(cloud.material!).sort()).toEqual(['albedo', 'reflectance', 'roughness']);
  });

  it('lists a missing required property by name', () => {
    const names = gaussianProperties().filter((n) => n !== 'rot_2');
    const e = expectCode(
      () => parsePly(writePly('binary_little_endian', [floatElement(names, sceneRows(names, 1))])),
      'ply-missing-property',
    );
    expect(e.message).toContain('rot_2');
  });

  it('skips non-vertex elements by their declared size, before and after the vertices', () => {
    const names = gaussianProperties();
    const rows = sceneRows(names, 10);
    const chunk: TestElement = {
      name: 'chunk',
      properties: ['min_x', 'min_y', 'min_z', 'max_x'].map((n) => ({ name: n, type: 'float' })),
      rows: [
        [1, 2, 3, 4],
        [5, 6, 7, 8],
      ],
    };
    const listBefore: TestElement = {
      name: 'camera',
      properties: [
        { name: 'id', type: 'uchar' },
        { name: 'data', type: 'float', list: { countType: 'uchar', itemType: 'double' } },
      ],
      rows: [
        [1, [1, 2, 3]],
        [2, []],
        [3, [9]],
      ],
    };
    const faces: TestElement = {
      name: 'face',
      properties: [{ name: 'vertex_indices', type: 'int', list: { countType: 'uchar', itemType: 'int' } }],
      rows: [[[0, 1, 2]]],
    };
    for (const format of FORMATS) {
      const plain = parsePly(writePly(format, [floatElement(names, rows)])).cloud;
      const mixed = parsePly(writePly(format, [chunk, listBefore, floatElement(names, rows), faces])).cloud;
      expect(mixed.count).toBe(10);
      expect(Array.from(mixed.positions)).toEqual(Array.from(plain.positions));
    }
  });

  it('parses the same result whatever the chunk boundaries', () => {
    const names = gaussianProperties({ shRest: 9, scales: 2, material: true });
    const chunk: TestElement = { name: 'chunk', properties: [{ name: 'a', type: 'double' }], rows: [[1], [2], [3]] };
    for (const format of FORMATS) {
      const bytes = writePly(format, [chunk, floatElement(names, sceneRows(names, 40))], {
        comments: ['made by a test'],
      });
      const whole = parsePly(bytes).cloud;
      for (const size of [1, 3, 7, 100, 1123]) {
        const parser = new PlyStreamParser({ totalBytes: bytes.length });
        for (let i = 0; i < bytes.length; i += size) parser.push(bytes.subarray(i, i + size));
        const { cloud } = parser.finish();
        expect(cloud.count).toBe(whole.count);
        expect(Array.from(cloud.positions)).toEqual(Array.from(whole.positions));
        expect(Array.from(cloud.material!.albedo)).toEqual(Array.from(whole.material!.albedo));
      }
    }
  });

  it('accepts CRLF headers, comments and obj_info lines', () => {
    const names = gaussianProperties();
    const rows = sceneRows(names, 2);
    const lf = writePly('binary_little_endian', [floatElement(names, rows)]);
    const body = lf.subarray(new TextDecoder('latin1').decode(lf).indexOf('end_header\n') + 11);
    const header = [
      'ply',
      'format binary_little_endian 1.0',
      'comment made by hand',
      'obj_info scanner 3',
      `element vertex 2`,
      ...names.map((n) => `property float ${n}`),
      'end_header',
      '',
    ].join('\r\n');
    const bytes = new Uint8Array([...new TextEncoder().encode(header), ...body]);
    const { header: parsed, cloud } = parsePly(bytes);
    expect(cloud.count).toBe(2);
    expect(Array.from(cloud.positions)).toEqual(Array.from(parsePly(lf).cloud.positions));
    expect(parsed.comments).toEqual(['made by hand', 'scanner 3']);
  });

  it('drops and counts splats with NaN, infinite positions or zero quaternions, and keeps saturated logits', () => {
    const names = gaussianProperties();
    const rows = sceneRows(names, 6);
    rows[0][names.indexOf('x')] = NaN;
    rows[1][names.indexOf('f_dc_1')] = Infinity;
    rows[2][names.indexOf('scale_0')] = 1e30; // exp overflows float32: unusable
    for (const k of ['rot_0', 'rot_1', 'rot_2', 'rot_3']) rows[3][names.indexOf(k)] = 0;
    rows[4][names.indexOf('opacity')] = Infinity; // sigmoid(+Inf) = 1: a fully opaque splat
    for (const format of FORMATS) {
      const { cloud } = parsePly(writePly(format, [floatElement(names, rows)]));
      expect(cloud.dropped).toEqual({ nan: 3, zeroQuaternion: 1 });
      expect(cloud.count).toBe(2);
      expect(cloud.saturatedLogits).toBe(1);
      expect(Array.from(cloud.opacities)).toContain(1);
    }
  });

  it('keeps an infinite material logit as its exact limit, and drops a NaN one', () => {
    const names = gaussianProperties({ scales: 2, material: true });
    const rows = sceneRows(names, 3);
    rows[0][names.indexOf('refl_strength')] = -Infinity;
    rows[0][names.indexOf('ori_color_2')] = Infinity;
    rows[1][names.indexOf('roughness')] = NaN;
    const { cloud } = parsePly(writePly('binary_little_endian', [floatElement(names, rows)]));
    expect(cloud.count).toBe(2);
    expect(cloud.dropped.nan).toBe(1);
    expect(cloud.saturatedLogits).toBe(1);
    expect(cloud.material!.reflectance[0]).toBe(0);
    expect(cloud.material!.albedo[2]).toBe(1);
  });

  it('fails when every splat is dropped instead of returning an empty scene', () => {
    const names = gaussianProperties();
    const rows = sceneRows(names, 2).map((r) => r.map(() => NaN));
    expectCode(() => parsePly(writePly('binary_little_endian', [floatElement(names, rows)])), 'ply-empty');
  });
});

describe('PLY parser on bad input', () => {
  const names = gaussianProperties();
  const good = writePly('binary_little_endian', [floatElement(names, sceneRows(names, 100))]);

  it('rejects a header that promises more vertices than the file holds, before allocating, naming both sizes', () => {
    const lying = writePly('binary_little_endian', [
      { ...floatElement(names, sceneRows(names, 3)), declaredCount: 2_000_000_000 },
    ]);
    const before = process.memoryUsage().arrayBuffers;
    const e = expectCode(() => parsePly(lying, { maxSplats: Number.MAX_SAFE_INTEGER }), 'ply-truncated');
    expect(process.memoryUsage().arrayBuffers - before).toBeLessThan(16 << 20);
    expect(e.message).toMatch(/\d{9,} bytes/);
    expect(e.message).toContain(String(lying.length));
  });

  it('reports a stream that ends early as truncated, growing storage only as data arrives', () => {
    const lying = writePly('binary_little_endian', [
      { ...floatElement(names, sceneRows(names, 3)), declaredCount: 1_000_000_000 },
    ]);
    const parser = new PlyStreamParser({ maxSplats: Number.MAX_SAFE_INTEGER });
    const before = process.memoryUsage().arrayBuffers;
    parser.push(lying);
    expect(process.memoryUsage().arrayBuffers - before).toBeLessThan(64 << 20);
    expectCode(() => parser.finish(), 'ply-truncated');
  });

  it('reports a file cut inside the vertex data as truncated', () => {
    expectCode(() => parsePly(good.subarray(0, good.length - 10)), 'ply-truncated');
    const parser = new PlyStreamParser();
    parser.push(good.subarray(0, good.length - 10));
    expectCode(() => parser.finish(), 'ply-truncated');
  });

  it('refuses more vertices than the configured limit', () => {
    expectCode(() => parsePly(good, { maxSplats: 99 }), 'ply-too-many-splats');
  });

  it('rejects garbage, a missing end_header, an unknown format and a list in the vertex element', () => {
    const r = rng(7);
    const garbage = Uint8Array.from({ length: 100_000 }, () => Math.floor(r() * 256));
    expectCode(() => parsePly(garbage), 'ply-not-ply');
    expectCode(() => parsePly(new Uint8Array(0)), 'ply-not-ply');
    const noEnd = new TextEncoder().encode('ply\nformat binary_little_endian 1.0\n' + 'comment x\n'.repeat(8000));
    expectCode(() => parsePly(noEnd), 'ply-missing-end-header');
    const shortNoEnd = new TextEncoder().encode('ply\nformat ascii 1.0\nelement vertex 1\n');
    expectCode(() => parsePly(shortNoEnd), 'ply-missing-end-header');
    const text = new TextDecoder('latin1').decode(good);
    const swap = (a: string, b: string) => Uint8Array.from(text.replace(a, b), (c) => c.charCodeAt(0));
    expectCode(() => parsePly(swap('binary_little_endian', 'binary_middle_endian')), 'ply-unknown-format');
    expectCode(() => parsePly(swap('property float x', 'property list uchar float x')), 'ply-list-in-vertex');
    expectCode(() => parsePly(swap('property float x', 'property quad x')), 'ply-unknown-type');
    expectCode(() => parsePly(swap('element vertex 100', 'element vertex -5')), 'ply-malformed-header');
    expectCode(() => parsePly(swap('element vertex', 'element points')), 'ply-no-vertex-element');
  });

  it('rejects ASCII rows with missing values or non-numbers', () => {
    const ascii = writePly('ascii', [floatElement(names, sceneRows(names, 3))]);
    const text = new TextDecoder().decode(ascii);
    const lines = text.split('\n');
    const body = lines.indexOf('end_header') + 1;
    const short = [...lines];
    short[body] = short[body].split(' ').slice(1).join(' ');
    expectCode(() => parsePly(new TextEncoder().encode(short.join('\n'))), 'ply-malformed-body');
    const word = [...lines];
    word[body] = word[body].replace(/^\S+/, 'banana');
    expectCode(() => parsePly(new TextEncoder().encode(word.join('\n'))), 'ply-malformed-body');
  });

  it('never throws anything but a RelightError on corrupted files', () => {
    const r = rng(3);
    for (let trial = 0; trial < 200; trial++) {
      const bytes = good.slice(0, Math.floor(r() * good.length));
      for (let k = 0; k < 5; k++) bytes[Math.floor(r() * bytes.length)] = Math.floor(r() * 256);
      try {
        parsePly(bytes);
      } catch (e) {
        expect(e).toBeInstanceOf(RelightError);
      }
    }
  });
});
