import { RelightError } from '../../errors.ts';
import { SPLAT_FORMAT_NAMES, type SplatFormat } from './splat-format.ts';

/**
 * What a file's first bytes say it is. Files are recognised by content, never by name: a CDN may serve any name,
 * a dropped File may have none, and a renamed file must still load or fail for the right reason.
 */
export type Container =
  | { readonly container: 'ply' }
  | { readonly container: 'gzip' }
  | { readonly container: 'zip' }
  | { readonly container: 'zstd' }
  | { readonly container: 'glb' }
  | { readonly container: 'spz-raw' }
  | { readonly container: 'json' }
  | { readonly container: 'other' };

/** Bytes the sniffer wants before deciding (the glb and SPZ headers; JSON may start after a BOM and spaces). */
export const SNIFF_BYTES = 64;

const startsWith = (b: Uint8Array, magic: readonly number[]): boolean =>
  b.length >= magic.length && magic.every((m, i) => b[i] === m);

export function sniffContainer(prefix: Uint8Array): Container {
  if (startsWith(prefix, [0x70, 0x6c, 0x79]) && (prefix[3] === 0x0a || prefix[3] === 0x0d)) return { container: 'ply' };
  if (startsWith(prefix, [0x1f, 0x8b])) return { container: 'gzip' };
  if (startsWith(prefix, [0x50, 0x4b, 0x03, 0x04]) || startsWith(prefix, [0x50, 0x4b, 0x05, 0x06]))
    return { container: 'zip' };
  if (startsWith(prefix, [0x28, 0xb5, 0x2f, 0xfd])) return { container: 'zstd' };
  if (startsWith(prefix, [0x67, 0x6c, 0x54, 0x46])) return { container: 'glb' }; // "glTF"
  if (startsWith(prefix, [0x4e, 0x47, 0x53, 0x50])) return { container: 'spz-raw' }; // "NGSP" (SPZ 4: header outside zstd)
  let i = startsWith(prefix, [0xef, 0xbb, 0xbf]) ? 3 : 0;
  while (i < prefix.length && (prefix[i] === 0x20 || prefix[i] === 0x09 || prefix[i] === 0x0a || prefix[i] === 0x0d))
    i++;
  if (prefix[i] === 0x7b) return { container: 'json' }; // "{"
  return { container: 'other' };
}

/**
 * Which JSON document this is: an unzipped SOG's meta.json (`means` with `quats` or `scales`; it has an `asset`
 * too) or a glTF asset (`asset`, with meshes or extensions naming splats).
 */
export function jsonFormat(document: unknown): SplatFormat | null {
  if (typeof document !== 'object' || document === null) return null;
  const d = document as Record<string, unknown>;
  if ('means' in d && ('quats' in d || 'scales' in d)) return 'sog';
  if (typeof d.asset === 'object' && d.asset !== null) return 'gltf';
  return null;
}

/** "starts with the text "…"" or "starts with the bytes 00 01 …", for a message about an unrecognised file. */
export function describeBytes(prefix: Uint8Array): string {
  const head = prefix.subarray(0, 24);
  const printable =
    head.length > 0 && head.every((b) => (b >= 0x20 && b < 0x7f) || b === 0x0a || b === 0x0d || b === 0x09);
  if (head.length === 0) return 'is empty';
  if (printable) return `starts with the text "${new TextDecoder('latin1').decode(head).replace(/\s+/g, ' ').trim()}"`;
  return `starts with the bytes ${Array.from(head.subarray(0, 8), (b) => b.toString(16).padStart(2, '0')).join(' ')}`;
}

/** The typed error for bytes that match no reader: what they look like, and what we read. */
export function unknownFormatError(prefix: Uint8Array, what?: string): RelightError {
  const supported = Object.values(SPLAT_FORMAT_NAMES).join(', ');
  return new RelightError(
    'format-unknown',
    `not a splat file we read: the file ${describeBytes(prefix)}${what ? ` (${what})` : ''}; supported: ${supported}`,
  );
}
