import { describe, expect, it } from 'vitest';
import { relight } from '../helpers/run-relight.ts';
import { join, resolve } from 'node:path';

const repo = resolve(import.meta.dirname, '../..');
const park = join(repo, 'public/hdri/park.hdr');

describe('relight ibl-report', () => {
  it('measures every studio level against the float64 reference, the reference profile against its port, and the LUT, with GPU times', async () => {
    // A 16² studio cube keeps this quick on the CPU adapter; the numbers that choose the defaults come from the bench.
    const { code, stdout, stderr } = await relight(
      'ibl-report',
      park,
      '--json',
      '--quick',
      '--base-size',
      '16',
      '--probes',
      '8',
      '--roughness-steps',
      '5',
    );
    expect(code, stderr).toBe(0);
    const r = JSON.parse(stdout);
    expect(r).toMatchObject({ width: 512, height: 256, probes: 8 });
    expect(r.maxRadiance).toBeGreaterThan(11000); // park's sun
    expect(r.scale).toBe(1); // under 32768: no pre-scale
    expect(['timestamp-query', 'wall-clock']).toContain(r.timing);
    // One FIS row per filtered level and sample count (64, 256, 1024), the mirror once, full-sum rows where affordable.
    const fis = r.studio.filter((s: { method: string }) => s.method === 'fis');
    expect(fis).toHaveLength(4 * 3);
    expect(r.studio.filter((s: { method: string }) => s.method === 'mirror')).toHaveLength(1);
    expect(r.studio.some((s: { method: string }) => s.method === 'integrate')).toBe(true);
    for (const s of [...r.studio, ...r.studioDefault]) {
      expect(Number.isFinite(s.relRmse)).toBe(true);
      expect(s.gpuMs).toBeGreaterThanOrEqual(0);
    }
    expect(r.studioDefault.map((s: { method: string }) => s.method)).toEqual([
      'mirror',
      'fis',
      'integrate',
      'integrate',
      'integrate',
    ]);
    // The same schedule without the bright-pixel split, and the fast preset, level by level; park's sun is split off.
    expect(r.studioDefaultNoLights.map((s: { method: string }) => s.method)).toEqual([
      'mirror',
      'fis',
      'integrate',
      'integrate',
      'integrate',
    ]);
    expect(r.studioFast.map((s: { samples: number }) => s.samples)).toEqual([
      0,
      16,
      6 * 16 * 16,
      6 * 16 * 16,
      6 * 16 * 16,
    ]);
    for (const s of [...r.studioDefaultNoLights, ...r.studioFast]) expect(Number.isFinite(s.relRmse)).toBe(true);
    expect(r.lights.count).toBeGreaterThan(0);
    expect(r.lights.energyShare).toBeGreaterThan(0.2);
    // The reference profile is a port of the same filter: far inside the 0.5 %.
    expect(r.reference).toHaveLength(4);
    for (const l of r.reference) expect(l.relRmse).toBeLessThan(0.005);
    expect(r.lut).toHaveLength(3);
    for (const b of r.lut) expect(b.maxAbsError).toBeLessThan(0.01);
    expect(r.builds.map((b: { profile: string }) => b.profile)).toEqual(['studio', 'reference', 'brdf-lut']);
    for (const b of r.builds) expect(b.wallMs).toBeGreaterThan(0);
    // The lookup sweep: what sample_studio_env reads at 5 roughness values × 8 directions, defaults and fast preset.
    expect(r.lookup.directions).toBe(8);
    expect(r.lookup.candidates.map((c: { name: string }) => c.name)).toEqual(['defaults', 'fast']);
    expect(r.lookup.rows.map((row: { roughness: number }) => row.roughness)).toEqual([0, 0.25, 0.5, 0.75, 1]);
    expect(r.lookup.rows.map((row: { reference: string }) => row.reference)).toEqual([
      'mirror',
      'sum',
      'sum',
      'sum',
      'sum',
    ]);
    expect(r.lookup.rows[0].convergence).toBe(0);
    for (const row of r.lookup.rows) {
      expect(row.convergence).toBeLessThan(0.01); // the reference's N and 4N estimates agree
      expect(row.relRmse).toHaveLength(2);
      for (const e of row.relRmse) expect(Number.isFinite(e)).toBe(true);
    }
    for (const c of r.lookup.candidates) {
      expect(c.gpuMs).toBeGreaterThan(0);
      expect(c.wallMs).toBeGreaterThan(0);
      expect(c.worst).toBe(
        Math.max(...r.lookup.rows.map((row: { relRmse: number[] }) => row.relRmse[r.lookup.candidates.indexOf(c)])),
      );
    }
  }, 300_000);

  it('prints Markdown tables without --json', async () => {
    const { code, stdout } = await relight(
      'ibl-report',
      park,
      '--quick',
      '--base-size',
      '16',
      '--probes',
      '4',
      '--roughness-steps',
      '3',
    );
    expect(code).toBe(0);
    expect(stdout).toContain('| level | face | roughness | method | samples | rel. RMSE | GPU ms |');
    expect(stdout).toContain('### build time with the defaults');
    expect(stdout).toContain('| roughness | reference | reference N vs 4N | defaults | fast |');
  }, 300_000);

  it('prints the usage and exits 2 without a file', async () => {
    const { code, stderr } = await relight('ibl-report');
    expect(code).toBe(2);
    expect(stderr).toMatch(/relight ibl-report <file.hdr>/);
  });

  it.each([
    [['ibl-report', park, '--probes', '0'], /--probes takes an integer/],
    [['ibl-report', park, '--base-size', '100'], /--base-size takes a power of two/],
    [['ibl-report', park, '--roughness-steps', '1'], /--roughness-steps takes an integer/],
    [['ibl-report', join(repo, 'nope.hdr')], /fetch-failed/],
  ])('exits 2 with one line on stderr for bad input: %j', async (args, message) => {
    const { code, stdout, stderr } = await relight(...args);
    expect(code).toBe(2);
    expect(stdout).toBe('');
    expect(stderr.trim().split('\n')).toHaveLength(1);
    expect(stderr).toMatch(message);
  });
});
