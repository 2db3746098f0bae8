import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { gzipSync as nodeGzip } from 'node:zlib';
import { gzipSync } from 'fflate';
import { decompress as fzstdDecompress } from 'fzstd';
import { describe, expect, it } from 'vitest';
import {
  gunzipBounded,
  gunzipPrefix,
  gzipDeclaredSize,
  zstdDecompressBounded,
  zstdMaxDecompressedSize,
} from '../../../src/loader/formats/bounded-inflate.ts';
import { expectCode } from '../../helpers/expect-code.ts';
import { gzipBomb, zstdRawFrame, zstdRleBomb } from '../../helpers/spz-writer.ts';

const fixtures = resolve(__dirname, '../../fixtures/formats');
const MIB = 1024 * 1024;

/** Deterministic bytes that compress somewhat (text-like runs with noise). */
function sample(n: number, seed = 1): Uint8Array {
  const out = new Uint8Array(n);
  let s = seed;
  for (let i = 0; i < n; i++) {
    s = (Math.imul(s, 1103515245) + 12345) >>> 0;
    out[i] = (s >>> 24) % 7 === 0 ? s >>> 16 : 97 + ((i >> 3) % 26);
  }
  return out;
}

const concat = (...parts: Uint8Array[]): Uint8Array => {
  const out = new Uint8Array(parts.reduce((a, p) => a + p.length, 0));
  parts.reduce((at, p) => (out.set(p, at), at + p.length), 0);
  return out;
};

/** Byte-for-byte equality (vitest's deep equality walks large arrays element by element, slowly). */
function expectBytes(got: Uint8Array, want: Uint8Array): void {
  let first = -1;
  for (let i = 0; i < Math.max(got.length, want.length) && first < 0; i++) if (got[i] !== want[i]) first = i;
  expect({ length: got.length, firstDifference: first }).toEqual({ length: want.length, firstDifference: -1 });
}

/**
 * Runs `fn`, expecting the bomb refused with `code`. How fast it is refused is not a test's to assert (no timing in
 * tests): the fuzzer's report gives every reader's slowest input (docs/RELIABILITY.md).
 */
function expectRefused(fn: () => unknown, code: string): void {
  expectCode(fn, code);
}

/** The zstd streams of an SPZ v4 fixture, with the sizes its table of contents declares. */
function fixtureStreams(name: string): { bytes: Uint8Array; size: number }[] {
  const file = new Uint8Array(readFileSync(resolve(fixtures, name)));
  const view = new DataView(file.buffer, file.byteOffset);
  const n = file[15];
  const toc = view.getUint32(16, true);
  let at = toc + 16 * n;
  return Array.from({ length: n }, (_, i) => {
    const compressed = Number(view.getBigUint64(toc + 16 * i, true));
    const size = Number(view.getBigUint64(toc + 16 * i + 8, true));
    const bytes = file.subarray(at, at + compressed);
    at += compressed;
    return { bytes, size };
  });
}

describe('gunzipBounded', () => {
  const content = sample(50_000);

  it('inflates gzip from fflate and from zlib, with optional header fields, to the original bytes', () => {
    expectBytes(gunzipBounded(gzipSync(content), content.length), content);
    expectBytes(gunzipBounded(new Uint8Array(nodeGzip(content)), content.length), content);
    expectBytes(gunzipBounded(gzipSync(content, { filename: 'scene.spz', mtime: 0 }), content.length), content);
    // FEXTRA, FNAME, FCOMMENT and FHCRC all present (RFC 1952 §2.3).
    const plain = gzipSync(content);
    const header = Uint8Array.of(0x1f, 0x8b, 8, 0x1e, 0, 0, 0, 0, 0, 3, 4, 0, 1, 2, 3, 4, 0x41, 0, 0x42, 0x43, 0, 9, 9);
    const full = new Uint8Array(header.length + plain.length - 10);
    full.set(header);
    full.set(plain.subarray(10), header.length);
    expectBytes(gunzipBounded(full, content.length), content);
    expectBytes(gunzipBounded(gzipSync(new Uint8Array(0)), 0), new Uint8Array(0));
  });

  it('allows exactly the cap and refuses one byte more', () => {
    const gz = gzipSync(content);
    expect(gunzipBounded(gz, content.length).length).toBe(content.length);
    expectCode(() => gunzipBounded(gz, content.length - 1), 'archive-too-large');
  });

  it('reports a stream cut at any length as corrupt', () => {
    const gz = gzipSync(sample(3000, 7));
    for (let length = 0; length < gz.length; length++) {
      expectCode(() => gunzipBounded(gz.subarray(0, length), 3000), 'archive-corrupt');
    }
  });

  it('checks the trailer: a wrong ISIZE or CRC-32, trailing bytes or a second member are corrupt', () => {
    const gz = gzipSync(content);
    const altered = (at: number): Uint8Array => {
      const copy = gz.slice();
      copy[at] ^= 1;
      return copy;
    };
    expectCode(() => gunzipBounded(altered(gz.length - 4), 2 * content.length), 'archive-corrupt');
    expectCode(() => gunzipBounded(altered(gz.length - 8), 2 * content.length), 'archive-corrupt');
    expectCode(() => gunzipBounded(concat(gz, new Uint8Array(4)), 2 * content.length), 'archive-corrupt');
    // A second member: only the first is inflated (as zlib's gzip mode does), so the file's last 8 bytes, the
    // second member's trailer, do not describe it.
    const other = gzipSync(sample(1000, 2));
    expectCode(() => gunzipBounded(concat(gz, other), 2 * content.length), 'archive-corrupt');
  });

  it('reports 64 MB of padding between the deflate data and the trailer as corrupt, without crawling it', () => {
    const gz = gzipSync(content);
    const padded = concat(gz.subarray(0, gz.length - 8), new Uint8Array(64 * MIB), gz.subarray(gz.length - 8));
    expectRefused(() => gunzipBounded(padded, 2 * content.length), 'archive-corrupt');
  });

  it('refuses what is not gzip or uses features a decoder cannot honour', () => {
    const gz = gzipSync(content);
    expectCode(() => gunzipBounded(new Uint8Array(0), 10), 'archive-corrupt');
    expectCode(() => gunzipBounded(sample(100), 10), 'archive-corrupt');
    const method = gz.slice();
    method[2] = 7;
    expectCode(() => gunzipBounded(method, content.length), 'archive-corrupt');
    const reserved = gz.slice();
    reserved[3] = 0x20;
    expectCode(() => gunzipBounded(reserved, content.length), 'archive-corrupt');
    const garbage = gz.slice();
    garbage.fill(0xff, 10, 40);
    expectCode(() => gunzipBounded(garbage, content.length), 'archive-corrupt');
  });

  it('stops a 1 GB bomb at the cap, whether its trailer tells the truth or not', () => {
    // Inflating 1 GB whole takes seconds and a gigabyte; stopping at 4 MB takes a fraction of that.
    const truthful = gzipBomb(new Uint8Array(0), 1024 * MIB);
    expect(gzipDeclaredSize(truthful)).toBe(1024 * MIB);
    expectRefused(() => gunzipBounded(truthful, 4 * MIB), 'archive-too-large');
    // A trailer under the cap that the stream outgrows is a lie found one byte past it: corrupt, not too large.
    expectRefused(() => gunzipBounded(gzipBomb(new Uint8Array(0), 1024 * MIB, 1000), 4 * MIB), 'archive-corrupt');
  });

  it('refuses a cap that is not a non-negative integer', () => {
    expectCode(() => gunzipBounded(gzipSync(content), -1), 'bad-option');
    expectCode(() => gunzipBounded(gzipSync(content), 1.5), 'bad-option');
  });
});

describe('gunzipPrefix', () => {
  it('inflates only as much as the prefix needs, even of a bomb', () => {
    const head = new TextEncoder().encode('NGSP header bytes');
    // A 1 GiB bomb: inflating it whole would take the heap with it; the prefix is read from its first block.
    expectBytes(gunzipPrefix(gzipBomb(head, 1024 * MIB), 16), head.subarray(0, 16));
  });

  it('returns fewer bytes for a shorter stream, and corrupt for a broken header', () => {
    expectBytes(gunzipPrefix(gzipSync(Uint8Array.of(1, 2, 3)), 16), Uint8Array.of(1, 2, 3));
    // Only the start of a stream, as a format sniffer has it; as the whole stream, that start is truncated.
    const gz = gzipSync(sample(100_000, 9));
    expectBytes(gunzipPrefix(gz.subarray(0, 1024), 16), sample(100_000, 9).subarray(0, 16));
    expectCode(() => gunzipPrefix(gz.subarray(0, 100), 16, 'gzip stream', true), 'archive-corrupt');
    expectCode(() => gunzipPrefix(Uint8Array.of(0x1f, 0x8b, 8, 0), 16), 'archive-corrupt');
  });
});

describe('zstdDecompressBounded', () => {
  it("decompresses the SPZ fixtures' zstd streams (written by libzstd) exactly as fzstd does", () => {
    for (const name of ['guitar-3k.spz', 'sh3-2k.spz']) {
      for (const { bytes, size } of fixtureStreams(name)) {
        const out = zstdDecompressBounded(bytes, size);
        expect(out.length).toBe(size);
        expectBytes(out, fzstdDecompress(bytes));
        expect(zstdMaxDecompressedSize(bytes)).toBeGreaterThanOrEqual(size);
        expectCode(() => zstdDecompressBounded(bytes, size - 1), 'archive-too-large');
      }
    }
  });

  it('reads raw-block frames with and without a declared size, several frames, and skips skippable frames', () => {
    const a = sample(300_000, 3);
    const b = sample(1000, 4);
    expectBytes(zstdDecompressBounded(zstdRawFrame(a), a.length), a);
    expectBytes(zstdDecompressBounded(zstdRawFrame(a, false), a.length), a);
    const skippable = Uint8Array.of(0x50, 0x2a, 0x4d, 0x18, 3, 0, 0, 0, 1, 2, 3);
    const joined = concat(zstdRawFrame(a), skippable, zstdRawFrame(b, false));
    expectBytes(zstdDecompressBounded(joined, a.length + b.length), concat(a, b));
    expect(zstdMaxDecompressedSize(joined)).toBe(a.length + b.length);
    expectBytes(zstdDecompressBounded(zstdRawFrame(new Uint8Array(0)), 0), new Uint8Array(0));
  });

  it('reports a stream cut at any length as corrupt', () => {
    const frames = [zstdRawFrame(sample(2000, 5)), fixtureStreams('guitar-3k.spz')[1].bytes];
    for (const frame of frames) {
      for (let length = 0; length < frame.length; length += frame.length > 5000 ? 37 : 1) {
        expectCode(() => zstdDecompressBounded(frame.subarray(0, length), 1 << 20), 'archive-corrupt');
      }
    }
  });

  it('reports a frame whose declared size differs from its content as corrupt', () => {
    const data = sample(5000, 6);
    expectCode(() => zstdDecompressBounded(zstdRawFrame(data, data.length + 1), 10_000), 'archive-corrupt');
    expectCode(() => zstdDecompressBounded(zstdRawFrame(data, data.length - 1), 10_000), 'archive-corrupt');
  });

  it('refuses reserved bits, reserved block types, oversized blocks and dictionaries', () => {
    const frame = zstdRawFrame(sample(100, 8));
    const edit = (at: number, value: number): Uint8Array => {
      const copy = frame.slice();
      copy[at] = value;
      return copy;
    };
    expectCode(() => zstdDecompressBounded(edit(4, frame[4] | 0x08), 1000), 'archive-corrupt');
    expectCode(() => zstdDecompressBounded(edit(9, frame[9] | 0x06), 1000), 'archive-corrupt'); // block type 3
    expectCode(() => zstdDecompressBounded(edit(11, 0xff), 1000), 'archive-corrupt'); // block size ≥ 2 MB
    const dictionary = Uint8Array.of(0x28, 0xb5, 0x2f, 0xfd, 0x21, 7, 0, 1, 0, 0); // Dictionary_ID 7
    expectCode(() => zstdDecompressBounded(dictionary, 1000), 'archive-corrupt');
    expectCode(() => zstdDecompressBounded(new Uint8Array(0), 1000), 'archive-corrupt');
    expectCode(() => zstdDecompressBounded(sample(64), 1000), 'archive-corrupt');
  });

  it('stops 1 GB bombs at the cap: undeclared, declared, or asking for a 2 GB window', () => {
    const blocks = 8192; // 128 kB RLE blocks, 4 bytes each
    expect(zstdMaxDecompressedSize(zstdRleBomb(blocks))).toBe(blocks * 128 * 1024);
    expectRefused(() => zstdDecompressBounded(zstdRleBomb(blocks), 16 * MIB), 'archive-too-large');
    expectRefused(() => zstdDecompressBounded(zstdRleBomb(blocks, blocks * 128 * 1024), 16 * MIB), 'archive-too-large');
    expectRefused(() => zstdDecompressBounded(zstdRleBomb(1, false, 31), 16 * MIB), 'archive-too-large');
    // Within the cap the same RLE frame decodes.
    expectBytes(zstdDecompressBounded(zstdRleBomb(4), 4 * 128 * 1024), new Uint8Array(4 * 128 * 1024).fill(0x2a));
  });
});
