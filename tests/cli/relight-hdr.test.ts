import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { relight } from '../helpers/run-relight.ts';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';

const repo = resolve(import.meta.dirname, '../..');
const park = join(repo, 'public/hdri/park.hdr');
let dir: string;

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'relight-hdr-'));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('relight hdr', () => {
  it('reports size, orientation, exposure, per-channel radiance and sanitised counts as JSON', async () => {
    const { code, stdout, stderr } = await relight('hdr', park, '--json');
    expect(stderr).toBe('');
    expect(code).toBe(0);
    const s = JSON.parse(stdout);
    expect(Object.keys(s)).toEqual(['width', 'height', 'orientation', 'exposure', 'min', 'max', 'mean', 'sanitized']);
    expect(s).toMatchObject({
      width: 512,
      height: 256,
      orientation: '-Y +X',
      exposure: 1,
      sanitized: { nan: 0, inf: 0, negative: 0 },
    });
    expect(s.min).toEqual([0, 0, 0]);
    expect(s.max).toHaveLength(3);
    expect(Math.abs(s.max[2] - 11800) / 11800).toBeLessThan(0.01); // the pure-blue sun
    expect(s.max[0]).toBeLessThan(100);
    for (const m of s.mean) expect(m).toBeGreaterThan(0);
  });

  it('prints the same facts readably without --json', async () => {
    const { code, stdout } = await relight('hdr', park);
    expect(code).toBe(0);
    expect(stdout).toMatch(/size:\s+512 × 256/);
    expect(stdout).toMatch(/orientation:\s+-Y \+X/);
    expect(stdout).toMatch(/exposure:\s+1\b/);
    expect(stdout).toMatch(/max radiance:\s+\(40\.375, 33\.875, 11808\)/);
    expect(stdout).toMatch(/sanitised:\s+0 NaN, 0 Inf, 0 negative/);
  });

  it('writes the decoded image as a little-endian PFM, bottom row first', async () => {
    const out = join(dir, 'park.pfm');
    const { code } = await relight('hdr', park, '--pfm', out, '--json');
    expect(code).toBe(0);
    const pfm = readFileSync(out);
    const header = 'PF\n512 256\n-1.0\n';
    expect(pfm.subarray(0, header.length).toString('latin1')).toBe(header);
    expect(pfm.length).toBe(header.length + 512 * 256 * 12);
    // The file's first texel is the picture's bottom-left one: in a standard file, the first pixel of the last scanline.
    const hdr = readFileSync(park);
    const lastScanline = hdr.length - 512 * 4; // the bundled files are flat
    const [m, e] = [hdr[lastScanline], hdr[lastScanline + 3]];
    const red = e === 0 ? 0 : (m + 0.5) * 2 ** (e - 136);
    expect(pfm.readFloatLE(header.length)).toBe(Math.fround(red));
  });

  it('applies EXPOSURE in the summary and the PFM, and counts what the sanitiser replaced', async () => {
    const file = join(dir, 'exposed.hdr');
    const head = '#?RGBE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=0\n\n+Y 1 +X 2\n';
    writeFileSync(file, Buffer.concat([Buffer.from(head, 'latin1'), Buffer.from([100, 50, 25, 130, 0, 0, 0, 0])]));
    const out = join(dir, 'exposed.pfm');
    const { code, stdout } = await relight('hdr', file, '--json', '--pfm', out);
    expect(code).toBe(0);
    const s = JSON.parse(stdout);
    expect(s).toMatchObject({
      width: 2,
      height: 1,
      orientation: '+Y +X',
      exposure: 0,
      sanitized: { nan: 1, inf: 1, negative: 0 },
    });
    expect(s.max).toEqual([0, 0, 0]); // +Inf → brightest finite value of its channel (none), NaN → 0
    const pfm = readFileSync(out);
    const at = 'PF\n2 1\n-1.0\n'.length;
    expect(pfm.readFloatLE(at)).toBe(Infinity); // written before sanitising
    expect(pfm.readFloatLE(at + 12)).toBeNaN();
  });

  it('fails with exit code 2 and one line naming the problem on bad input', async () => {
    const garbage = join(dir, 'garbage.hdr');
    writeFileSync(garbage, 'hello world, not an HDR file');
    const truncated = join(dir, 'truncated.hdr');
    writeFileSync(truncated, readFileSync(park).subarray(0, 300_000));
    const xyze = join(dir, 'xyze.hdr');
    writeFileSync(xyze, '#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n\x80\x80\x80\x80');
    const huge = join(dir, 'huge.hdr');
    writeFileSync(huge, '#?RADIANCE\n\n-Y 100000 +X 100000\n');
    for (const [file, code] of [
      [garbage, 'image-unknown'],
      [truncated, 'rgbe-truncated'],
      [xyze, 'rgbe-unsupported-format'],
      [huge, 'rgbe-too-large'],
      [join(dir, 'missing.hdr'), 'fetch-failed'],
    ] as const) {
      const r = await relight('hdr', file, '--json');
      expect(r.code).toBe(2);
      expect(r.stdout).toBe('');
      expect(r.stderr.trim().split('\n')).toHaveLength(1);
      expect(r.stderr).toContain(code);
    }
    const t = await relight('hdr', truncated);
    expect(t.stderr).toContain('scanline 146 of 256');
  });

  it('prints the usage for a missing file argument, an unknown option or --pfm without a path', async () => {
    for (const args of [['hdr'], ['hdr', park, '--frobnicate'], ['hdr', park, '--pfm'], ['hdr', park, park]]) {
      const r = await relight(...args);
      expect(r.code).toBe(2);
      expect(r.stderr).toMatch(/usage: relight inspect .*\n.*relight hdr <file\.hdr> \[--json\] \[--pfm out\.pfm\]/);
    }
  });
});
