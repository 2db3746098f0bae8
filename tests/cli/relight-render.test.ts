import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { relight } from '../helpers/run-relight.ts';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { decode } from 'fast-png';
import { generateScenes } from '../../scripts/generate-scenes.ts';

const repo = resolve(import.meta.dirname, '../..');
// The real capture as the repo ships it (SPZ, the PLY's axes: −Y up), so a clone without ../shared runs these.
const guitar = resolve(repo, 'public/captures/guitar.spz');
const studio = join(repo, 'public/hdri/studio.hdr');
const camera = 'eye=0,0.2,4;target=0,0,0;up=0,1,0;fovy=35';
let dir: string;

beforeAll(async () => {
  dir = mkdtempSync(join(tmpdir(), 'relight-render-'));
  await generateScenes(dir);
}, 60_000);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('relight render', () => {
  it('writes an 8-bit RGBA PNG of the chrome sphere in front of the background', async () => {
    const out = join(dir, 'chrome.png');
    const { code, stderr } = await relight(
      'render',
      join(dir, 'chrome-sphere.ply'),
      '--environment-image',
      studio,
      '--camera',
      camera,
      '--size',
      '48x40',
      '--mode',
      'reference',
      '--background',
      'black',
      '--out',
      out,
    );
    expect(code, stderr).toBe(0);
    const png = decode(readFileSync(out));
    expect([png.width, png.height, png.channels, png.depth]).toEqual([48, 40, 4, 8]);
    const px = (x: number, y: number) => Array.from(png.data.subarray((y * 48 + x) * 4, (y * 48 + x) * 4 + 4));
    expect(px(0, 0)).toEqual([0, 0, 0, 255]); // the corner sees the black background
    const centre = px(24, 20);
    expect(centre[3]).toBe(255);
    expect(centre[0] + centre[1] + centre[2]).toBeGreaterThan(0); // the sphere reflects the studio
  }, 300_000);

  it('--gbuffer compact draws the chrome sphere close to the precise G-buffer, not the same', async () => {
    const common = [
      'render',
      join(dir, 'chrome-sphere.ply'),
      '--environment-image',
      studio,
      '--camera',
      camera,
      '--size',
      '48x40',
      '--mode',
      'reference',
      '--background',
      'black',
    ];
    const precise = await relight(...common, '--out', join(dir, 'precise.png'));
    const compact = await relight(...common, '--gbuffer', 'compact', '--out', join(dir, 'compact.png'));
    expect([precise.code, compact.code], compact.stderr).toEqual([0, 0]);
    const a = decode(readFileSync(join(dir, 'precise.png'))).data,
      b = decode(readFileSync(join(dir, 'compact.png'))).data;
    let sum = 0;
    for (let i = 0; i < a.length; i++) sum += Math.abs(a[i] - b[i]);
    expect(sum).toBeGreaterThan(0);
    expect(sum / a.length).toBeLessThan(1); // mean 8-bit difference (the 10-bit normal moves a mirror's reflections a little)
  }, 300_000);

  it("renders every format of the same capture alike (within each format's quantisation)", async () => {
    // guitar-3k's formats keep the PLY's axes but for the .glb, which splat-transform turned half a turn about Z
    // (+Y up): the same view of it is the camera turned with it.
    const formats = resolve(repo, 'tests/fixtures/formats');
    const view = 'eye=0.8,-4.2,3.2;target=0,-2.1,0.2;up=0,-1,0;fovy=50';
    const turned = 'eye=-0.8,4.2,3.2;target=0,2.1,0.2;up=0,1,0;fovy=50';
    const draw = async (file: string, cam: string) => {
      const out = join(dir, `${file.replace(/[^a-z0-9]/gi, '_')}.png`);
      const r = await relight(
        'render',
        join(formats, file),
        '--camera',
        cam,
        '--size',
        '48x64',
        '--background',
        'white',
        '--out',
        out,
      );
      expect(r.code, r.stderr).toBe(0);
      return decode(readFileSync(out)).data;
    };
    const psnr = (a: ArrayLike<number>, b: ArrayLike<number>) => {
      let sum = 0,
        n = 0;
      for (let i = 0; i < a.length; i++)
        if (i % 4 !== 3) {
          sum += (a[i] - b[i]) ** 2;
          n++;
        }
      return sum === 0 ? Infinity : 10 * Math.log10((255 * 255 * n) / sum);
    };
    const reference = await draw('guitar-3k.ply', view);
    expect(Array.from(reference).some((v, i) => i % 4 !== 3 && v < 200)).toBe(true); // the capture is in view
    for (const [file, cam, minDb] of [
      ['guitar-3k.compressed.ply', view, 42],
      ['guitar-3k.spz', view, 45],
      ['guitar-3k.splat', view, 40],
      ['guitar-3k.sog', view, 45],
      ['guitar-3k.glb', turned, 60],
    ] as const) {
      const db = psnr(reference, await draw(file, cam));
      console.log(`relight render ${file}: ${db.toFixed(1)} dB against the PLY`);
      expect(db, file).toBeGreaterThan(minDb);
    }
    // The comparison can fail: the .glb from the PLY's camera sees the capture from the other side.
    expect(psnr(reference, await draw('guitar-3k.glb', view))).toBeLessThan(30);
  }, 300_000);

  it('renders studio mode with exposure and a tone map', async () => {
    const out = join(dir, 'studio.png');
    const common = [
      'render',
      join(dir, 'chrome-sphere.ply'),
      '--environment-image',
      studio,
      '--camera',
      camera,
      '--size',
      '32x32',
      '--mode',
      'studio',
      '--studio-size',
      '32',
      '--background',
      'black',
    ];
    const a = await relight(...common, '--out', out);
    expect(a.code, a.stderr).toBe(0);
    const bright = decode(readFileSync(out));
    const b = await relight(...common, '--exposure', '0.25', '--tone-mapping', 'aces', '--out', out);
    expect(b.code, b.stderr).toBe(0);
    const dark = decode(readFileSync(out));
    const sum = (d: ArrayLike<number>) => Array.from(d).reduce((s, v, i) => s + (i % 4 === 3 ? 0 : v), 0);
    expect(sum(dark.data)).toBeLessThan(sum(bright.data)); // two stops down
    expect(sum(dark.data)).toBeGreaterThan(0);
  }, 300_000);

  it.each([
    [['--size', '0x10'], /--size takes WxH/],
    [['--mode', 'fancy'], /--mode="fancy": expected studio or reference/],
    [['--exposure', '2'], /apply to --mode studio/],
    [['--debug-view', 'bogus'], /--debug-view="bogus": expected shaded, /],
    [['--camera', 'eye=0,0,0;target=0,0,0;up=0,1,0;fovy=35'], /bad-camera: eye and target are the same point/],
    [['--camera', 'eye=0,0,4;target=0,0,0;up=0,1,0;fovy=200'], /bad-camera: fovy must be in/],
    [['--up-axis', 'x'], /--up-axis="x": expected auto, y, -y, z/],
    [['--exposure', '-1', '--mode', 'studio'], /--exposure="-1": expected a number from 0/],
    [['--background', 'mauve'], /--background="mauve": expected environment, transparent or a colour/],
    [['--gbuffer', 'small'], /--gbuffer="small": expected auto, precise, compact/],
    [['--gbuffer', 'auto'], /--gbuffer takes precise or compact for a still/],
    [['--gbuffer', 'compact', '--debug-view', 'depth'], /--debug-view depth needs --gbuffer precise/],
  ])('exits 2 with one line on stderr for %j', async (override, message) => {
    const base: Record<string, string> = {
      '--environment-image': studio,
      '--camera': camera,
      '--size': '8x8',
      '--mode': 'reference',
      '--out': join(dir, 'x.png'),
    };
    for (let i = 0; i < override.length; i += 2) base[override[i]] = override[i + 1];
    const { code, stderr } = await relight('render', join(dir, 'chrome-sphere.ply'), ...Object.entries(base).flat());
    expect(code).toBe(2);
    expect(stderr.trim().split('\n')).toHaveLength(1);
    expect(stderr).toMatch(message);
  });

  it('renders a scene without material (the guitar capture, 3DGS) in its captured colour, with no environment', async () => {
    const out = join(dir, 'guitar.png');
    const view = 'eye=1.5,-2.4,5.5;target=0.08,-2.0,0.2;up=0,-1,0;fovy=45';
    const { code, stderr } = await relight(
      'render',
      guitar,
      '--camera',
      view,
      '--size',
      '40x40',
      '--background',
      'white',
      '--out',
      out,
    );
    expect(code, stderr).toBe(0);
    const png = decode(readFileSync(out));
    expect([png.width, png.height]).toEqual([40, 40]);
    expect(Array.from(png.data.subarray(0, 4))).toEqual([255, 255, 255, 255]); // the corner is background
    let dark = 0;
    for (let i = 0; i < 40 * 40; i++) if (png.data[4 * i] + png.data[4 * i + 1] + png.data[4 * i + 2] < 3 * 128) dark++;
    expect(dark).toBeGreaterThan(40); // the guitar and its stand
  }, 300_000);

  it.each([
    [['--mode', 'reference'], /has no material: --mode/],
    [['--gbuffer', 'compact'], /has no material: --mode, --gbuffer/],
    [['--reflectance', '0.5', '--roughness', '0.1'], /has no material/],
    [['--debug-view', 'normal'], /render-unsupported: the normal view needs material/],
    [['--background', 'environment'], /render needs --env/],
  ])(
    'refuses what a scene without material cannot show, with one line: %j',
    async (...flags) => {
      const { code, stderr } = await relight(
        'render',
        guitar,
        '--camera',
        camera,
        '--size',
        '8x8',
        ...flags[0],
        '--out',
        join(dir, 'g.png'),
      );
      expect(code).toBe(2);
      expect(stderr.trim().split('\n')).toHaveLength(1);
      expect(stderr).toMatch(flags[1]);
    },
    300_000,
  );

  it('overrides the trained material with --reflectance and --roughness (both or neither)', async () => {
    const common = [
      'render',
      join(dir, 'chrome-sphere.ply'),
      '--environment-image',
      studio,
      '--camera',
      camera,
      '--size',
      '24x24',
      '--mode',
      'reference',
      '--background',
      'black',
    ];
    const trained = await relight(...common, '--out', join(dir, 'trained.png'));
    const matte = await relight(...common, '--reflectance', '0', '--roughness', '1', '--out', join(dir, 'matte.png'));
    expect([trained.code, matte.code]).toEqual([0, 0]);
    const a = decode(readFileSync(join(dir, 'trained.png'))).data,
      b = decode(readFileSync(join(dir, 'matte.png'))).data;
    expect(a).not.toEqual(b); // a mirror made matte
    const half = await relight(...common, '--reflectance', '0.5', '--out', join(dir, 'x.png'));
    expect(half.code).toBe(2);
    expect(half.stderr).toMatch(/together/);
  }, 300_000);
});
