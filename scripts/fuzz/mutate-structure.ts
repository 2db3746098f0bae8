import { gzipBomb, zstdRleBomb } from '../../tests/helpers/spz-writer.ts';
import type { FileSet, Seed } from './corpus.ts';
import {
  fixPngCrcs,
  gunzip,
  gzip,
  parseGlb,
  readZip,
  splitPly,
  text,
  writeGlb,
  writeZip,
  type ZipEntrySpec,
} from './containers.ts';
import { BYTE_MUTATIONS, concatBytes } from './mutate-bytes.ts';
import { mutateJson } from './mutate-json.ts';
import type { Prng } from './prng.ts';

/**
 * Mutations that know a format's structure: header fields, counts, property lists, JSON members, zip entries,
 * gzip and zstd framing, and bombs (tiny files that claim or inflate to huge sizes). Each returns the edited file
 * set, or null where it does not apply to this seed (the input then gets byte mutations only).
 */
export interface StructuralMutation {
  readonly name: string;
  apply(rng: Prng, set: FileSet, seeds: readonly Seed[]): FileSet | null;
}

const latin1 = new TextDecoder('latin1');
const withFile = (set: FileSet, name: string, bytes: Uint8Array): FileSet => {
  const files = new Map(set.files);
  files.set(name, bytes);
  return { main: set.main, files };
};
const mainBytes = (set: FileSet): Uint8Array => set.files.get(set.main)!;
const withMain = (set: FileSet, bytes: Uint8Array): FileSet => withFile(set, set.main, bytes);
const u32 = (b: Uint8Array) => new DataView(b.buffer, b.byteOffset, b.length);

const BIG = [0, 1, 2, 255, 256, 65535, 65536, 2 ** 24, 2 ** 31 - 1, 2 ** 31, 2 ** 32 - 1];
const pickCount = (rng: Prng, n: number): string =>
  String(
    rng.pick<number | string>([
      0,
      1,
      n - 1,
      n + 1,
      2 * n,
      2 ** 31 - 1,
      2 ** 31,
      2 ** 32 - 1,
      2 ** 32 + 1,
      -1,
      1e9,
      16 * 2 ** 20 + 1,
      'abc',
      '1.5',
      '',
      '0x10',
    ]),
  );

// --------------------------------------------------------------------------------------------------- PLY

const PLY_TYPES = [
  'char',
  'uchar',
  'short',
  'ushort',
  'int',
  'uint',
  'float',
  'double',
  'int8',
  'float64',
  'half',
  'int64',
  'bogus',
  'list uchar int',
  'list uint float',
  'list float float',
];

function editPlyHeader(rng: Prng, set: FileSet, edit: (lines: string[], rng: Prng) => void): FileSet | null {
  const split = splitPly(mainBytes(set));
  if (!split) return null;
  const crlf = split.header.includes('\r\n');
  const lines = split.header.split(/\r?\n/).slice(0, -1);
  edit(lines, rng);
  const header = text(lines.join(crlf ? '\r\n' : '\n') + (crlf ? '\r\n' : '\n'));
  return withMain(set, concatBytes(header, split.body));
}

const indexOf = (lines: string[], re: RegExp): number[] => lines.flatMap((l, i) => (re.test(l) ? [i] : []));

export const PLY_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'ply-element-count',
    apply: (rng, set) =>
      editPlyHeader(rng, set, (lines) => {
        const at = indexOf(lines, /^element /);
        if (!at.length) return;
        const i = rng.pick(at);
        const [, name, count] = lines[i].split(/\s+/);
        lines[i] = `element ${name} ${pickCount(rng, Number(count))}`;
      }),
  },
  {
    name: 'ply-property-type',
    apply: (rng, set) =>
      editPlyHeader(rng, set, (lines) => {
        const at = indexOf(lines, /^property /);
        if (!at.length) return;
        const i = rng.pick(at);
        const name = lines[i].split(/\s+/).at(-1);
        lines[i] = `property ${rng.pick(PLY_TYPES)} ${name}`;
      }),
  },
  {
    name: 'ply-property-list',
    apply: (rng, set) =>
      editPlyHeader(rng, set, (lines) => {
        const at = indexOf(lines, /^property /);
        if (!at.length) return;
        const i = rng.pick(at);
        switch (rng.int(4)) {
          case 0:
            lines.splice(i, 1);
            break;
          case 1:
            lines.splice(i, 0, lines[i]);
            break;
          case 2: {
            const j = rng.pick(at);
            [lines[i], lines[j]] = [lines[j], lines[i]];
            break;
          }
          default: {
            const parts = lines[i].split(/\s+/);
            parts[parts.length - 1] = rng.pick([
              'f_rest_44',
              'f_rest_45',
              'scale_2',
              'scale_3',
              'rot_4',
              'x',
              'opacity',
              'refl_strength',
              'roughness',
              'f_dc_3',
              '',
            ]);
            lines[i] = parts.join(' ');
          }
        }
      }),
  },
  {
    name: 'ply-format-line',
    apply: (rng, set) =>
      editPlyHeader(rng, set, (lines) => {
        const i = lines.findIndex((l) => l.startsWith('format '));
        if (i < 0) return;
        const format = rng.pick(['ascii', 'binary_little_endian', 'binary_big_endian', 'binary_middle_endian', '']);
        const version = rng.pick(['1.0', '1.0', '2.0', '', 'x']);
        if (rng.chance(0.1)) lines.splice(i, 1);
        else lines[i] = `format ${format} ${version}`.trim();
      }),
  },
  {
    name: 'ply-extra-element',
    apply: (rng, set) =>
      editPlyHeader(rng, set, (lines) => {
        const vertex = lines.findIndex((l) => l.startsWith('element vertex'));
        const count = rng.pick([0, 1, 3, 1000, 2 ** 31 - 1, 2 ** 32 - 1]);
        const block = [
          `element face ${count}`,
          rng.pick(['property list uchar int vertex_indices', 'property float q', 'property list uint uint big']),
        ];
        const at = rng.chance(0.5) && vertex >= 0 ? vertex : lines.length - 1;
        lines.splice(at, 0, ...block);
      }),
  },
  {
    name: 'ply-header-lines',
    apply: (rng, set) =>
      editPlyHeader(rng, set, (lines) => {
        switch (rng.int(5)) {
          case 0:
            lines.splice(1 + rng.int(lines.length - 1), 0, `comment ${'x'.repeat(rng.pick([10, 4000, 70000]))}`);
            break;
          case 1:
            lines[0] = rng.pick(['PLY', 'ply ', 'ply\u0000', '']);
            break;
          case 2:
            lines.pop(); // end_header
            break;
          case 3:
            lines.splice(
              1 + rng.int(lines.length - 1),
              0,
              rng.pick(['obj_info x', 'element', 'property', 'end_header', 'property float', 'element vertex']),
            );
            break;
          default: {
            const i = rng.int(lines.length);
            lines[i] = lines[i].replace(/ /g, rng.pick(['\t', '  ', ' \t ']));
          }
        }
      }),
  },
];

const ASCII_TOKENS = [
  'nan',
  'NaN',
  'inf',
  '-inf',
  '1e309',
  '-1e309',
  '-',
  '',
  '0x1f',
  '1e-400',
  '++1',
  '9'.repeat(400),
  '1.0.0',
  '3,5',
  '∞',
];

export const PLY_ASCII_MUTATIONS: readonly StructuralMutation[] = [
  ...PLY_MUTATIONS,
  {
    name: 'ply-ascii-token',
    apply: (rng, set) => {
      const split = splitPly(mainBytes(set));
      if (!split) return null;
      const body = latin1.decode(split.body).split('\n');
      const edits = rng.geometric(4);
      for (let e = 0; e < edits && body.length > 0; e++) {
        const r = rng.int(body.length);
        const tokens = body[r].split(' ');
        switch (rng.int(4)) {
          case 0:
            tokens[rng.int(tokens.length)] = rng.pick(ASCII_TOKENS);
            break;
          case 1:
            tokens.splice(rng.int(tokens.length), 1);
            break;
          case 2:
            tokens.push(rng.pick(['0', '1', 'x']));
            break;
          default:
            if (r + 1 < body.length) body.splice(r, 2, `${body[r]} ${body[r + 1]}`);
        }
        if (body[r] !== undefined && tokens.length) body[r] = tokens.join(' ');
      }
      return withMain(set, concatBytes(text(split.header), text(body.join('\n'))));
    },
  },
];

// --------------------------------------------------------------------------------------------------- SPZ

/** The attribute blocks of an SPZ 2/3 payload (16-byte header, then positions, alphas, colours, scales, rotations, SH). */
function spzPayloadBoundaries(payload: Uint8Array): number[] {
  if (payload.length < 16) return [0];
  const v = u32(payload);
  const n = Math.min(v.getUint32(8, true), 1 << 20);
  const version = v.getUint32(4, true);
  const out = [4, 8, 12, 13, 14, 15, 16];
  let at = 16;
  for (const per of [9, 1, 3, 3, version >= 3 ? 4 : 3]) {
    at += per * n;
    out.push(at);
  }
  return out.filter((o) => o <= payload.length);
}

const ZSTD_BOMB_BLOCKS = [2, 64, 1024, 8192];

export const SPZ_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'spz-header-field',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const gz = bytes[0] === 0x1f && bytes[1] === 0x8b;
      const payload = gz ? gunzip(bytes) : bytes.slice();
      if (!payload || payload.length < 16) return null;
      const v = u32(payload);
      const field = rng.pick(gz ? [4, 8, 12, 13, 14, 15] : [4, 8, 12, 13, 14, 15, 16]);
      if (field === 4) v.setUint32(4, rng.pick([0, 1, 2, 3, 4, 5, 2 ** 32 - 1]), true);
      else if (field === 8 || field === 16) v.setUint32(field, rng.pick(BIG), true);
      else payload[field] = rng.pick([0, 1, 2, 3, 4, 5, 8, 12, 24, 31, 32, 128, 255]);
      return withMain(set, gz ? gzip(payload) : payload);
    },
  },
  {
    name: 'spz-payload-bytes',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      if (!(bytes[0] === 0x1f && bytes[1] === 0x8b)) return null;
      const payload = gunzip(bytes);
      if (!payload) return null;
      const m = rng.pick(BYTE_MUTATIONS);
      return withMain(set, gzip(m.apply(rng, payload, spzPayloadBoundaries(payload))));
    },
  },
  {
    name: 'gzip-framing',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      if (!(bytes[0] === 0x1f && bytes[1] === 0x8b) || bytes.length < 18) return null;
      const v = u32(bytes);
      switch (rng.int(5)) {
        case 0: // ISIZE
          v.setUint32(bytes.length - 4, rng.pick(BIG), true);
          return withMain(set, bytes);
        case 1: // CRC
          v.setUint32(bytes.length - 8, rng.u32(), true);
          return withMain(set, bytes);
        case 2: // header flags: FEXTRA, FNAME, FCOMMENT, FHCRC, reserved
          bytes[3] = rng.pick([2, 4, 8, 16, 0x20, 0xe0, 0xff]);
          if (rng.chance(0.3)) bytes[2] = rng.pick([0, 7, 9, 255]);
          return withMain(set, bytes);
        case 3: {
          // Two members, or trailing bytes after the member.
          const payload = gunzip(bytes);
          if (!payload) return null;
          const cut = rng.int(payload.length + 1);
          const tail = rng.chance(0.5)
            ? gzip(payload.subarray(cut))
            : rng.pick([Uint8Array.of(0), Uint8Array.of(0x1f, 0x8b), new Uint8Array(100)]);
          return withMain(set, concatBytes(gzip(payload.subarray(0, cut)), tail));
        }
        default: // the member ends early, with a trailer of its own
          return withMain(
            set,
            concatBytes(bytes.subarray(0, rng.int(bytes.length - 8)), bytes.subarray(bytes.length - 8)),
          );
      }
    },
  },
  {
    name: 'gzip-bomb',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const gz = bytes[0] === 0x1f && bytes[1] === 0x8b;
      const payload = gz ? gunzip(bytes) : null;
      const head = (payload ?? new Uint8Array(16)).slice(0, 16);
      if (rng.chance(0.5)) u32(head).setUint32(8, rng.pick([1 << 20, 16 << 20, 2 ** 31]), true);
      const zeros = rng.pick([1 << 20, 1 << 24, 1 << 27, 2 ** 28 + 7]);
      const declared = rng.pick([undefined, 0, 16, 2 ** 32 - 1]);
      return withMain(set, gzipBomb(head, zeros, declared));
    },
  },
  {
    name: 'spz4-toc',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      if (latin1.decode(bytes.subarray(0, 4)) !== 'NGSP' || bytes.length < 32) return null;
      const v = u32(bytes);
      const toc = v.getUint32(16, true);
      const streams = bytes[15];
      if (toc + 16 * streams > bytes.length || streams === 0) return null;
      const at = toc + 16 * rng.int(streams) + (rng.chance(0.5) ? 0 : 8);
      v.setBigUint64(
        at,
        BigInt(rng.pick([0, 1, 2 ** 31, 2 ** 32 + 1, 2 ** 40, 2 ** 53])) + (rng.chance(0.3) ? 0n : BigInt(rng.int(64))),
        true,
      );
      return withMain(set, bytes);
    },
  },
  {
    name: 'spz4-stream',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      if (latin1.decode(bytes.subarray(0, 4)) !== 'NGSP' || bytes.length < 32) return null;
      const v = u32(bytes);
      const toc = v.getUint32(16, true);
      const streams = bytes[15];
      if (streams === 0 || toc + 16 * streams > bytes.length) return null;
      const sizes = Array.from({ length: streams }, (_, i) => Number(v.getBigUint64(toc + 16 * i, true)));
      const uncompressed = Array.from({ length: streams }, (_, i) => Number(v.getBigUint64(toc + 16 * i + 8, true)));
      let at = toc + 16 * streams;
      const frames: Uint8Array[] = [];
      for (const s of sizes) {
        frames.push(bytes.subarray(at, Math.min(bytes.length, at + s)));
        at += s;
      }
      const i = rng.int(streams);
      switch (rng.int(3)) {
        case 0: // a bomb in one stream, the TOC telling its true compressed size and a small uncompressed one
          frames[i] = zstdRleBomb(
            rng.pick(ZSTD_BOMB_BLOCKS),
            rng.pick<number | false>([false, 2 ** 40, uncompressed[i]]),
          );
          break;
        case 1: {
          const j = rng.int(streams);
          [frames[i], frames[j]] = [frames[j], frames[i]];
          break;
        }
        default:
          frames[i] = frames[rng.int(streams)];
      }
      const head = bytes.slice(0, toc + 16 * streams);
      const hv = u32(head);
      frames.forEach((f, k) => hv.setBigUint64(toc + 16 * k, BigInt(f.length), true));
      return withMain(set, concatBytes(head, ...frames));
    },
  },
];

// ------------------------------------------------------------------------------------------------ .splat

export const SPLAT_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'splat-field',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      const rows = Math.floor(bytes.length / 32);
      if (rows === 0) return null;
      const v = u32(bytes);
      for (let e = rng.geometric(4); e > 0; e--) {
        const row = 32 * rng.int(rows);
        if (rng.chance(0.6))
          v.setFloat32(row + 4 * rng.int(6), rng.pick([Number.NaN, Infinity, -Infinity, 3.4e38, 0, -1, 1e-45]), true);
        else
          bytes.set(
            rng.pick([
              [128, 128, 128, 128],
              [0, 0, 0, 0],
              [255, 255, 255, 255],
            ]),
            row + 28,
          );
      }
      return withMain(set, bytes);
    },
  },
  {
    name: 'splat-rows',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const rows = Math.floor(bytes.length / 32);
      const cut = 32 * rng.int(rows + 1);
      return withMain(
        set,
        rng.chance(0.5) ? bytes.slice(0, cut + rng.pick([0, 1, 16, 31])) : concatBytes(bytes, bytes.subarray(0, cut)),
      );
    },
  },
];

// --------------------------------------------------------------------------------------------------- glTF

const isRecord = (value: unknown): value is Record<string, unknown> =>
  typeof value === 'object' && value !== null && !Array.isArray(value);

type GltfDoc = {
  accessors?: Record<string, unknown>[];
  bufferViews?: Record<string, unknown>[];
  buffers?: Record<string, unknown>[];
  meshes?: { primitives?: Record<string, unknown>[] }[];
};

/** Edits of the glTF fields readers size things by: accessors, buffer views (meshopt's included), buffers. */
function mutateGltfFields(rng: Prng, json: unknown): unknown {
  // Earlier edits may have left anything anywhere: only objects are edited as glTF objects.
  if (!isRecord(json)) return mutateJson(rng, json);
  const doc = structuredClone(json) as GltfDoc;
  const pick = <T>(list: T[] | undefined): T | undefined => {
    if (!Array.isArray(list) || list.length === 0) return undefined;
    const item = rng.pick(list);
    return isRecord(item) ? item : undefined;
  };
  switch (rng.int(5)) {
    case 0: {
      const a = pick(doc.accessors);
      if (!a) break;
      const key = rng.pick(['count', 'componentType', 'byteOffset', 'type', 'normalized', 'bufferView', 'sparse']);
      a[key] = rng.pick<unknown>(
        key === 'componentType'
          ? [5120, 5121, 5122, 5123, 5125, 5126, 0]
          : key === 'type'
            ? ['SCALAR', 'VEC2', 'VEC3', 'VEC4', 'MAT4']
            : key === 'sparse'
              ? [{ count: 1, indices: { bufferView: 0, componentType: 5125 }, values: { bufferView: 0 } }]
              : [0, 1, 3, -1, 2 ** 31, 2 ** 32, 99, 1e300, null, '1'],
      );
      break;
    }
    case 1: {
      const v = pick(doc.bufferViews);
      if (!v) break;
      const exts = v.extensions;
      const meshopt = isRecord(exts) ? exts.EXT_meshopt_compression : undefined;
      const ext = isRecord(meshopt) ? meshopt : undefined;
      const target = ext && rng.chance(0.6) ? ext : v;
      const key = rng.pick(
        ext === target
          ? ['byteOffset', 'byteLength', 'byteStride', 'count', 'mode', 'filter', 'buffer']
          : ['byteOffset', 'byteLength', 'byteStride', 'buffer'],
      );
      target[key] = rng.pick<unknown>(
        key === 'mode'
          ? ['ATTRIBUTES', 'TRIANGLES', 'INDICES', 'X']
          : key === 'filter'
            ? ['NONE', 'OCTAHEDRAL', 'QUATERNION', 'EXPONENTIAL', 'COLOR']
            : [0, 1, 2, 3, 4, 8, 252, 256, -4, 2 ** 31, 2 ** 32 + 4, 1e300, null],
      );
      break;
    }
    case 2: {
      const b = pick(doc.buffers);
      if (!b) break;
      b.byteLength = rng.pick([0, 1, 2 ** 31, 2 ** 32, -1, (Number(b.byteLength) || 0) + rng.pick([-4, 4, 1000])]);
      break;
    }
    case 3: {
      const p = pick(pick(doc.meshes)?.primitives);
      if (!p) break;
      const attributes = isRecord(p.attributes) ? p.attributes : undefined;
      if (attributes && rng.chance(0.6)) {
        const keys = Object.keys(attributes);
        const k = rng.pick(keys);
        if (rng.chance(0.4)) delete attributes[k];
        else attributes[k] = rng.pick<unknown>([0, keys.length, 999, -1, null, attributes[rng.pick(keys)]]);
      } else p.mode = rng.pick([0, 1, 4, 7, null]);
      break;
    }
    default:
      return mutateJson(rng, doc);
  }
  return doc;
}

export const GLB_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'gltf-json',
    apply: (rng, set) => {
      const glb = parseGlb(mainBytes(set));
      return glb ? withMain(set, writeGlb(mutateJson(rng, glb.json), glb.bin)) : null;
    },
  },
  {
    name: 'gltf-fields',
    apply: (rng, set) => {
      const glb = parseGlb(mainBytes(set));
      if (!glb) return null;
      let json = glb.json;
      for (let e = rng.geometric(3); e > 0; e--) json = mutateGltfFields(rng, json);
      return withMain(set, writeGlb(json, glb.bin));
    },
  },
  {
    name: 'glb-chunks',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const glb = parseGlb(bytes);
      if (!glb) return null;
      const json = text(JSON.stringify(glb.json));
      switch (rng.int(5)) {
        case 0: // a second JSON chunk, or an unknown chunk type before BIN
          return withMain(
            set,
            writeGlb(glb.json, glb.bin, [
              rng.chance(0.5) ? chunkOf(0x4e4f534a, json) : chunkOf(rng.u32(), new Uint8Array(rng.pick([0, 4, 64]))),
            ]),
          );
        case 1: {
          // BIN first, JSON second
          const out = writeGlb(glb.json, glb.bin);
          const jsonEnd = 20 + u32(out).getUint32(12, true);
          return withMain(set, concatBytes(out.subarray(0, 12), out.subarray(jsonEnd), out.subarray(12, jsonEnd)));
        }
        case 2: {
          const out = bytes.slice();
          u32(out).setUint32(rng.pick([4, 8, 12]), rng.pick(BIG), true);
          return withMain(set, out);
        }
        case 3: {
          // the BIN chunk's length field
          const out = bytes.slice();
          const jsonEnd = 20 + u32(out).getUint32(12, true);
          if (jsonEnd + 8 > out.length) return null;
          u32(out).setUint32(jsonEnd, rng.pick(BIG), true);
          return withMain(set, out);
        }
        default: // BIN shortened under its views
          return withMain(set, writeGlb(glb.json, glb.bin ? glb.bin.subarray(0, rng.int(glb.bin.length + 1)) : null));
      }
    },
  },
];

function chunkOf(type: number, data: Uint8Array): Uint8Array {
  const head = new Uint8Array(8);
  u32(head).setUint32(0, data.length, true);
  u32(head).setUint32(4, type, true);
  return concatBytes(head, data);
}

const URIS = [
  'splats.bin',
  'missing.bin',
  '../splats.bin',
  'https://elsewhere.invalid/splats.bin',
  '//elsewhere.invalid/x',
  'data:application/octet-stream;base64,AAAA',
  'data:application/octet-stream;base64,@@@',
  'data:,',
  'splats%2ebin',
  '',
  'file:///etc/passwd',
  'javascript:alert(1)',
];

export const GLTF_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'gltf-json',
    apply: (rng, set) => {
      const json = parseJson(mainBytes(set));
      return json === undefined ? null : withMain(set, text(JSON.stringify(mutateJson(rng, json))));
    },
  },
  {
    name: 'gltf-fields',
    apply: (rng, set) => {
      let json = parseJson(mainBytes(set));
      if (json === undefined) return null;
      for (let e = rng.geometric(3); e > 0; e--) json = mutateGltfFields(rng, json);
      return withMain(set, text(JSON.stringify(json)));
    },
  },
  {
    name: 'gltf-uri',
    apply: (rng, set) => {
      const json = parseJson(mainBytes(set)) as GltfDoc | undefined;
      const buffer = isRecord(json) && Array.isArray(json.buffers) ? json.buffers[0] : undefined;
      if (!isRecord(buffer)) return null;
      if (typeof buffer.uri === 'string' && buffer.uri.startsWith('data:') && rng.chance(0.5)) {
        // the data URI cut short or padded, so its length disagrees with byteLength
        const uri = buffer.uri;
        buffer.uri = rng.chance(0.5) ? uri.slice(0, rng.int(uri.length)) : `${uri}${'A'.repeat(rng.pick([1, 4, 400]))}`;
      } else buffer.uri = rng.pick(URIS);
      return withMain(set, text(JSON.stringify(json)));
    },
  },
  {
    name: 'gltf-sibling',
    apply: (rng, set) => {
      const others = [...set.files.keys()].filter((n) => n !== set.main);
      if (!others.length) return null;
      const name = rng.pick(others);
      if (rng.chance(0.3)) {
        const files = new Map(set.files);
        files.delete(name);
        return { main: set.main, files };
      }
      const bytes = set.files.get(name)!;
      return withFile(set, name, rng.pick(BYTE_MUTATIONS).apply(rng, bytes, [0, bytes.length >> 1, bytes.length]));
    },
  },
];

function parseJson(bytes: Uint8Array): unknown {
  try {
    return JSON.parse(new TextDecoder().decode(bytes));
  } catch {
    return undefined;
  }
}

// ---------------------------------------------------------------------------------------------------- SOG

/** A raw deflate stream of `zeros` zero bytes (after `prefix`), the body of a zip bomb entry. */
function deflateBomb(prefix: Uint8Array, zeros: number): Uint8Array {
  const gz = gzipBomb(prefix, zeros);
  return gz.subarray(10, gz.length - 8);
}

function rezip(rng: Prng, entries: ZipEntrySpec[]): Uint8Array {
  const deflate = rng.chance(0.5);
  return writeZip(entries.map((e) => ({ deflate, ...e })));
}

const sogEntries = (set: FileSet): ZipEntrySpec[] | null => {
  const files = readZip(mainBytes(set));
  return files ? [...files].map(([name, data]) => ({ name, data })) : null;
};

const META_FIELDS = ['count', 'version', 'means', 'scales', 'quats', 'sh0', 'shN'];

/** meta.json edits aimed at what SOG sizes things by: count, codebooks, mins/maxs, file names, SH bands. */
function mutateMeta(rng: Prng, json: unknown): unknown {
  if (rng.chance(0.5) || typeof json !== 'object' || json === null) return mutateJson(rng, json);
  const doc = structuredClone(json) as Record<string, Record<string, unknown> | number>;
  const field = rng.pick(META_FIELDS);
  const value = doc[field];
  if (typeof value !== 'object' || value === null)
    doc[field] = rng.pick<number | Record<string, unknown>>([0, 1, 2, 3, 2 ** 31, -1, 1e300, {}]);
  else {
    const key = rng.pick(Object.keys(value).concat(['bands', 'count', 'files']));
    value[key] = rng.pick<unknown>([
      [],
      [0],
      null,
      0,
      1,
      3,
      4,
      2 ** 31,
      -1,
      ['missing.webp'],
      ['../meta.json'],
      [1e300, -1e300],
      'x',
    ]);
  }
  return doc;
}

export const SOG_ZIP_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'sog-meta-json',
    apply: (rng, set) => {
      const entries = sogEntries(set);
      const meta = entries?.find((e) => e.name === 'meta.json');
      const json = meta ? parseJson(meta.data) : undefined;
      if (!entries || !meta || json === undefined) return null;
      meta.data = text(JSON.stringify(mutateMeta(rng, json)));
      return withMain(set, rezip(rng, entries));
    },
  },
  {
    name: 'zip-entries',
    apply: (rng, set, seeds) => {
      const entries = sogEntries(set);
      if (!entries || entries.length === 0) return null;
      const i = rng.int(entries.length);
      switch (rng.int(5)) {
        case 0:
          entries.splice(i, 1);
          break;
        case 1:
          entries.splice(rng.int(entries.length + 1), 0, { ...entries[i] });
          break;
        case 2:
          entries.reverse();
          break;
        case 3:
          entries[i] = {
            ...entries[i],
            name: rng.pick([
              '../meta.json',
              'sub/meta.json',
              'META.JSON',
              '/meta.json',
              `${entries[i].name}\u0000`,
              '',
            ]),
          };
          break;
        default: {
          // an image from another seed: the right name with another size
          const other = sogEntries(rng.pick(seeds).set);
          const same = other?.find((e) => e.name === entries[i].name);
          if (same) entries[i] = { ...same };
        }
      }
      return withMain(set, rezip(rng, entries));
    },
  },
  {
    name: 'zip-entry-bytes',
    apply: (rng, set) => {
      const entries = sogEntries(set);
      if (!entries || entries.length === 0) return null;
      const e = rng.pick(entries);
      e.data = rng.pick(BYTE_MUTATIONS).apply(rng, e.data, [0, 4, 8, 12, 16, 20, 21, 25, 30, e.data.length]);
      return withMain(set, rezip(rng, entries));
    },
  },
  {
    name: 'zip-size-lies',
    apply: (rng, set) => {
      const entries = sogEntries(set);
      if (!entries || entries.length === 0) return null;
      const e = rng.pick(entries);
      if (rng.chance(0.5)) e.claimUncompressed = rng.pick(BIG);
      else e.claimCompressed = rng.pick(BIG);
      return withMain(set, rezip(rng, entries));
    },
  },
  {
    name: 'zip-bomb',
    apply: (rng, set) => {
      const entries = sogEntries(set) ?? [{ name: 'meta.json', data: text('{}') }];
      const e = rng.pick(entries);
      const zeros = rng.pick([1 << 20, 1 << 24, 1 << 27, 2 ** 28]);
      const prefix = e.name === 'meta.json' ? text('{"version":2,"count":1,"pad":"') : e.data.subarray(0, 64);
      e.raw = {
        bytes: deflateBomb(prefix, zeros),
        uncompressedSize: rng.chance(0.5) ? prefix.length + zeros : rng.pick([16, 1024, e.data.length]),
      };
      return withMain(set, writeZip(entries));
    },
  },
];

export const SOG_META_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'sog-meta-json',
    apply: (rng, set) => {
      const json = parseJson(mainBytes(set));
      return json === undefined ? null : withMain(set, text(JSON.stringify(mutateMeta(rng, json))));
    },
  },
  {
    name: 'sog-sibling',
    apply: (rng, set, seeds) => {
      const others = [...set.files.keys()].filter((n) => n !== set.main);
      if (!others.length) return null;
      const name = rng.pick(others);
      const files = new Map(set.files);
      switch (rng.int(3)) {
        case 0:
          files.delete(name);
          break;
        case 1: {
          const swap = rng.pick(seeds).set.files.get(name);
          if (swap) files.set(name, swap);
          break;
        }
        default: {
          const bytes = files.get(name)!;
          files.set(name, rng.pick(BYTE_MUTATIONS).apply(rng, bytes, [0, 4, 8, 12, 16, 20, 21, 25, 30]));
        }
      }
      return { main: set.main, files };
    },
  },
];

// --------------------------------------------------------------------------------------------------- RGBE

export const RGBE_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'rgbe-header',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const head = latin1.decode(bytes.subarray(0, 4096));
      const blank = head.indexOf('\n\n');
      if (blank < 0) return null;
      const lines = head.slice(0, blank).split('\n');
      switch (rng.int(4)) {
        case 0:
          lines[0] = rng.pick(['#?RGBE', '#?XYZE', '#?', '#?RADIANCE ', '#!RADIANCE']);
          break;
        case 1: {
          const i = lines.findIndex((l) => l.startsWith('FORMAT='));
          const line = `FORMAT=${rng.pick(['32-bit_rle_xyze', '32-bit_rle_rgbe', 'x', '', '32-bit_rle_rgbe '])}`;
          if (i >= 0 && rng.chance(0.8)) lines[i] = line;
          else lines.push(line);
          break;
        }
        case 2:
          lines.push(
            rng.pick([
              'EXPOSURE=nan',
              'EXPOSURE=0',
              'EXPOSURE=-1',
              'EXPOSURE=1e40',
              'EXPOSURE=',
              'PRIMARIES=0 0 0 0 0 0 0 0',
              'COLORCORR=nan 1 1',
              `X=${'y'.repeat(rng.pick([10, 5000, 70000]))}`,
            ]),
          );
          break;
        default:
          lines.splice(1 + rng.int(Math.max(1, lines.length - 1)), 1);
      }
      return withMain(set, concatBytes(text(lines.join('\n')), bytes.subarray(blank)));
    },
  },
  {
    name: 'rgbe-resolution',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const head = latin1.decode(bytes.subarray(0, 4096));
      const blank = head.indexOf('\n\n');
      const end = head.indexOf('\n', blank + 2);
      if (blank < 0 || end < 0) return null;
      const size = () =>
        String(rng.pick([0, 1, 2, 23, 24, 25, 47, 48, 49, 8192, 8193, 65535, 65536, 2 ** 31, -5, 1e9]));
      const line = rng.pick([
        () => `-Y ${size()} +X ${size()}`,
        () => `+Y ${size()} -X ${size()}`,
        () => `+X ${size()} -Y ${size()}`,
        () => `-Y ${size()}`,
        () => `-Y 24 +X 48 ${size()}`,
        () => `-Y  24  +X  48`,
        () => `-Z 24 +X 48`,
        () => '',
      ])();
      return withMain(set, concatBytes(bytes.subarray(0, blank + 2), text(line), bytes.subarray(end)));
    },
  },
  {
    name: 'rgbe-scanline',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      const starts = rgbeScanlineStarts(bytes);
      if (!starts.length) return null;
      const at = rng.pick(starts);
      if (rng.chance(0.5)) {
        // the scanline header's width
        bytes[at + 2] = rng.pick([0, 0x7f, 0x80, 0xff]);
        bytes[at + 3] = rng.int(256);
      } else {
        // a run or literal count inside it
        const i = Math.min(bytes.length - 1, at + 4 + rng.int(32));
        bytes[i] = rng.pick([0, 128, 129, 255, 127]);
      }
      return withMain(set, bytes);
    },
  },
];

/** Where new-style RLE scanlines start (02 02, then a 15-bit width). */
export function rgbeScanlineStarts(bytes: Uint8Array): number[] {
  const out: number[] = [];
  for (let i = 0; i + 4 <= bytes.length && out.length < 64; i++)
    if (bytes[i] === 2 && bytes[i + 1] === 2 && bytes[i + 2] < 0x80 && (bytes[i + 2] | bytes[i + 3]) !== 0) out.push(i);
  return out;
}

// --------------------------------------------------------------------------------------------------- EXR

interface ExrAttribute {
  readonly name: string;
  readonly sizeAt: number;
  readonly valueAt: number;
  readonly size: number;
}

/** The header's attributes (name, where its size and value are), and the offset table's start. */
export function exrAttributes(bytes: Uint8Array): { attributes: ExrAttribute[]; headerEnd: number } | null {
  if (bytes.length < 8) return null;
  const v = u32(bytes);
  const attributes: ExrAttribute[] = [];
  let at = 8;
  const cstring = (): string | null => {
    const end = bytes.indexOf(0, at);
    if (end < 0 || end - at > 255) return null;
    const s = latin1.decode(bytes.subarray(at, end));
    at = end + 1;
    return s;
  };
  for (let k = 0; k < 64; k++) {
    if (at >= bytes.length) return null;
    if (bytes[at] === 0) return { attributes, headerEnd: at + 1 };
    const name = cstring();
    const type = cstring();
    if (name === null || type === null || at + 4 > bytes.length) return null;
    const size = v.getInt32(at, true);
    attributes.push({ name, sizeAt: at, valueAt: at + 4, size });
    at += 4 + Math.max(0, size);
  }
  return null;
}

export const EXR_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'exr-attribute',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      const parsed = exrAttributes(bytes);
      if (!parsed || !parsed.attributes.length) return null;
      const v = u32(bytes);
      const a = rng.pick(parsed.attributes);
      if (rng.chance(0.2)) v.setInt32(a.sizeAt, rng.pick([0, -1, 1, 2 ** 31 - 1, a.size + 1, a.size - 1]), true);
      else if (a.name === 'compression') bytes[a.valueAt] = rng.pick([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 255]);
      else if (a.name === 'channels') {
        // a channel's pixel type or sampling (after its name)
        const nameEnd = bytes.indexOf(0, a.valueAt);
        if (nameEnd < 0) return null;
        const field = nameEnd + 1 + rng.pick([0, 8, 12]);
        if (field + 4 <= bytes.length) v.setInt32(field, rng.pick([0, 1, 2, 3, 4, -1, 2, 16, 2 ** 31 - 1]), true);
      } else if (a.size >= 4) {
        const at = a.valueAt + 4 * rng.int(Math.floor(a.size / 4));
        v.setInt32(at, rng.pick([0, 1, -1, 15, 16, 7, 8, 8191, 8192, 65535, 2 ** 30, 2 ** 31 - 1, -(2 ** 31)]), true);
      } else bytes[a.valueAt] = rng.int(256);
      return withMain(set, bytes);
    },
  },
  {
    name: 'exr-offsets',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      const parsed = exrAttributes(bytes);
      if (!parsed || parsed.headerEnd + 8 > bytes.length) return null;
      const v = u32(bytes);
      const first = Number(v.getBigUint64(parsed.headerEnd, true));
      const entries = Math.max(1, Math.min(64, Math.floor((first - parsed.headerEnd) / 8)));
      const entry = parsed.headerEnd + 8 * rng.int(entries);
      if (entry + 8 > bytes.length) return null;
      if (rng.chance(0.6))
        v.setBigUint64(entry, BigInt(rng.pick([0, 1, 8, bytes.length - 1, bytes.length, 2 ** 32, 2 ** 53 - 1])), true);
      else {
        // the chunk the entry points to: its y, or its data size
        const chunk = Number(v.getBigUint64(entry, true));
        const at = chunk + (rng.chance(0.5) ? 0 : 4);
        if (at + 4 > bytes.length) return null;
        v.setInt32(at, rng.pick([0, -1, 1, 7, 2 ** 31 - 1, -(2 ** 31), bytes.length]), true);
      }
      return withMain(set, bytes);
    },
  },
];

// ----------------------------------------------------------------------------------------- JPEG, PNG, WebP

const XMP_VALUES = ['nan', 'inf', '-inf', '-1', '1e40', '0', '', 'abc', '1, 2', '1,2,3', 'True', 'False', '-1e308'];

export const GAINMAP_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'gainmap-xmp',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      const s = latin1.decode(bytes);
      const fields = [...s.matchAll(/hdrgm:(\w+)="([^"]*)"/g)];
      if (!fields.length) return null;
      const f = rng.pick(fields);
      const value = rng.chance(0.15) ? '' : rng.pick(XMP_VALUES);
      const replacement = rng.chance(0.15) ? '' : `hdrgm:${f[1]}="${value}"`;
      // The same length where possible keeps the segment lengths and MPF offsets true.
      const padded = replacement.length <= f[0].length ? replacement.padEnd(f[0].length, ' ') : replacement;
      const out = concatBytes(bytes.subarray(0, f.index!), text(padded), bytes.subarray(f.index! + f[0].length));
      return withMain(set, out);
    },
  },
  {
    name: 'gainmap-mpf',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      const at = latin1.decode(bytes.subarray(0, 65536)).indexOf('MPF\u0000');
      if (at < 0) return null;
      const field = at + 4 + 4 * rng.int(24);
      if (field + 4 > bytes.length) return null;
      u32(bytes).setUint32(
        field,
        rng.pick([0, 1, 8, 0xffff, bytes.length, bytes.length + 1, 2 ** 31, 2 ** 32 - 1]),
        rng.chance(0.8),
      );
      return withMain(set, bytes);
    },
  },
  {
    name: 'gainmap-swap',
    apply: (rng, set, seeds) => {
      // the second image (the gain map) replaced by another seed's: another size, or no hdrgm metadata
      const bytes = mainBytes(set);
      const second = secondJpeg(bytes);
      const other = mainBytes(rng.pick(seeds).set);
      const otherSecond = secondJpeg(other);
      if (second < 0) return null;
      const replacement = rng.chance(0.5) && otherSecond >= 0 ? other.subarray(otherSecond) : other;
      return withMain(set, concatBytes(bytes.subarray(0, second), replacement));
    },
  },
];

function secondJpeg(bytes: Uint8Array): number {
  for (let i = 4; i + 3 < bytes.length; i++)
    if (bytes[i] === 0xff && bytes[i + 1] === 0xd8 && bytes[i + 2] === 0xff) return i;
  return -1;
}

export const LDR_MUTATIONS: readonly StructuralMutation[] = [
  {
    name: 'png-ihdr',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      if (bytes[1] !== 0x50 || bytes.length < 33) return null;
      const v = u32(bytes);
      const field = rng.pick([16, 20, 24, 25, 26, 27, 28]);
      if (field < 24) v.setUint32(field, rng.pick([0, 1, 7, 8, 15, 16, 17, 8192, 8193, 65535, 2 ** 31 - 1, 2 ** 31]));
      else bytes[field] = rng.pick([0, 1, 2, 3, 4, 6, 8, 16, 32, 255]);
      return withMain(set, rng.chance(0.8) ? fixPngCrcs(bytes) : bytes);
    },
  },
  {
    name: 'png-chunks',
    apply: (rng, set) => {
      const bytes = mainBytes(set);
      if (bytes[1] !== 0x50) return null;
      const chunks: Uint8Array[] = [];
      const v = u32(bytes);
      for (let at = 8; at + 12 <= bytes.length; ) {
        const n = v.getUint32(at);
        chunks.push(bytes.subarray(at, Math.min(bytes.length, at + 12 + n)));
        at += 12 + n;
      }
      if (chunks.length < 2) return null;
      const i = rng.int(chunks.length);
      switch (rng.int(3)) {
        case 0:
          chunks.splice(i, 1);
          break;
        case 1:
          chunks.splice(rng.int(chunks.length), 0, chunks[i]);
          break;
        default: {
          const j = rng.int(chunks.length);
          [chunks[i], chunks[j]] = [chunks[j], chunks[i]];
        }
      }
      return withMain(set, concatBytes(bytes.subarray(0, 8), ...chunks));
    },
  },
  {
    name: 'jpeg-sof',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      if (bytes[0] !== 0xff) return null;
      for (let at = 2; at + 9 <= bytes.length; ) {
        if (bytes[at] !== 0xff) return null;
        const marker = bytes[at + 1];
        if (marker >= 0xc0 && marker <= 0xc3) {
          const v = u32(bytes);
          const field = rng.pick([at + 5, at + 7, at + 4, at + 9]);
          if (field === at + 4 || field === at + 9) bytes[field] = rng.pick([0, 1, 3, 4, 8, 12, 16, 255]);
          else v.setUint16(field, rng.pick([0, 1, 8, 9, 16, 8192, 8193, 65535]));
          return withMain(set, bytes);
        }
        at += 2 + ((bytes[at + 2] << 8) | bytes[at + 3]);
      }
      return null;
    },
  },
  {
    name: 'webp-header',
    apply: (rng, set) => {
      const bytes = mainBytes(set).slice();
      if (latin1.decode(bytes.subarray(0, 4)) !== 'RIFF' || bytes.length < 30) return null;
      const v = u32(bytes);
      switch (rng.int(3)) {
        case 0:
          v.setUint32(4, rng.pick([0, 4, bytes.length, 2 ** 31, 2 ** 32 - 1]), true);
          break;
        case 1:
          v.setUint32(16, rng.pick([0, 1, bytes.length, 2 ** 31, 2 ** 32 - 1]), true);
          break;
        default: // VP8L's 14-bit width and height, or VP8's frame size
          for (let k = 21; k < 30; k++) if (rng.chance(0.3)) bytes[k] = rng.pick([0, 0xff, 0x3f, 0x80]);
      }
      return withMain(set, bytes);
    },
  },
];
