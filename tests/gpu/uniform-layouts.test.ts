import { describe, expect, it } from 'vitest';
import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import { packUniform, writeUniform, type UniformLayout } from '../../src/gpu/uniform-layout.ts';
import * as precompute from '../../src/ibl/precompute-uniforms.ts';
import { studioEnvLightsWgslConstants } from '../../src/ibl/studio-env-lights.ts';
import { GBUFFER_FRAME_LAYOUT } from '../../src/render/gbuffer-pass.ts';
import { SHADE_FRAME_LAYOUT, STUDIO_SHADE_LAYOUT } from '../../src/render/shade-uniform.ts';
import { QUANTIZATION_LAYOUT } from '../../src/render/splat-buffers.ts';

// Protects the byte layout the TS writers put into each uniform buffer: every table must give the offsets, types
// and size that WGSL's alignment rules give the struct in shaders/ (https://www.w3.org/TR/WGSL/#alignment-and-size),
// and every struct a shader binds as a uniform must have a table.

const TABLES: readonly UniformLayout[] = [
  SHADE_FRAME_LAYOUT,
  STUDIO_SHADE_LAYOUT,
  GBUFFER_FRAME_LAYOUT,
  QUANTIZATION_LAYOUT,
  ...Object.values(precompute),
];

interface WgslMember {
  readonly name: string;
  readonly type: string;
  readonly offset: number;
  readonly size: number;
}

interface WgslStruct {
  readonly members: readonly WgslMember[];
  readonly align: number;
  readonly size: number;
}

const stripComments = (text: string): string => text.replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '');
const roundUp = (k: number, n: number): number => Math.ceil(n / k) * k;

/** `const NAME: u32 = 256u;`-style constants of every shader and of the preludes that the code generates. */
function wgslConstants(): Map<string, number> {
  const text = [...Object.values(SHADER_SOURCES), studioEnvLightsWgslConstants()].join('\n');
  const out = new Map<string, number>();
  for (const m of stripComments(text).matchAll(/\bconst\s+(\w+)\s*(?::\s*\w+\s*)?=\s*([0-9.]+)[uif]?\s*;/g))
    out.set(m[1], Number(m[2]));
  return out;
}

/** Evaluates an array count such as `4u` or `2u * STUDIO_ENV_MAX_LIGHTS`. */
function evalCount(expr: string, constants: ReadonlyMap<string, number>): number {
  return expr.split('*').reduce((product, term) => {
    const t = term.trim().replace(/^([0-9]+)[ui]$/, '$1');
    const value = /^[0-9]+$/.test(t) ? Number(t) : constants.get(t);
    if (value === undefined) throw new Error(`unknown WGSL constant ${t}`);
    return product * value;
  }, 1);
}

/** Splits a struct body at top-level commas (not those inside `<…>`). */
function members(body: string): { name: string; type: string; attrs: string }[] {
  const parts: string[] = [];
  let depth = 0,
    start = 0;
  for (let i = 0; i < body.length; i++) {
    if (body[i] === '<') depth++;
    else if (body[i] === '>') depth--;
    else if (body[i] === ',' && depth === 0) {
      parts.push(body.slice(start, i));
      start = i + 1;
    }
  }
  parts.push(body.slice(start));
  return parts
    .map((p) => p.trim())
    .filter(Boolean)
    .map((p) => {
      const m = /^((?:@\w+\([^)]*\)\s*)*)(\w+)\s*:\s*([\s\S]+)$/.exec(p);
      if (!m) throw new Error(`cannot parse struct member "${p}"`);
      return { attrs: m[1], name: m[2], type: m[3].replace(/\s+/g, ' ').trim() };
    });
}

/** One spelling per type: vec4<f32> → vec4f, mat4x4<f32> → mat4x4f. */
const canonical = (type: string): string =>
  type.replace(/^(vec[234]|mat[234]x[234])<(f32|u32|i32)>$/, (_, base: string, scalar: string) => base + scalar[0]);

/** Alignment and size of a type in the uniform address space. */
function typeLayout(
  type: string,
  source: string,
  constants: ReadonlyMap<string, number>,
): { align: number; size: number } {
  const t = canonical(type);
  if (/^(f32|u32|i32)$/.test(t)) return { align: 4, size: 4 };
  const vec = /^vec([234])[fui]$/.exec(t);
  if (vec) {
    const n = Number(vec[1]);
    return { align: n === 2 ? 8 : 16, size: 4 * n };
  }
  const mat = /^mat([234])x([234])f$/.exec(t);
  if (mat) {
    const column = typeLayout(`vec${mat[2]}f`, source, constants);
    return { align: column.align, size: Number(mat[1]) * roundUp(column.align, column.size) };
  }
  const arr = /^array<\s*(.+?)\s*,\s*([^>]+)>$/.exec(t);
  if (arr) {
    const element = typeLayout(arr[1], source, constants);
    const stride = roundUp(element.align, element.size);
    if (stride % 16 !== 0) throw new Error(`${t}: a uniform array's stride must be a multiple of 16`);
    return { align: roundUp(16, element.align), size: evalCount(arr[2], constants) * stride };
  }
  const nested = parseStruct(t, source, constants);
  return { align: roundUp(16, nested.align), size: roundUp(16, nested.size) };
}

/** The struct's members with their offsets, by WGSL's rules (member @align / @size honoured). */
function parseStruct(name: string, source: string, constants: ReadonlyMap<string, number>): WgslStruct {
  const m = new RegExp(`\\bstruct\\s+${name}\\s*\\{([^}]*)\\}`).exec(stripComments(source));
  if (!m) throw new Error(`struct ${name} not found`);
  let end = 0,
    align = 0;
  const out: WgslMember[] = members(m[1]).map((member) => {
    const layout = typeLayout(member.type, source, constants);
    const a = Number(/@align\((\d+)\)/.exec(member.attrs)?.[1] ?? layout.align);
    const size = Number(/@size\((\d+)\)/.exec(member.attrs)?.[1] ?? layout.size);
    const offset = roundUp(a, end);
    end = offset + size;
    align = Math.max(align, a);
    return { name: member.name, type: canonical(member.type), offset, size };
  });
  return { members: out, align, size: roundUp(align, end) };
}

const camelCase = (name: string): string => name.replace(/_([a-z0-9])/g, (_, c: string) => c.toUpperCase());

/** The table's fields as WGSL would spell them (`array<vec4f, N>` for a field with a count). */
function tableMembers(layout: UniformLayout): { name: string; type: string; offset: number }[] {
  return Object.entries(layout.fields).map(([name, f]) => ({
    name,
    type: f.count === undefined ? f.type : `array<${f.type}, ${f.count}>`,
    offset: f.offset,
  }));
}

function wgslMembers(
  struct: WgslStruct,
  constants: ReadonlyMap<string, number>,
): { name: string; type: string; offset: number }[] {
  return struct.members.map((m) => {
    const arr = /^array<\s*(.+?)\s*,\s*([^>]+)>$/.exec(m.type);
    const type = arr ? `array<${canonical(arr[1])}, ${evalCount(arr[2], constants)}>` : m.type;
    return { name: camelCase(m.name), type, offset: m.offset };
  });
}

describe('uniform layout tables', () => {
  const constants = wgslConstants();

  it('computes WGSL offsets by the spec rules (vec3 then scalar, vec2 alignment, matrices, arrays, @align/@size)', () => {
    const source = `
      struct Inner { a: vec3f, }
      struct S {
        a: u32,            // 0
        b: vec3<f32>,      // 16 (align 16)
        c: f32,            // 28 (fills vec3's tail)
        d: vec2f,          // 32
        e: mat4x4f,        // 48
        f: array<vec4f, 3u>, // 112
        g: Inner,          // 160 (struct members align to 16 in uniforms)
        @align(16) h: f32, // 176
        @size(32) i: f32,  // 180
      }`;
    const s = parseStruct('S', source, constants);
    expect(s.members.map((m) => [m.name, m.offset])).toEqual([
      ['a', 0],
      ['b', 16],
      ['c', 28],
      ['d', 32],
      ['e', 48],
      ['f', 112],
      ['g', 160],
      ['h', 176],
      ['i', 180],
    ]);
    expect(s.size).toBe(224);
    expect(parseStruct('P', 'struct P { size: u32, alpha_sq: f32, }', constants).size).toBe(8);
  });

  for (const table of TABLES) {
    it(`${table.struct} (${table.shader}) matches the WGSL struct`, () => {
      const source = SHADER_SOURCES[table.shader];
      expect(source, `shaders/${table.shader}`).toBeDefined();
      const struct = parseStruct(table.struct, source, constants);
      expect(tableMembers(table)).toEqual(wgslMembers(struct, constants));
      expect(table.size).toBe(struct.size);
    });
  }

  it('every struct a shader binds as a uniform has a table', () => {
    const missing: string[] = [];
    for (const [file, text] of Object.entries(SHADER_SOURCES)) {
      for (const m of stripComments(text).matchAll(/var<uniform>\s+\w+\s*:\s*(\w+)/g)) {
        const struct = m[1];
        if (!new RegExp(`\\bstruct\\s+${struct}\\b`).test(Object.values(SHADER_SOURCES).join('\n'))) continue; // a built-in type (vec4u)
        // The declaring file: this one, else the one file that declares the struct.
        const declaring = new RegExp(`\\bstruct\\s+${struct}\\b`).test(text)
          ? file
          : Object.keys(SHADER_SOURCES).find((f) => new RegExp(`\\bstruct\\s+${struct}\\b`).test(SHADER_SOURCES[f]));
        if (!TABLES.some((t) => t.struct === struct && t.shader === declaring))
          missing.push(`${struct} (${declaring}, bound in ${file})`);
      }
    }
    expect(missing).toEqual([]);
  });

  it('StudioShade starts with ShadeFrame, so writeShadeFrameHead fills either', () => {
    for (const [name, field] of Object.entries(SHADE_FRAME_LAYOUT.fields)) {
      expect(STUDIO_SHADE_LAYOUT.fields[name as keyof typeof STUDIO_SHADE_LAYOUT.fields]).toEqual(field);
    }
  });

  it('writes u32 fields as integers and the others as f32, and refuses values that would spill into the next field', () => {
    const bytes = packUniform(
      precompute.LOGIT_FILTER_PARAMS_LAYOUT,
      { size: 64, srcOffset: 7, alphaSq: 0.25, coneCosine: 0.5 },
      32,
    );
    expect(bytes.byteLength).toBe(32);
    expect([...new Uint32Array(bytes, 0, 2)]).toEqual([64, 7]);
    expect([...new Float32Array(bytes, 8, 2)]).toEqual([0.25, 0.5]);
    expect(() => writeUniform(QUANTIZATION_LAYOUT, new ArrayBuffer(32), { boxMin: [1, 2, 3, 4, 5] })).toThrow(
      RangeError,
    );
  });
});
