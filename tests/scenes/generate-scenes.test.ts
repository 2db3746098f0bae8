import { createHash } from 'node:crypto';
import { mkdtemp, readFile, rm } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  type BuiltScene,
  CHROME_SPHERE,
  SCENES,
  SPHERE_ROW,
  buildChromeSphereScene,
  buildProductScene,
  buildSpheresScene,
  encodePly,
  generateScenes,
  mulberry32,
  normalFromQuat,
  quatFromNormal,
} from '../../scripts/generate-scenes.ts';
import { REF_GAUSSIAN_PROPERTIES } from '../../src/loader/refgaussian-properties.ts';

// Written out independently of the project's table (refgaussian.md §1.1).
const range = (p: string, n: number) => Array.from({ length: n }, (_, i) => `${p}${i}`);
const EXPECTED_NAMES = [
  'x',
  'y',
  'z',
  'nx',
  'ny',
  'nz',
  'nx2',
  'ny2',
  'nz2',
  ...range('f_dc_', 3),
  ...range('f_rest_', 45),
  ...range('ind_dc_', 3),
  ...range('ind_rest_', 45),
  ...range('ind_asg_', 160),
  'opacity',
  'refl_strength',
  'metalness',
  'roughness',
  ...range('ori_color_', 3),
  ...range('diffuse_color_', 3),
  ...range('scale_', 2),
  ...range('rot_', 4),
];
const SH_C0 = 0.28209479177387814;
const STRIDE = 281;
const sigmoid = (x: number) => 1 / (1 + Math.exp(-x));
const clampUnit = (v: number) => Math.min(1 - 1e-4, Math.max(1e-4, v));

/** A PLY parsed by hand: header lines, vertex count, property names and the float table. */
interface ParsedPly {
  lines: string[];
  comments: string[];
  count: number;
  names: string[];
  headerBytes: number;
  floats: Float32Array;
}

function parsePly(bytes: Uint8Array): ParsedPly {
  const marker = 'end_header\n';
  const text = Buffer.from(bytes.subarray(0, Math.min(bytes.length, 65536))).toString('latin1');
  const end = text.indexOf(marker);
  expect(end).toBeGreaterThan(0);
  const headerBytes = end + marker.length;
  const lines = text.slice(0, end).replace(/\n$/, '').split('\n');
  expect(lines[0]).toBe('ply');
  expect(lines[1]).toBe('format binary_little_endian 1.0');
  const comments = lines.filter((l) => l.startsWith('comment ')).map((l) => l.slice('comment '.length));
  const elements = lines.filter((l) => l.startsWith('element '));
  expect(elements).toHaveLength(1);
  const m = /^element vertex (\d+)$/.exec(elements[0]);
  expect(m).not.toBeNull();
  const count = Number(m![1]);
  const props = lines.filter((l) => l.startsWith('property '));
  for (const p of props) expect(p).toMatch(/^property float [a-z_0-9]+$/);
  const names = props.map((p) => p.split(' ')[2]);
  // Header order: ply, format, comments, element, properties.
  expect(lines.indexOf(elements[0])).toBe(2 + comments.length);
  expect(lines.length).toBe(3 + comments.length + props.length);
  const view = new DataView(bytes.buffer, bytes.byteOffset + headerBytes);
  const n = (bytes.length - headerBytes) / 4;
  const floats = new Float32Array(Math.floor(n));
  for (let i = 0; i < floats.length; i++) floats[i] = view.getFloat32(i * 4, true);
  return { lines, comments, count, names, headerBytes, floats };
}

const col = (name: string) => EXPECTED_NAMES.indexOf(name);

function quatAt(f: Float32Array, i: number): [number, number, number, number] {
  const o = i * STRIDE + col('rot_0');
  return [f[o], f[o + 1], f[o + 2], f[o + 3]];
}

let scenes: { scene: BuiltScene; bytes: Uint8Array; ply: ParsedPly }[] = [];
const tmp: string[] = [];

beforeAll(() => {
  scenes = [buildSpheresScene(), buildChromeSphereScene(), buildProductScene()].map((scene) => {
    const bytes = encodePly(scene);
    return { scene, bytes, ply: parsePly(bytes) };
  });
}, 60_000);

afterAll(async () => {
  for (const d of tmp) await rm(d, { recursive: true, force: true });
});

const byName = (name: string) => {
  const s = scenes.find((x) => x.scene.description.name === name);
  if (!s) throw new Error(`no scene ${name}`);
  return s;
};

describe('generateScenes', () => {
  it('writes the three scenes deterministically (same bytes and SHA-256 twice)', async () => {
    const a = await mkdtemp(path.join(tmpdir(), 'scenes-a-'));
    const b = await mkdtemp(path.join(tmpdir(), 'scenes-b-'));
    tmp.push(a, b);
    const ra = await generateScenes(a);
    const rb = await generateScenes(b);
    expect(ra.map((r) => r.name)).toEqual(['spheres', 'chrome-sphere', 'product']);
    expect(ra.map((r) => path.basename(r.path))).toEqual(SCENES.map((s) => s.file));
    for (let i = 0; i < ra.length; i++) {
      const fa = await readFile(ra[i].path);
      const fb = await readFile(rb[i].path);
      expect(fa.equals(fb)).toBe(true);
      const sha = createHash('sha256').update(fa).digest('hex');
      expect(ra[i].sha256).toBe(sha);
      expect(rb[i].sha256).toBe(sha);
      expect(ra[i].bytes).toBe(fa.length);
      // The file on disk equals the in-memory encoding.
      const mem = byName(ra[i].name);
      expect(Buffer.from(mem.bytes).equals(fa)).toBe(true);
      expect(ra[i].splats).toBe(mem.scene.description.splats);
    }
  }, 120_000);

  it('in-memory builders are pure (two builds give identical values)', () => {
    const again = buildProductScene();
    expect(Buffer.from(encodePly(again)).equals(Buffer.from(byName('product').bytes))).toBe(true);
  }, 60_000);
});

describe.each(['spheres', 'chrome-sphere', 'product'])('%s.ply layout', (name) => {
  it('has exactly the 281 Ref-Gaussian float properties in file order', () => {
    const { ply } = byName(name);
    expect(EXPECTED_NAMES).toHaveLength(281);
    expect([...REF_GAUSSIAN_PROPERTIES]).toEqual(EXPECTED_NAMES);
    expect(ply.names).toEqual(EXPECTED_NAMES);
  });

  it('names the generator and scene in a comment', () => {
    const { ply } = byName(name);
    expect(ply.comments[0]).toContain('generate-scenes');
    expect(ply.comments[0]).toContain(`"${name}"`);
  });

  it('vertex count matches the byte length (header + N × 1124) and the description', () => {
    const { ply, bytes, scene } = byName(name);
    expect(bytes.length).toBe(ply.headerBytes + ply.count * 1124);
    expect(ply.count).toBe(scene.description.splats);
    expect(bytes.length).toBe(scene.description.bytes);
    expect(ply.count).toBeGreaterThan(1000);
    expect(ply.count).toBeLessThanOrEqual(25_000);
  });

  it('stores finite values, zeros in the unused columns, unit-ish quaternions and log-scales', () => {
    const { ply } = byName(name);
    const zeroCols = EXPECTED_NAMES.map((n, i) => [n, i] as const)
      .filter(([n]) => /^(nx|ny|nz|f_rest_|ind_|metalness|diffuse_color_)/.test(n))
      .map(([, i]) => i);
    expect(zeroCols).toHaveLength(3 + 3 + 45 + 3 + 45 + 160 + 1 + 3);
    const f = ply.floats;
    for (let i = 0; i < ply.count; i++) {
      const o = i * STRIDE;
      for (let k = 0; k < STRIDE; k++)
        if (!Number.isFinite(f[o + k])) throw new Error(`splat ${i} col ${k} not finite`);
      for (const c of zeroCols) if (f[o + c] !== 0) throw new Error(`splat ${i} ${EXPECTED_NAMES[c]} = ${f[o + c]}`);
      const q = quatAt(f, i);
      expect(Math.abs(Math.hypot(...q) - 1)).toBeLessThan(1e-5);
      const s0 = Math.exp(f[o + col('scale_0')]);
      const s1 = Math.exp(f[o + col('scale_1')]);
      if (!(s0 > 0.005 && s0 < 0.1 && s1 > 0.005 && s1 < 0.1)) throw new Error(`splat ${i} sigma ${s0}, ${s1}`);
    }
  });

  it('every quaternion normal equals the exact normal it was built from (dot > 0.9999)', () => {
    const { ply, scene } = byName(name);
    let worst = 1;
    for (let i = 0; i < ply.count; i++) {
      const [w, x, y, z] = quatAt(ply.floats, i);
      const n = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
      const d = n[0] * scene.normals[i * 3] + n[1] * scene.normals[i * 3 + 1] + n[2] * scene.normals[i * 3 + 2];
      worst = Math.min(worst, d);
    }
    expect(worst).toBeGreaterThan(0.9999);
  });

  it('stored values decode (sigmoid / exp / SH DC) to the documented material values', () => {
    const { ply, scene } = byName(name);
    const d = scene.description;
    const f = ply.floats;
    const opacity = sigmoid(f[col('opacity')]);
    expect(opacity).toBeCloseTo(d.opacity, 5);
    const counts = new Array(d.materials.length).fill(0);
    for (let i = 0; i < ply.count; i++) {
      const o = i * STRIDE;
      const m = d.materials[scene.materialIndex[i]];
      counts[scene.materialIndex[i]]++;
      const checks: [string, number, number][] = [
        ['opacity', sigmoid(f[o + col('opacity')]), clampUnit(d.opacity)],
        ['refl', sigmoid(f[o + col('refl_strength')]), clampUnit(m.reflectance)],
        ['rough', sigmoid(f[o + col('roughness')]), clampUnit(m.roughness)],
      ];
      for (let c = 0; c < 3; c++) {
        checks.push([`ori${c}`, sigmoid(f[o + col('ori_color_0') + c]), clampUnit(m.albedo[c])]);
        checks.push([`base${c}`, 0.5 + SH_C0 * f[o + col('f_dc_0') + c], m.baseColor[c]]);
      }
      for (const [what, got, want] of checks) {
        if (Math.abs(got - want) > 1e-5) throw new Error(`splat ${i} (${m.name}) ${what}: ${got} != ${want}`);
      }
    }
    expect(counts).toEqual(d.materials.map((m) => m.splats));
  });
});

describe('spheres.ply', () => {
  it('documents mirror → matte: roughness 0.05 → 1, reflectance 1 → 0, albedo 0.9 grey, base 0.5 grey', () => {
    const { scene, ply } = byName('spheres');
    const d = scene.description;
    expect(d.upAxis).toBe('y');
    expect(d.spheres).toHaveLength(6);
    const f = ply.floats;
    d.spheres!.forEach((s, i) => {
      expect(s.radius).toBe(0.5);
      expect(s.center[0]).toBeCloseTo((i - 2.5) * SPHERE_ROW.pitch, 12);
      const o = s.firstSplat * STRIDE;
      const rough = 0.05 + (0.95 * i) / 5;
      const refl = 1 - i / 5;
      expect(sigmoid(f[o + col('roughness')])).toBeCloseTo(clampUnit(rough), 5);
      expect(sigmoid(f[o + col('refl_strength')])).toBeCloseTo(clampUnit(refl), 5);
      expect(sigmoid(f[o + col('ori_color_1')])).toBeCloseTo(0.9, 5);
      expect(0.5 + SH_C0 * f[o + col('f_dc_2')]).toBeCloseTo(0.5, 6);
      // The header comment states the same values.
      const line = ply.comments.find((c) => c.startsWith(`sphere ${i} `));
      expect(line).toBeDefined();
      expect(line).toContain(`roughness ${Number(rough.toFixed(4))}`);
      expect(line).toContain(`reflectance ${Number(refl.toFixed(4))}`);
    });
    expect(sigmoid(f[col('refl_strength')])).toBeCloseTo(0.9999, 6); // reflectance 1 → logit(0.9999)
    expect(sigmoid(f[(ply.count - 1) * STRIDE + col('roughness')])).toBeCloseTo(0.9999, 6); // roughness 1 → logit(0.9999)
  });
});

/** Exact-normal and coverage checks shared by the two sphere scenes. */
describe.each(['spheres', 'chrome-sphere'])('%s.ply surfels', (name) => {
  it('lie on their sphere with the rotation-derived normal = analytic outward normal (dot > 0.9999)', () => {
    const { scene, ply } = byName(name);
    const f = ply.floats;
    let worstDot = 1;
    let worstR = 0;
    let covered = 0;
    for (const s of scene.description.spheres!) {
      for (let i = s.firstSplat; i < s.firstSplat + s.splats; i++) {
        const o = i * STRIDE;
        const d = [f[o] - s.center[0], f[o + 1] - s.center[1], f[o + 2] - s.center[2]];
        const r = Math.hypot(d[0], d[1], d[2]);
        worstR = Math.max(worstR, Math.abs(r - s.radius));
        const [w, x, y, z] = quatAt(f, i);
        const n = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
        worstDot = Math.min(worstDot, (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / r);
        covered++;
      }
    }
    expect(covered).toBe(ply.count);
    expect(worstR).toBeLessThan(1e-6);
    expect(worstDot).toBeGreaterThan(0.9999);
  });

  it('is hole-free: every surface point is covered to transmittance < 2%', () => {
    const { scene, ply } = byName(name);
    const f = ply.floats;
    const s = scene.description.spheres![0];
    const rng = mulberry32(12345);
    let worst = 0;
    for (let k = 0; k < 400; k++) {
      const zz = 2 * rng() - 1;
      const t = 2 * Math.PI * rng();
      const rr = Math.sqrt(1 - zz * zz);
      const p = [
        s.center[0] + s.radius * rr * Math.cos(t),
        s.center[1] + s.radius * zz,
        s.center[2] + s.radius * rr * Math.sin(t),
      ];
      let T = 1;
      for (let i = s.firstSplat; i < s.firstSplat + s.splats; i++) {
        const o = i * STRIDE;
        const d = [p[0] - f[o], p[1] - f[o + 1], p[2] - f[o + 2]];
        const d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        const sg = Math.exp(f[o + col('scale_0')]);
        if (d2 > 16 * sg * sg) continue;
        const [w, x, y, z] = quatAt(f, i);
        const n = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
        const dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        const alpha = Math.min(0.99, sigmoid(f[o + col('opacity')]) * Math.exp((-0.5 * (d2 - dn * dn)) / (sg * sg)));
        T *= 1 - alpha;
      }
      worst = Math.max(worst, T);
    }
    expect(worst).toBeLessThan(0.02);
  });
});

describe('chrome-sphere.ply', () => {
  it('is a mirror: reflectance stored as logit(0.9999), roughness 0.02, albedo 0.95, base near black, radius 1', () => {
    const { scene, ply } = byName('chrome-sphere');
    const f = ply.floats;
    expect(f[col('refl_strength')]).toBeCloseTo(Math.log(0.9999 / 0.0001), 4);
    expect(sigmoid(f[col('roughness')])).toBeCloseTo(0.02, 6);
    expect(sigmoid(f[col('ori_color_0')])).toBeCloseTo(0.95, 6);
    expect(0.5 + SH_C0 * f[col('f_dc_0')]).toBeLessThan(0.05);
    expect(scene.description.spheres).toEqual([
      { center: [0, 0, 0], radius: 1, material: 'chrome', firstSplat: 0, splats: CHROME_SPHERE.splats },
    ]);
    expect(scene.description.bounds.max[0]).toBeCloseTo(1, 3);
  });
});

describe('product.ply', () => {
  it('is Z-up: shortest extent along Z, sits on z ≥ 0, 2–4 units long', () => {
    const { scene, ply } = byName('product');
    const d = scene.description;
    expect(d.upAxis).toBe('z');
    const f = ply.floats;
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < ply.count; i++) {
      for (let c = 0; c < 3; c++) {
        min[c] = Math.min(min[c], f[i * STRIDE + c]);
        max[c] = Math.max(max[c], f[i * STRIDE + c]);
      }
    }
    expect(d.bounds).toEqual({ min, max });
    const ext = [0, 1, 2].map((c) => max[c] - min[c]);
    expect(ext[2]).toBeLessThan(ext[1]);
    expect(ext[2]).toBeLessThan(ext[0]);
    expect(Math.max(...ext)).toBeGreaterThanOrEqual(2);
    expect(Math.max(...ext)).toBeLessThanOrEqual(4);
    expect(min[2]).toBeGreaterThan(-0.01);
    expect(min[2]).toBeLessThan(0.02); // the tyres touch the ground
  });

  it('has several materials; tyres and dark splats sit lower than the body paint', () => {
    const { scene, ply } = byName('product');
    const d = scene.description;
    const f = ply.floats;
    const used = d.materials.filter((m) => m.splats > 0).map((m) => m.name);
    expect(used).toEqual(expect.arrayContaining(['paint', 'glass', 'rubber', 'chrome']));
    const meanZ = (pred: (i: number) => boolean) => {
      let s = 0;
      let n = 0;
      for (let i = 0; i < ply.count; i++) if (pred(i)) (s += f[i * STRIDE + 2]), n++;
      expect(n).toBeGreaterThan(50);
      return s / n;
    };
    const mat = (name: string) => d.materials.findIndex((m) => m.name === name);
    const paint = meanZ((i) => scene.materialIndex[i] === mat('paint'));
    const rubber = meanZ((i) => scene.materialIndex[i] === mat('rubber'));
    const glass = meanZ((i) => scene.materialIndex[i] === mat('glass'));
    expect(rubber).toBeLessThan(paint);
    expect(glass).toBeGreaterThan(paint); // windows are up in the cabin
    // Rough dark splats (decoded from the file: base colour < 0.1, roughness > 0.8) are the tyres, at the bottom.
    const dark = meanZ((i) => {
      const o = i * STRIDE;
      return 0.5 + SH_C0 * f[o + col('f_dc_0')] < 0.1 && sigmoid(f[o + col('roughness')]) > 0.8;
    });
    expect(dark).toBeLessThan(paint);
    expect(dark).toBeLessThan(0.45);
    const tyreParts = d.parts.filter((p) => p.name.startsWith('tyre-'));
    expect(tyreParts).toHaveLength(4);
    const body = d.parts.find((p) => p.name === 'body')!;
    const partZ = (p: { firstSplat: number; splats: number }) =>
      meanZ((i) => i >= p.firstSplat && i < p.firstSplat + p.splats);
    for (const t of tyreParts) expect(partZ(t)).toBeLessThan(partZ(body));
  });

  it('its description is JSON-able and consistent with the splat tables', () => {
    const { scene } = byName('product');
    const json = JSON.parse(JSON.stringify(scene.description));
    expect(json).toEqual(scene.description);
    expect(scene.description.parts.reduce((a, p) => a + p.splats, 0)).toBe(scene.description.splats);
    for (const [k, p] of scene.description.parts.entries()) {
      for (let i = p.firstSplat; i < p.firstSplat + p.splats; i++)
        if (scene.partIndex[i] !== k) throw new Error(`part ${i}`);
    }
  });
});

describe('quatFromNormal', () => {
  it('maps local +Z onto the normal for any direction and twist (incl. ±Z and axes)', () => {
    const rng = mulberry32(99);
    const dirs: [number, number, number][] = [
      [0, 0, 1],
      [0, 0, -1],
      [1, 0, 0],
      [-1, 0, 0],
      [0, 1, 0],
      [0, -1, 0],
      [1e-9, 0, -1],
      [0, 1e-12, 1],
    ];
    for (let i = 0; i < 2000; i++) {
      const z = 2 * rng() - 1;
      const t = 2 * Math.PI * rng();
      const r = Math.sqrt(1 - z * z);
      dirs.push([r * Math.cos(t), r * Math.sin(t), z]);
    }
    for (const d of dirs) {
      const l = Math.hypot(...d);
      for (const twist of [0, 1.3, -2.9]) {
        const q = quatFromNormal(d, twist);
        expect(Math.abs(Math.hypot(...q) - 1)).toBeLessThan(1e-12);
        expect(q[0]).toBeGreaterThanOrEqual(0);
        const n = normalFromQuat(q);
        expect((n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / l).toBeGreaterThan(1 - 1e-12);
      }
    }
  });
});
