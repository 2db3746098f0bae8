// A PLY writer for tests, written independently of the loader so the two cannot share a mistake.
import type { PlyScalarType } from '../../src/loader/ply-types.ts';

export type TestFormat = 'binary_little_endian' | 'binary_big_endian' | 'ascii';

export interface TestProperty {
  name: string;
  type: PlyScalarType | string; // aliases like float32 allowed
  /** For list properties: count and item types. */
  list?: { countType: string; itemType: string };
}

export interface TestElement {
  name: string;
  properties: TestProperty[];
  /** One array per record: scalar values, or for a list property an array of items. */
  rows: (number | number[])[][];
  /** Declared count, if it should lie. */
  declaredCount?: number;
}

const SIZES: Record<string, number> = {
  char: 1,
  int8: 1,
  uchar: 1,
  uint8: 1,
  short: 2,
  int16: 2,
  ushort: 2,
  uint16: 2,
  int: 4,
  int32: 4,
  uint: 4,
  uint32: 4,
  float: 4,
  float32: 4,
  double: 8,
  float64: 8,
};

function writeScalar(view: DataView, offset: number, type: string, value: number, le: boolean): number {
  switch (type) {
    case 'char':
    case 'int8':
      view.setInt8(offset, value);
      break;
    case 'uchar':
    case 'uint8':
      view.setUint8(offset, value);
      break;
    case 'short':
    case 'int16':
      view.setInt16(offset, value, le);
      break;
    case 'ushort':
    case 'uint16':
      view.setUint16(offset, value, le);
      break;
    case 'int':
    case 'int32':
      view.setInt32(offset, value, le);
      break;
    case 'uint':
    case 'uint32':
      view.setUint32(offset, value, le);
      break;
    case 'float':
    case 'float32':
      view.setFloat32(offset, value, le);
      break;
    case 'double':
    case 'float64':
      view.setFloat64(offset, value, le);
      break;
    default:
      throw new Error(`test writer: unknown type ${type}`);
  }
  return SIZES[type];
}

export function writePly(
  format: TestFormat,
  elements: TestElement[],
  options: { comments?: string[]; crlf?: boolean } = {},
): Uint8Array {
  const nl = options.crlf ? '\r\n' : '\n';
  const lines = ['ply', `format ${format} 1.0`, ...(options.comments ?? []).map((c) => `comment ${c}`)];
  for (const e of elements) {
    lines.push(`element ${e.name} ${e.declaredCount ?? e.rows.length}`);
    for (const p of e.properties) {
      lines.push(
        p.list ? `property list ${p.list.countType} ${p.list.itemType} ${p.name}` : `property ${p.type} ${p.name}`,
      );
    }
  }
  lines.push('end_header');
  const header = new TextEncoder().encode(lines.join(nl) + nl);
  if (format === 'ascii') {
    const body = elements
      .map((e) =>
        e.rows
          .map((r) => r.map((v) => (Array.isArray(v) ? [v.length, ...v].join(' ') : String(v))).join(' '))
          .join('\n'),
      )
      .filter((s) => s.length > 0)
      .join('\n');
    const bytes = new TextEncoder().encode(body + '\n');
    const out = new Uint8Array(header.length + bytes.length);
    out.set(header);
    out.set(bytes, header.length);
    return out;
  }
  const le = format === 'binary_little_endian';
  let size = 0;
  for (const e of elements) {
    for (const r of e.rows) {
      e.properties.forEach((p, i) => {
        const v = r[i];
        size += p.list ? SIZES[p.list.countType] + (v as number[]).length * SIZES[p.list.itemType] : SIZES[p.type];
      });
    }
  }
  const out = new Uint8Array(header.length + size);
  out.set(header);
  const view = new DataView(out.buffer);
  let o = header.length;
  for (const e of elements) {
    for (const r of e.rows) {
      e.properties.forEach((p, i) => {
        const v = r[i];
        if (p.list) {
          const items = v as number[];
          o += writeScalar(view, o, p.list.countType, items.length, le);
          for (const item of items) o += writeScalar(view, o, p.list.itemType, item, le);
        } else {
          o += writeScalar(view, o, p.type, v as number, le);
        }
      });
    }
  }
  return out;
}

/** Property names of a standard 3DGS vertex in the INRIA order. */
export function gaussianProperties(options: { shRest?: number; scales?: 2 | 3; material?: boolean } = {}): string[] {
  const names = ['x', 'y', 'z', 'nx', 'ny', 'nz', 'f_dc_0', 'f_dc_1', 'f_dc_2'];
  for (let i = 0; i < (options.shRest ?? 0); i++) names.push(`f_rest_${i}`);
  names.push('opacity');
  for (let i = 0; i < (options.scales ?? 3); i++) names.push(`scale_${i}`);
  names.push('rot_0', 'rot_1', 'rot_2', 'rot_3');
  if (options.material)
    names.push('refl_strength', 'metalness', 'roughness', 'ori_color_0', 'ori_color_1', 'ori_color_2');
  return names;
}

/** Deterministic PRNG, the one the scene generator uses. */
export { mulberry32 as rng } from '../../scripts/scenes/prng.ts';

/** Random raw (pre-activation) values for the named properties. */
export function randomRow(names: string[], random: () => number): number[] {
  return names.map((n) => {
    if (n === 'x' || n === 'y' || n === 'z') return (random() - 0.5) * 10;
    if (n.startsWith('scale_')) return -6 + random() * 4;
    if (n.startsWith('rot_')) return random() * 2 - 1;
    if (n.startsWith('n')) return 0;
    return (random() - 0.5) * 4;
  });
}

export function floatElement(names: string[], rows: number[][], type = 'float'): TestElement {
  return { name: 'vertex', properties: names.map((name) => ({ name, type })), rows };
}
