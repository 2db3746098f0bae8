/**
 * In-memory scene representation, the splat builder (activated values → Ref-Gaussian pre-activation values)
 * and the binary little-endian PLY encoder.
 */
import { REF_GAUSSIAN_PROPERTIES } from '../../src/loader/refgaussian-properties.ts';
import { SH_C0 } from '../../src/loader/splat-cloud.ts';
import { type Vec3, clampUnit, logit, normalize, quatFromNormal } from './math.ts';

/** Floats per vertex in a Ref-Gaussian PLY. */
export const FLOATS_PER_SPLAT = REF_GAUSSIAN_PROPERTIES.length; // 281
/** Bytes per vertex record: 281 × float32. */
export const BYTES_PER_SPLAT = FLOATS_PER_SPLAT * 4; // 1124

export const GENERATOR_NAME = 'relight-viewer scripts/generate-scenes.ts';

/** Column of each property in a vertex record (file order). */
export const COLUMN: Readonly<Record<string, number>> = Object.freeze(
  Object.fromEntries(REF_GAUSSIAN_PROPERTIES.map((name, i) => [name, i])),
);

function column(name: string): number {
  const c = COLUMN[name];
  if (c === undefined) throw new Error(`unknown Ref-Gaussian property ${name}`);
  return c;
}

const C = {
  x: column('x'),
  fdc: column('f_dc_0'),
  opacity: column('opacity'),
  refl: column('refl_strength'),
  rough: column('roughness'),
  ori: column('ori_color_0'),
  scale: column('scale_0'),
  rot: column('rot_0'),
};

export type Rgb = readonly [number, number, number];

/** A material as the renderer sees it, i.e. after activation (all values in [0, 1]). */
export interface SceneMaterial {
  readonly name: string;
  /** SH degree-0 colour (sRGB-encoded [0,1] domain), stored as f_dc = (c − 0.5) / SH_C0. */
  readonly baseColor: Rgb;
  /** ori_color: the F0 tint, stored as logit. */
  readonly albedo: Rgb;
  /** sigmoid(roughness). */
  readonly roughness: number;
  /** sigmoid(refl_strength). */
  readonly reflectance: number;
}

export interface SceneBounds {
  readonly min: Vec3;
  readonly max: Vec3;
}

export interface ScenePart {
  readonly name: string;
  /** Splats of a part are contiguous: [firstSplat, firstSplat + splats). */
  readonly firstSplat: number;
  readonly splats: number;
}

/** An analytic sphere in a scene: every splat of it lies on the sphere with its normal = (p − center) / radius. */
export interface SceneSphere {
  readonly center: Vec3;
  readonly radius: number;
  readonly material: string;
  readonly firstSplat: number;
  readonly splats: number;
}

/** JSON-able summary of a scene, for tests and docs. */
export interface SceneDescription {
  readonly name: string;
  readonly file: string;
  readonly title: string;
  /** World up axis of the scene's data frame. */
  readonly upAxis: 'y' | 'z';
  readonly splats: number;
  /** File size: header + splats × 1124. */
  readonly bytes: number;
  readonly bytesPerSplat: number;
  /** Axis-aligned bounds of the splat centres (float32-rounded). */
  readonly bounds: SceneBounds;
  /** Activated opacity of every splat (stored as its logit). */
  readonly opacity: number;
  /** Surfel standard deviations (exp(scale_0|1)) in world units, min and max over the scene. */
  readonly sigma: { readonly min: number; readonly max: number };
  readonly materials: readonly (SceneMaterial & { readonly splats: number })[];
  readonly parts: readonly ScenePart[];
  readonly spheres?: readonly SceneSphere[];
  readonly notes: readonly string[];
}

export interface BuiltScene {
  readonly description: SceneDescription;
  /** Full PLY header text, including the newline after end_header. */
  readonly header: string;
  /** splats × 281 pre-activation values in file order (float32, as written). */
  readonly values: Float32Array;
  /** Per splat: index into description.materials. */
  readonly materialIndex: Uint8Array;
  /** Per splat: index into description.parts. */
  readonly partIndex: Uint16Array;
  /** Per splat: the exact (float64-derived) unit normal the quaternion was built from, xyz. */
  readonly normals: Float32Array;
}

export interface SplatInput {
  readonly position: Vec3;
  /** Outward unit normal: becomes the rotation's local +Z. */
  readonly normal: Vec3;
  /** Surfel standard deviation along its two tangent axes (world units). */
  readonly sigma: number | readonly [number, number];
  /** Rotation about the normal, radians. */
  readonly twist: number;
  /** Index into the builder's materials. */
  readonly material: number;
}

/** Collects activated splats part by part and produces the pre-activation vertex table. */
export class SceneBuilder {
  private readonly records: SplatInput[] = [];
  private readonly partOf: number[] = [];
  private readonly parts: { name: string; firstSplat: number; splats: number }[] = [];

  constructor(
    readonly materials: readonly SceneMaterial[],
    readonly opacity: number,
  ) {
    if (materials.length > 255) throw new Error('too many materials');
  }

  /** Starts a new (contiguous) part; later `add` calls belong to it. */
  beginPart(name: string): void {
    this.parts.push({ name, firstSplat: this.records.length, splats: 0 });
  }

  get count(): number {
    return this.records.length;
  }

  add(splat: SplatInput): void {
    if (this.parts.length === 0) this.beginPart('default');
    if (!(splat.material >= 0 && splat.material < this.materials.length)) {
      throw new Error(`bad material index ${splat.material}`);
    }
    this.records.push(splat);
    this.partOf.push(this.parts.length - 1);
    this.parts[this.parts.length - 1].splats++;
  }

  build(meta: {
    name: string;
    title: string;
    upAxis: 'y' | 'z';
    /** Extra header comment lines (ASCII, one line each). */
    comments: readonly string[];
    notes: readonly string[];
    spheres?: readonly SceneSphere[];
  }): BuiltScene {
    const n = this.records.length;
    const values = new Float32Array(n * FLOATS_PER_SPLAT); // everything not written below stays 0
    const materialIndex = new Uint8Array(n);
    const partIndex = new Uint16Array(n);
    const normals = new Float32Array(n * 3);
    const counts = new Array<number>(this.materials.length).fill(0);

    // Per-material pre-activation values.
    const enc = this.materials.map((m) => ({
      fdc: m.baseColor.map((c) => (c - 0.5) / SH_C0),
      refl: logit(m.reflectance),
      rough: logit(m.roughness),
      ori: m.albedo.map((c) => logit(c)),
    }));
    const opacityLogit = logit(this.opacity);

    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    let sigmaMin = Infinity;
    let sigmaMax = -Infinity;

    for (let i = 0; i < n; i++) {
      const s = this.records[i];
      const o = i * FLOATS_PER_SPLAT;
      const e = enc[s.material];
      const nrm = normalize(s.normal);
      const q = quatFromNormal(nrm, s.twist);
      const [s0, s1] = typeof s.sigma === 'number' ? [s.sigma, s.sigma] : s.sigma;
      if (!(s0 > 0 && s1 > 0)) throw new Error(`splat ${i}: sigma must be positive`);
      for (let k = 0; k < 3; k++) {
        values[o + C.x + k] = s.position[k];
        values[o + C.fdc + k] = e.fdc[k];
        values[o + C.ori + k] = e.ori[k];
        normals[i * 3 + k] = nrm[k];
        const p = Math.fround(s.position[k]);
        if (p < min[k]) min[k] = p;
        if (p > max[k]) max[k] = p;
      }
      values[o + C.opacity] = opacityLogit;
      values[o + C.refl] = e.refl;
      values[o + C.rough] = e.rough;
      values[o + C.scale] = Math.log(s0);
      values[o + C.scale + 1] = Math.log(s1);
      for (let k = 0; k < 4; k++) values[o + C.rot + k] = q[k];
      sigmaMin = Math.min(sigmaMin, s0, s1);
      sigmaMax = Math.max(sigmaMax, s0, s1);
      materialIndex[i] = s.material;
      partIndex[i] = this.partOf[i];
      counts[s.material]++;
    }
    for (let i = 0; i < values.length; i++) {
      if (!Number.isFinite(values[i])) throw new Error(`non-finite value at splat ${Math.floor(i / FLOATS_PER_SPLAT)}`);
    }

    const header = plyHeader(n, [`generated by ${GENERATOR_NAME}: scene "${meta.name}"`, ...meta.comments]);
    const description: SceneDescription = {
      name: meta.name,
      file: `${meta.name}.ply`,
      title: meta.title,
      upAxis: meta.upAxis,
      splats: n,
      bytes: header.length + n * BYTES_PER_SPLAT,
      bytesPerSplat: BYTES_PER_SPLAT,
      bounds: { min: [min[0], min[1], min[2]], max: [max[0], max[1], max[2]] },
      opacity: this.opacity,
      sigma: { min: Math.fround(sigmaMin), max: Math.fround(sigmaMax) },
      materials: this.materials.map((m, i) => ({ ...m, splats: counts[i] })),
      parts: this.parts.filter((p) => p.splats > 0).map((p) => ({ ...p })),
      ...(meta.spheres ? { spheres: meta.spheres } : {}),
      notes: meta.notes,
    };
    // Re-index parts after dropping empty ones.
    const kept = this.parts.map((p) => p.splats > 0);
    const remap: number[] = [];
    let next = 0;
    for (const k of kept) remap.push(k ? next++ : -1);
    for (let i = 0; i < n; i++) partIndex[i] = remap[partIndex[i]];
    return { description, header, values, materialIndex, partIndex, normals };
  }
}

/** Header text for `count` Ref-Gaussian vertices; comment lines are sanitised to printable ASCII. */
export function plyHeader(count: number, comments: readonly string[]): string {
  const lines = ['ply', 'format binary_little_endian 1.0'];
  for (const c of comments) lines.push(`comment ${c.replace(/[^\x20-\x7e]/g, ' ').trim()}`);
  lines.push(`element vertex ${count}`);
  for (const name of REF_GAUSSIAN_PROPERTIES) lines.push(`property float ${name}`);
  lines.push('end_header');
  return `${lines.join('\n')}\n`;
}

const LITTLE_ENDIAN_HOST = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** The complete PLY file: ASCII header followed by the float32 little-endian vertex table. */
export function encodePly(scene: BuiltScene): Uint8Array {
  const head = new TextEncoder().encode(scene.header);
  const out = new Uint8Array(head.length + scene.values.byteLength);
  out.set(head, 0);
  if (LITTLE_ENDIAN_HOST) {
    out.set(new Uint8Array(scene.values.buffer, scene.values.byteOffset, scene.values.byteLength), head.length);
  } else {
    const view = new DataView(out.buffer, head.length);
    for (let i = 0; i < scene.values.length; i++) view.setFloat32(i * 4, scene.values[i], true);
  }
  return out;
}

/** Formats a number for header comments (up to 4 significant decimals, no trailing zeros). */
export function fmt(v: number): string {
  return String(Number(v.toFixed(4)));
}

export function fmtRgb(c: Rgb): string {
  return `(${c.map(fmt).join(', ')})`;
}

export function materialComment(m: SceneMaterial): string {
  const clampNote = (v: number) => (clampUnit(v) !== v ? ` [stored logit(${fmt(clampUnit(v))})]` : '');
  return (
    `material ${m.name}: roughness ${fmt(m.roughness)}${clampNote(m.roughness)}` +
    ` reflectance ${fmt(m.reflectance)}${clampNote(m.reflectance)}` +
    ` albedo ${fmtRgb(m.albedo)} base_color ${fmtRgb(m.baseColor)}`
  );
}
