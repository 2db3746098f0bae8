import type { Prng } from './prng.ts';

/**
 * Edits of a decoded JSON document (a glTF's accessors and buffer views, a SOG's meta.json), which reach the
 * readers' checks past the JSON parser that byte noise rarely gets through. A key's value is replaced from a pool
 * for that key where the formats give it meaning (component types, accessor types, meshopt modes), else from
 * values on the edges of what readers accept.
 */
type Json = null | boolean | number | string | Json[] | { [key: string]: Json };

const NUMBERS = [
  0,
  -1,
  1,
  2,
  3,
  4,
  0.5,
  255,
  256,
  65535,
  65536,
  2 ** 24,
  2 ** 31 - 1,
  2 ** 31,
  2 ** 32,
  2 ** 53,
  1e300,
  -1e300,
  1e-300,
];
const STRINGS = [
  '',
  'x',
  '../meta.json',
  '/etc/passwd',
  'http://example.invalid/x.bin',
  'data:,',
  'data:application/octet-stream;base64,@@@',
  'means_l.webp',
  '\u0000',
  'a'.repeat(300),
];

/** Values with a meaning in the formats, by key name. */
const BY_KEY: Record<string, readonly Json[]> = {
  componentType: [5120, 5121, 5122, 5123, 5125, 5126, 5124, 5130, 0, -1],
  type: ['SCALAR', 'VEC2', 'VEC3', 'VEC4', 'MAT2', 'MAT4', 'vec3', ''],
  mode: ['ATTRIBUTES', 'TRIANGLES', 'INDICES', 'x', 0, 4, 7],
  filter: ['NONE', 'OCTAHEDRAL', 'QUATERNION', 'EXPONENTIAL', 'COLOR', 'x'],
  normalized: [true, false, 1, 'yes'],
  version: [1, 2, 3, 0, -1, 99, '2.0', '1.0', '3.0', null],
  minVersion: ['2.0', '2.1', '3.0'],
  count: [0, 1, 2, 3, 255, 256, 65535, 65536, 2 ** 24, 2 ** 31, 2 ** 32 + 1, -1, 0.5, 1e300],
  byteStride: [0, 1, 2, 3, 4, 5, 12, 252, 256, 1024, -4],
  bands: [0, 1, 2, 3, 4, -1],
  kernel: ['ellipse', 'circle', 'x'],
  colorSpace: ['srgb_rec709_display', 'lin_rec709_display', 'x'],
  extensionsRequired: [['EXT_unknown'], [], ['EXT_meshopt_compression', 'KHR_gaussian_splatting']],
};

interface Slot {
  readonly parent: Json[] | { [key: string]: Json };
  readonly key: string | number;
}

/** Every value's slot in the document, breadth first, at most `limit` (long arrays contribute their first items). */
function slots(doc: Json, limit = 4000): Slot[] {
  const out: Slot[] = [];
  const queue: Json[] = [doc];
  while (queue.length > 0 && out.length < limit) {
    const node = queue.shift()!;
    if (Array.isArray(node)) {
      for (let i = 0; i < Math.min(node.length, 24); i++) {
        out.push({ parent: node, key: i });
        queue.push(node[i]);
      }
      if (node.length > 24) out.push({ parent: node, key: node.length - 1 });
    } else if (node !== null && typeof node === 'object') {
      for (const key of Object.keys(node)) {
        out.push({ parent: node, key });
        queue.push(node[key]);
      }
    }
  }
  return out;
}

const get = (s: Slot): Json => (s.parent as Record<string | number, Json>)[s.key];
const set = (s: Slot, v: Json) => {
  (s.parent as Record<string | number, Json>)[s.key] = v;
};

function newValue(rng: Prng, old: Json, key: string | number): Json {
  const pool = typeof key === 'string' ? BY_KEY[key] : undefined;
  if (pool && rng.chance(0.7)) return structuredClone(rng.pick(pool));
  if (typeof old === 'number') {
    if (rng.chance(0.5)) return rng.pick(NUMBERS);
    return rng.pick([old + 1, old - 1, old * 2, -old, old + 4, Math.floor(old / 2), old * 1e6]);
  }
  if (typeof old === 'string') return rng.chance(0.3) ? old + rng.pick(['', '#', '%20', '.bak']) : rng.pick(STRINGS);
  if (Array.isArray(old)) {
    const copy = [...old];
    switch (rng.int(4)) {
      case 0:
        return [];
      case 1:
        copy.splice(rng.int(copy.length + 1), 1);
        return copy;
      case 2:
        if (copy.length) copy.push(structuredClone(copy[rng.int(copy.length)]));
        return copy;
      default:
        return copy.reverse();
    }
  }
  return rng.pick<Json>([null, 0, '', [], {}, true, -1]);
}

/** One to three edits: a value replaced, a key removed, a member duplicated, a value moved to another slot. */
export function mutateJson(rng: Prng, doc: unknown): unknown {
  const root = structuredClone(doc) as Json;
  const edits = rng.geometric(3);
  for (let e = 0; e < edits; e++) {
    const all = slots(root);
    if (all.length === 0) break;
    const s = rng.pick(all);
    const action = rng.int(10);
    if (action < 6) set(s, newValue(rng, get(s), s.key));
    else if (action < 8 && !Array.isArray(s.parent)) delete (s.parent as Record<string, Json>)[s.key as string];
    else if (action < 9) set(s, structuredClone(get(rng.pick(all))) ?? null);
    else if (Array.isArray(s.parent)) s.parent.splice(Number(s.key), 0, structuredClone(get(s)));
  }
  return root;
}
