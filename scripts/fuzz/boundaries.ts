import { glbBoundaries, jpegBoundaries, plyBoundaries, pngBoundaries, zipBoundaries } from './containers.ts';
import { exrAttributes, rgbeScanlineStarts } from './mutate-structure.ts';

const latin1 = new TextDecoder('latin1');

/** The structural edges of a file, found from what its first bytes say it is (see mutate-bytes.ts's use). */
export function boundariesOf(bytes: Uint8Array): number[] {
  const magic = latin1.decode(bytes.subarray(0, 4));
  const n = bytes.length;
  if (magic.startsWith('ply')) return plyBoundaries(bytes);
  if (magic === 'glTF') return glbBoundaries(bytes);
  if (magic === 'PK\u0003\u0004' || magic === 'PK\u0005\u0006') return zipBoundaries(bytes);
  if (magic === '\u0089PNG') return pngBoundaries(bytes);
  if (bytes[0] === 0xff && bytes[1] === 0xd8) return jpegBoundaries(bytes);
  if (magic === 'RIFF') return [4, 8, 12, 16, 20, 21, 25, 30].filter((o) => o <= n);
  if (bytes[0] === 0x1f && bytes[1] === 0x8b) return [2, 3, 4, 8, 9, 10, n - 8, n - 4].filter((o) => o >= 0 && o <= n);
  if (magic === 'NGSP') return spz4Boundaries(bytes);
  if (magic.startsWith('#?')) {
    const blank = latin1.decode(bytes.subarray(0, 4096)).indexOf('\n\n');
    return [blank, blank + 2, ...rgbeScanlineStarts(bytes)].filter((o) => o >= 0);
  }
  if (bytes[0] === 0x76 && bytes[1] === 0x2f) {
    const parsed = exrAttributes(bytes);
    return parsed ? [8, ...parsed.attributes.flatMap((a) => [a.sizeAt, a.valueAt]), parsed.headerEnd] : [8];
  }
  // .splat: 32-byte rows.
  if (n % 32 === 0) return Array.from({ length: Math.min(n / 32, 64) }, (_, r) => 32 * r);
  return [];
}

/** SPZ 4: the 32-byte header's fields, the TOC's entries and each zstd frame's start. */
function spz4Boundaries(bytes: Uint8Array): number[] {
  const out = [4, 8, 12, 13, 14, 15, 16, 20, 32];
  if (bytes.length < 32) return out.filter((o) => o <= bytes.length);
  const v = new DataView(bytes.buffer, bytes.byteOffset, bytes.length);
  const toc = v.getUint32(16, true);
  const streams = bytes[15];
  if (toc + 16 * streams > bytes.length) return out;
  let at = toc + 16 * streams;
  for (let i = 0; i < streams; i++) {
    out.push(toc + 16 * i, toc + 16 * i + 8, at, at + 4, at + 5);
    at += Number(v.getBigUint64(toc + 16 * i, true));
  }
  return out.filter((o) => o <= bytes.length);
}
