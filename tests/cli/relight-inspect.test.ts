import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { relight } from '../helpers/run-relight.ts';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { generateScenes } from '../../scripts/generate-scenes.ts';

const repo = resolve(import.meta.dirname, '../..');
const guitar = resolve(repo, 'tests/fixtures/scenes/guitar.ply');
let dir: string;

beforeAll(async () => {
  dir = mkdtempSync(join(tmpdir(), 'relight-cli-'));
  await generateScenes(dir);
}, 60_000);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('relight inspect', () => {
  it.each(['spheres.ply', 'chrome-sphere.ply', 'product.ply'])(
    'reports a generated %s as a Ref-Gaussian scene with material',
    async (file) => {
      const { code, stdout, stderr } = await relight('inspect', join(dir, file), '--json');
      expect(stderr).toBe('');
      expect(code).toBe(0);
      const s = JSON.parse(stdout);
      expect(Object.keys(s)).toEqual(
        expect.arrayContaining(['kind', 'count', 'shDegree', 'hasMaterial', 'bounds', 'upAxis', 'dropped']),
      );
      expect(s.kind).toBe('ref-gaussian');
      expect(s.hasMaterial).toBe(true);
      expect(s.shDegree).toBe(3);
      expect(s.count).toBeGreaterThan(1000);
      expect(s.dropped).toEqual({ nan: 0, zeroQuaternion: 0 });
      expect(s.bounds.min).toHaveLength(3);
      expect(s.gpuBytesPerSplat).toBe(32); // generated f_rest are all zero, so no SH stream
    },
  );

  it('guesses Z-up for the Blender-style product and −Y (COLMAP) for the real capture, with the evidence', async () => {
    expect(JSON.parse((await relight('inspect', join(dir, 'product.ply'), '--json')).stdout).upAxis).toBe('z');
    if (existsSync(guitar)) {
      const s = JSON.parse((await relight('inspect', guitar, '--json')).stdout);
      expect(s).toMatchObject({
        format: 'ply',
        kind: '3dgs',
        count: 90854,
        shDegree: 0,
        hasMaterial: false,
        upAxis: '-y',
        upAxisSource: 'guess',
        dropped: { nan: 0, zeroQuaternion: 0 },
      });
      expect(s.upAxisGuess.evidence.sign.score).toBeLessThan(-0.5);
      expect(s.saturatedLogits).toBe(667);
    }
  });

  it.each([
    ['guitar-3k.compressed.ply', 'compressed-ply', '-y', 'guess'],
    ['guitar-3k.spz', 'spz', '-y', 'guess'],
    ['guitar-3k.splat', 'splat', '-y', 'guess'],
    ['guitar-3k.sog', 'sog', '-y', 'guess'],
    ['guitar-3k-sog/meta.json', 'sog', '-y', 'guess'],
    ['guitar-3k.glb', 'gltf', 'y', 'format'],
  ])('reads %s as %s, up %s (%s)', async (file, format, upAxis, upAxisSource) => {
    const { code, stdout, stderr } = await relight('inspect', resolve(repo, 'tests/fixtures/formats', file), '--json');
    expect(stderr).toBe('');
    expect(code).toBe(0);
    expect(JSON.parse(stdout)).toMatchObject({
      format,
      kind: '3dgs',
      count: 3029,
      vertices: 3029,
      upAxis,
      upAxisSource,
    });
  });

  it('prints a readable summary without --json', async () => {
    const { code, stdout } = await relight('inspect', join(dir, 'spheres.ply'));
    expect(code).toBe(0);
    expect(stdout).toMatch(/kind:\s+ref-gaussian/);
    expect(stdout).toMatch(/splats:\s+18000 kept of 18000/);
  });

  it('fails with exit code 2 and one line naming the problem on bad input', async () => {
    const garbage = join(dir, 'garbage.ply');
    writeFileSync(garbage, 'hello world, not a splat file');
    const truncated = join(dir, 'truncated.ply');
    const { readFileSync } = await import('node:fs');
    writeFileSync(truncated, readFileSync(join(dir, 'chrome-sphere.ply')).subarray(0, 100_000));
    for (const [args, code] of [
      [['inspect', garbage], 'format-unknown'],
      [['inspect', truncated], 'ply-truncated'],
      [['inspect', join(dir, 'missing.ply')], 'fetch-failed'],
    ] as const) {
      const r = await relight(...args);
      expect(r.code).toBe(2);
      expect(r.stdout).toBe('');
      expect(r.stderr.trim().split('\n')).toHaveLength(1);
      expect(r.stderr).toContain(code);
    }
    const usage = await relight('inspect');
    expect(usage.code).toBe(2);
    expect(usage.stderr).toMatch(/usage/);
  });
});

describe('up-axis guess', () => {
  it('keeps Y for objects without a vertical cue (a row of spheres, one sphere)', async () => {
    for (const file of ['spheres.ply', 'chrome-sphere.ply']) {
      expect(JSON.parse((await relight('inspect', join(dir, file), '--json')).stdout).upAxis).toBe('y');
    }
  });
});
