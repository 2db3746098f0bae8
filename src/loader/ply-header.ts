import { RelightError } from '../errors.ts';
import { type PlyFormat, type PlyScalarType, SCALAR_SIZE, parseScalarType } from './ply-types.ts';

/** The header may not be longer than this; a file without `end_header` in it is rejected. */
export const MAX_HEADER_BYTES = 64 * 1024;

export interface PlyScalarProperty {
  readonly kind: 'scalar';
  readonly name: string;
  readonly type: PlyScalarType;
}

export interface PlyListProperty {
  readonly kind: 'list';
  readonly name: string;
  readonly countType: PlyScalarType;
  readonly itemType: PlyScalarType;
}

export type PlyProperty = PlyScalarProperty | PlyListProperty;

export interface PlyElement {
  readonly name: string;
  readonly count: number;
  readonly properties: readonly PlyProperty[];
  /** Bytes per record in a binary file, or null when the element has list properties. */
  readonly binaryStride: number | null;
}

export interface PlyHeader {
  readonly format: PlyFormat;
  readonly elements: readonly PlyElement[];
  readonly comments: readonly string[];
  /** Byte length of the header including the newline after `end_header`. */
  readonly byteLength: number;
}

const END_HEADER = 'end_header';

/**
 * Finds the end of the header in the bytes seen so far.
 * Returns the byte offset just past the `end_header` line, or -1 if it has not arrived yet.
 * Throws once MAX_HEADER_BYTES have been seen without it.
 */
export function findHeaderEnd(bytes: Uint8Array, from = 0): number {
  const limit = Math.min(bytes.length, MAX_HEADER_BYTES);
  // Header text is ASCII; scan for "end_header" at a line start followed by \n or \r\n. `from`: a line start
  // before which an earlier scan of the same bytes found nothing (a streaming caller's, so it stays linear).
  outer: for (let i = from; i + END_HEADER.length < limit; i++) {
    if (i > 0 && bytes[i - 1] !== 0x0a) continue;
    for (let k = 0; k < END_HEADER.length; k++) {
      if (bytes[i + k] !== END_HEADER.charCodeAt(k)) continue outer;
    }
    let j = i + END_HEADER.length;
    while (j < limit && (bytes[j] === 0x20 || bytes[j] === 0x09)) j++;
    if (j < limit && bytes[j] === 0x0d) j++;
    if (j < limit && bytes[j] === 0x0a) return j + 1;
    if (j >= limit && bytes.length < MAX_HEADER_BYTES) return -1;
  }
  if (bytes.length >= MAX_HEADER_BYTES) {
    throw new RelightError(
      'ply-missing-end-header',
      `PLY header has no end_header within the first ${MAX_HEADER_BYTES} bytes`,
    );
  }
  return -1;
}

/** Parses the header text (the bytes up to and including the `end_header` line). */
export function parsePlyHeader(headerBytes: Uint8Array): PlyHeader {
  const text = new TextDecoder('latin1').decode(headerBytes);
  const lines = text.split('\n').map((l) => l.replace(/\r$/, ''));
  if (lines[0]?.trim() !== 'ply') {
    throw new RelightError('ply-not-ply', 'not a PLY file: the first line is not "ply"');
  }
  let format: PlyFormat | null = null;
  const comments: string[] = [];
  const elements: { name: string; count: number; properties: PlyProperty[] }[] = [];
  for (let lineNo = 1; lineNo < lines.length; lineNo++) {
    const line = lines[lineNo].trim();
    if (line === '') continue;
    const words = line.split(/\s+/);
    const where = `PLY header line ${lineNo + 1}`;
    switch (words[0]) {
      case 'format': {
        const name = words[1];
        if (name !== 'ascii' && name !== 'binary_little_endian' && name !== 'binary_big_endian') {
          throw new RelightError('ply-unknown-format', `${where}: unknown format "${name ?? ''}"`);
        }
        if (words[2] !== '1.0') {
          throw new RelightError('ply-unknown-format', `${where}: unsupported PLY version "${words[2] ?? ''}"`);
        }
        format = name;
        break;
      }
      case 'comment':
      case 'obj_info':
        comments.push(line.slice(words[0].length).trim());
        break;
      case 'element': {
        const count = words[2] !== undefined && /^\d+$/.test(words[2]) ? Number(words[2]) : NaN;
        if (words.length !== 3 || !Number.isSafeInteger(count)) {
          throw new RelightError('ply-malformed-header', `${where}: expected "element <name> <count>", got "${line}"`);
        }
        elements.push({ name: words[1], count, properties: [] });
        break;
      }
      case 'property': {
        const element = elements[elements.length - 1];
        if (!element) throw new RelightError('ply-malformed-header', `${where}: property before any element`);
        if (words[1] === 'list') {
          const countType = parseScalarType(words[2] ?? '');
          const itemType = parseScalarType(words[3] ?? '');
          if (words.length !== 5 || !countType || !itemType) {
            throw new RelightError('ply-unknown-type', `${where}: bad list property "${line}"`);
          }
          element.properties.push({ kind: 'list', name: words[4], countType, itemType });
        } else {
          const type = parseScalarType(words[1] ?? '');
          if (words.length !== 3 || !type) {
            throw new RelightError('ply-unknown-type', `${where}: unknown property type in "${line}"`);
          }
          element.properties.push({ kind: 'scalar', name: words[2], type });
        }
        break;
      }
      case END_HEADER:
        if (!format) throw new RelightError('ply-unknown-format', 'PLY header has no format line');
        return {
          format,
          comments,
          byteLength: headerBytes.length,
          elements: elements.map((e) => ({ ...e, binaryStride: binaryStride(e.properties) })),
        };
      default:
        throw new RelightError('ply-malformed-header', `${where}: unexpected keyword "${words[0]}"`);
    }
  }
  throw new RelightError('ply-missing-end-header', 'PLY header has no end_header line');
}

function binaryStride(properties: readonly PlyProperty[]): number | null {
  let stride = 0;
  for (const p of properties) {
    if (p.kind === 'list') return null;
    stride += SCALAR_SIZE[p.type];
  }
  return stride;
}
