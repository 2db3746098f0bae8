// The CLI on environments beyond .hdr (tests/fixtures/environments/): `relight hdr` summarises each format by its
// bytes (the HDR ones keep the sky's 60× sun, the photos clip it to the highlight peak), writes PFM for any of them
// and names what it cannot read; `relight ibl-report` measures an EXR as it does a .hdr.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { copyFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { relight } from '../helpers/run-relight.ts';

const fixtures = resolve(import.meta.dirname, '../fixtures/environments');
let dir: string;
beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'relight-env-'));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('relight hdr and ibl-report on other environment formats', () => {
  it.each([
    // The lossy photos blur the 3-pixel sun below full clip, so their peak lands under the expansion's 16.
    ['sky.exr', 'exr', 59, 61],
    ['sky-gainmap.jpg', 'gainmap-jpeg', 55, 62],
    ['sky.png', 'png', 15.99, 16],
    ['sky.jpg', 'jpeg', 8, 16],
    ['sky.webp', 'webp', 8, 16],
  ])('summarises %s by its bytes as %s, max radiance from %d to %d', async (file, format, low, high) => {
    // Copied under a misleading name: the format comes from the bytes, never the extension.
    const path = join(dir, `${file}.hdr`);
    copyFileSync(join(fixtures, file), path);
    const { code, stdout, stderr } = await relight('hdr', path, '--json');
    expect(code, stderr).toBe(0);
    const s = JSON.parse(stdout);
    expect(s).toMatchObject({ format, width: 128, height: 64, sanitized: { nan: 0, inf: 0, negative: 0 } });
    expect(Math.max(...s.max)).toBeGreaterThanOrEqual(low);
    expect(Math.max(...s.max)).toBeLessThanOrEqual(high);
    for (const m of s.mean) expect(m).toBeGreaterThan(0.05);
  });

  it('writes the decoded EXR as PFM, and prints its format readably', async () => {
    const pfm = join(dir, 'sky.pfm');
    const { code } = await relight('hdr', join(fixtures, 'sky.exr'), '--pfm', pfm);
    expect(code).toBe(0);
    expect(readFileSync(pfm).subarray(0, 3).toString()).toBe('PF\n');
    const text = await relight('hdr', join(fixtures, 'sky-gainmap.jpg'));
    expect(text.stdout).toMatch(/format:\s+gain-map JPEG/);
  });

  it('names an AVIF as browser-only and a tiled EXR as unsupported, exit 2', async () => {
    const avif = join(dir, 'photo.avif');
    const box = Buffer.alloc(64);
    box.write('\0\0\0\x10ftypavif', 0, 'latin1');
    box.write('\0\0\0\x14ispe\0\0\0\0\0\0\0\x20\0\0\0\x10', 16, 'latin1');
    writeFileSync(avif, box);
    const tiled = join(dir, 'tiled.exr');
    const exr = Buffer.from(readFileSync(join(fixtures, 'sky.exr')));
    exr[5] |= 0x02;
    writeFileSync(tiled, exr);
    for (const [file, code] of [
      [avif, 'image-unsupported'],
      [tiled, 'exr-unsupported'],
    ] as const) {
      const r = await relight('hdr', file, '--json');
      expect(r.code).toBe(2);
      expect(r.stderr).toContain(code);
    }
  });

  it('ibl-report measures an EXR environment: every level finite', async () => {
    const { code, stdout, stderr } = await relight(
      'ibl-report',
      join(fixtures, 'sky.exr'),
      '--json',
      '--quick',
      '--base-size',
      '16',
      '--probes',
      '4',
    );
    expect(code, stderr).toBe(0);
    const r = JSON.parse(stdout);
    expect(r).toMatchObject({ width: 128, height: 64 });
    expect(Math.abs(r.maxRadiance - 60) / 60).toBeLessThan(0.01);
    for (const s of [...r.studio, ...r.studioDefault]) expect(Number.isFinite(s.relRmse)).toBe(true);
    for (const l of r.reference) expect(l.relRmse).toBeLessThan(0.005);
  }, 300_000);
});
