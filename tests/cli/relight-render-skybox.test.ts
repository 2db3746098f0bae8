import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { relight } from '../helpers/run-relight.ts';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { decode } from 'fast-png';
import { generateScenes } from '../../scripts/generate-scenes.ts';

/**
 * `relight render --skybox-image`: the background comes from the skybox and the lighting from --environment-image
 * (two bundled maps of very different colours), or from the skybox where no --environment-image is given.
 */
const repo = resolve(import.meta.dirname, '../..');
const sunset = join(repo, 'public/hdri/sunset.hdr');
const forest = join(repo, 'public/hdri/forest.hdr');
const camera = 'eye=0,0.2,4;target=0,0,0;up=0,1,0;fovy=35';
const W = 48,
  H = 40;
let dir: string;

beforeAll(async () => {
  dir = mkdtempSync(join(tmpdir(), 'relight-skybox-'));
  await generateScenes(dir);
}, 60_000);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

async function render(name: string, ...flags: string[]): Promise<Uint8Array> {
  const out = join(dir, `${name}.png`);
  const { code, stderr } = await relight(
    'render',
    join(dir, 'chrome-sphere.ply'),
    '--camera',
    camera,
    '--size',
    `${W}x${H}`,
    '--mode',
    'reference',
    ...flags,
    '--out',
    out,
  );
  expect(code, stderr).toBe(0);
  return decode(readFileSync(out)).data as Uint8Array;
}

/** Mean rgb over the pixels of the `w`×`h` box at (x0, y0). */
function mean(data: Uint8Array, x0: number, y0: number, w: number, h: number): number[] {
  const sum = [0, 0, 0];
  for (let y = y0; y < y0 + h; y++)
    for (let x = x0; x < x0 + w; x++) for (let k = 0; k < 3; k++) sum[k] += data[(y * W + x) * 4 + k];
  return sum.map((v) => v / (w * h));
}
const distance = (a: number[], b: number[]) => Math.max(...a.map((v, k) => Math.abs(v - b[k])));
const corner = (d: Uint8Array) => mean(d, 0, 0, 6, 6);
const centre = (d: Uint8Array) => mean(d, W / 2 - 4, H / 2 - 4, 8, 8);

describe('relight render --skybox-image', () => {
  it('draws the skybox behind the object, lit by --environment-image; alone, it lights too', async () => {
    const forestSky = await render('forest-sky', '--environment-image', forest, '--background', 'environment');
    const sunsetSky = await render('sunset-sky', '--environment-image', sunset, '--background', 'environment');
    const both = await render('both', '--environment-image', sunset, '--skybox-image', forest);
    const alone = await render('alone', '--skybox-image', forest);
    // The two maps differ far more than any rounding, behind the sphere and on it.
    expect(distance(corner(forestSky), corner(sunsetSky))).toBeGreaterThan(20);
    expect(distance(centre(forestSky), centre(sunsetSky))).toBeGreaterThan(10);
    // The background is the skybox's; the reflections are the environment's.
    expect(distance(corner(both), corner(forestSky))).toBeLessThan(1);
    expect(distance(centre(both), centre(sunsetSky))).toBeLessThan(1);
    expect(Buffer.compare(Buffer.from(alone), Buffer.from(forestSky))).toBe(0);
  }, 600_000);
});
