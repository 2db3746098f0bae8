import { readFileSync } from 'node:fs';
import { expectCode } from '../../helpers/expect-code.ts';
import { deflateSync, zipSync } from 'fflate';
import { describe, expect, it } from 'vitest';
import { crc32, listZipEntries, unzipBounded, type UnzipOptions } from '../../../src/loader/formats/bounded-unzip.ts';

const FIXTURE = new URL('../../fixtures/formats/sh3-2k.sog', import.meta.url);
const MB = 1024 * 1024;
const OPEN: UnzipOptions = { label: 'test', maxEntryBytes: 64 * MB, maxTotalBytes: 256 * MB };

/**
 * A raw deflate stream of `n` zero bytes, written directly as one fixed-Huffman block (RFC 1951 §3.2.6): a literal
 * 0 then <length 258, distance 1> copies, 13 bits per 258 bytes. A 256 MiB bomb is 1.6 MB and takes milliseconds,
 * where compressing the zeros would take seconds.
 */
function zeroBomb(n: number): Uint8Array {
  const out = new Uint8Array(Math.ceil(((n / 258) * 13) / 8) + 300);
  let bitPos = 0;
  const bits = (value: number, count: number): void => {
    for (let i = 0; i < count; i++, bitPos++) if ((value >> i) & 1) out[bitPos >> 3]! |= 1 << (bitPos & 7);
  };
  const code = (value: number, count: number): void => {
    for (let i = count - 1; i >= 0; i--, bitPos++) if ((value >> i) & 1) out[bitPos >> 3]! |= 1 << (bitPos & 7);
  };
  bits(1, 1); // final block
  bits(1, 2); // fixed Huffman
  code(0x30, 8); // literal 0
  let left = n - 1;
  for (; left >= 258; left -= 258) {
    code(0xc5, 8); // length code 285 = 258
    code(0, 5); // distance code 0 = 1
  }
  for (; left > 0; left--) code(0x30, 8);
  code(0, 7); // end of block
  return out.subarray(0, (bitPos + 7) >> 3);
}

interface TestEntry {
  name: string;
  data: Uint8Array;
  /** 0 stored (default), 8 deflate, or any other number to test refusal. */
  method?: number;
  /** Raw deflate bytes to store as they are (method 8), instead of compressing `data`. */
  deflated?: Uint8Array;
  /** Overrides of what the central directory declares. */
  size?: number;
  crc?: number;
  flags?: number;
}

/** A minimal zip writer, so each structural field can be set to a hostile value. */
function buildZip(entries: TestEntry[]): Uint8Array {
  const enc = new TextEncoder();
  const locals: Uint8Array[] = [];
  const centrals: Uint8Array[] = [];
  let offset = 0;
  for (const e of entries) {
    const name = enc.encode(e.name);
    const method = e.method ?? 0;
    const body = e.deflated ?? (method === 8 ? deflateSync(e.data) : e.data);
    const crc = e.crc ?? crc32(e.data);
    const size = e.size ?? e.data.length;
    const local = new Uint8Array(30 + name.length + body.length);
    const lv = new DataView(local.buffer);
    lv.setUint32(0, 0x04034b50, true);
    lv.setUint16(4, 20, true);
    lv.setUint16(6, e.flags ?? 0, true);
    lv.setUint16(8, method, true);
    lv.setUint32(14, crc, true);
    lv.setUint32(18, body.length, true);
    lv.setUint32(22, size, true);
    lv.setUint16(26, name.length, true);
    local.set(name, 30);
    local.set(body, 30 + name.length);
    const central = new Uint8Array(46 + name.length);
    const cv = new DataView(central.buffer);
    cv.setUint32(0, 0x02014b50, true);
    cv.setUint16(4, 20, true);
    cv.setUint16(6, 20, true);
    cv.setUint16(8, e.flags ?? 0, true);
    cv.setUint16(10, method, true);
    cv.setUint32(16, crc, true);
    cv.setUint32(20, body.length, true);
    cv.setUint32(24, size, true);
    cv.setUint16(28, name.length, true);
    cv.setUint32(42, offset, true);
    central.set(name, 46);
    locals.push(local);
    centrals.push(central);
    offset += local.length;
  }
  const cdSize = centrals.reduce((n, c) => n + c.length, 0);
  const end = new Uint8Array(22);
  const ev = new DataView(end.buffer);
  ev.setUint32(0, 0x06054b50, true);
  ev.setUint16(8, entries.length, true);
  ev.setUint16(10, entries.length, true);
  ev.setUint32(12, cdSize, true);
  ev.setUint32(16, offset, true);
  const out = new Uint8Array(offset + cdSize + 22);
  let at = 0;
  for (const part of [...locals, ...centrals, end]) {
    out.set(part, at);
    at += part.length;
  }
  return out;
}

const text = (s: string): Uint8Array => new TextEncoder().encode(s);
/** Byte equality without vitest's element-by-element deep compare (slow on large arrays). */
const same = (a: Uint8Array | undefined, b: Uint8Array): boolean => a !== undefined && Buffer.from(a).equals(b);

describe('unzipBounded: well-formed archives', () => {
  it('reads every entry of the splat-transform .sog fixture (stored entries with data descriptors)', () => {
    const bytes = new Uint8Array(readFileSync(FIXTURE));
    const entries = listZipEntries(bytes, 'SOG');
    expect(entries.map((e) => e.name)).toEqual([
      'means_l.webp',
      'means_u.webp',
      'quats.webp',
      'scales.webp',
      'sh0.webp',
      'shN_centroids.webp',
      'shN_labels.webp',
      'meta.json',
    ]);
    const files = unzipBounded(bytes, OPEN);
    const meta = JSON.parse(new TextDecoder().decode(files.get('meta.json'))) as { version: number; count: number };
    expect(meta).toMatchObject({ version: 2, count: 2048 });
    const loose = new URL('../../fixtures/formats/sh3-2k-sog/', import.meta.url);
    for (const e of entries) expect(same(files.get(e.name), readFileSync(new URL(e.name, loose)))).toBe(true);
  });

  it('inflates deflate entries (fflate zipSync output) and verifies their CRC', () => {
    const a = new Uint8Array(100_000).map((_, i) => (i * 7) & 0xff);
    const zip = zipSync({ 'a.bin': a, 'dir/b.txt': text('hello') }, { level: 6 });
    const files = unzipBounded(zip, OPEN);
    expect(same(files.get('a.bin'), a)).toBe(true);
    expect(new TextDecoder().decode(files.get('dir/b.txt'))).toBe('hello');
  });

  it('extracts only the included entries; an excluded bad entry is not inflated', () => {
    const zip = buildZip([
      { name: 'keep.txt', data: text('kept') },
      { name: 'skip.bin', data: new Uint8Array(10), method: 14 },
    ]);
    const files = unzipBounded(zip, { ...OPEN, include: (n) => n === 'keep.txt' });
    expect([...files.keys()]).toEqual(['keep.txt']);
  });
});

describe('unzipBounded: caps (checked before allocating)', () => {
  it('refuses an entry whose declared size is over the per-entry cap, before inflating it', () => {
    // 256 MiB of zeros in 1.6 MB of deflate, honest about its size.
    const deflated = zeroBomb(256 * MB);
    const bomb = buildZip([{ name: 'zeros.bin', data: new Uint8Array(0), method: 8, deflated, size: 256 * MB }]);
    const err = expectCode(() => unzipBounded(bomb, { ...OPEN, maxEntryBytes: MB }), 'archive-too-large');
    expect(err.message).toContain('zeros.bin');
  });

  it('refuses a central directory declaring 4 GiB − 1 for a tiny entry', () => {
    const zip = buildZip([{ name: 'meta.json', data: text('{}'), size: 0xfffffffe }]);
    expectCode(() => unzipBounded(zip, OPEN), 'archive-too-large');
  });

  it('refuses entries whose declared sizes together pass the total cap', () => {
    const zip = buildZip([
      { name: 'a', data: new Uint8Array(600) },
      { name: 'b', data: new Uint8Array(600) },
    ]);
    expectCode(() => unzipBounded(zip, { label: 't', maxEntryBytes: 1000, maxTotalBytes: 1000 }), 'archive-too-large');
    expect(unzipBounded(zip, { label: 't', maxEntryBytes: 1000, maxTotalBytes: 1200 }).size).toBe(2);
  });

  it('stops a deflate stream that expands past the size it declares (a lying bomb) after a few steps', () => {
    // Declares 1 KiB, inflates to 256 MiB: the inflater must stop at the first step past 1 KiB.
    const deflated = zeroBomb(256 * MB);
    const zip = buildZip([{ name: 'liar.bin', data: new Uint8Array(0), method: 8, deflated, size: 1024 }]);
    const err = expectCode(() => unzipBounded(zip, OPEN), 'archive-corrupt');
    expect(err.message).toContain('inflates past');
  });

  it('refuses a deflate stream shorter than it declares', () => {
    const zip = buildZip([{ name: 'short.bin', data: new Uint8Array(1000), method: 8, size: 2000 }]);
    expectCode(() => unzipBounded(zip, OPEN), 'archive-corrupt');
  });
});

describe('unzipBounded: damaged and hostile archives', () => {
  const good = buildZip([
    { name: 'meta.json', data: text('{"version":2}') },
    { name: 'img.webp', data: new Uint8Array(300).fill(7), method: 8 },
  ]);

  it('reads the good archive these cases are cut from', () => {
    expect(unzipBounded(good, OPEN).get('img.webp')).toEqual(new Uint8Array(300).fill(7));
  });

  it('refuses zero bytes, garbage and a lone end record with no directory behind it', () => {
    expectCode(() => unzipBounded(new Uint8Array(0), OPEN), 'archive-corrupt');
    expectCode(() => unzipBounded(text('not a zip archive at all, just some text'), OPEN), 'archive-corrupt');
    const end = new Uint8Array(22);
    new DataView(end.buffer).setUint32(0, 0x06054b50, true);
    new DataView(end.buffer).setUint16(10, 3, true);
    expectCode(() => unzipBounded(end, OPEN), 'archive-corrupt');
  });

  it('refuses the archive truncated at every byte (the end record then is gone or points past the data)', () => {
    for (let cut = 0; cut < good.length; cut++) {
      expectCode(() => unzipBounded(good.subarray(0, cut), OPEN), 'archive-corrupt');
    }
  });

  it('refuses the real .sog truncated at each structural boundary', () => {
    const bytes = new Uint8Array(readFileSync(FIXTURE));
    const entries = listZipEntries(bytes, 'SOG');
    const cuts = new Set<number>([1, 4, 30, bytes.length - 22, bytes.length - 1]);
    for (const e of entries) {
      cuts.add(e.headerOffset);
      cuts.add(e.headerOffset + 30);
      cuts.add(e.headerOffset + 30 + e.name.length + Math.floor(e.compressedSize / 2));
    }
    for (const cut of cuts) expectCode(() => unzipBounded(bytes.subarray(0, cut), OPEN), 'archive-corrupt');
  });

  it('refuses a central directory whose records point at data that is not there', () => {
    const bytes = good.slice();
    const view = new DataView(bytes.buffer);
    const cd = view.getUint32(bytes.length - 22 + 16, true);
    view.setUint32(cd + 42, 5, true); // first entry's local header offset now lands mid-header
    expectCode(() => unzipBounded(bytes, OPEN), 'archive-corrupt');
  });

  it('refuses a flipped payload byte through the CRC-32', () => {
    const zip = buildZip([{ name: 'a.bin', data: new Uint8Array(64).fill(1) }]);
    zip[30 + 5 + 10] ^= 0xff;
    expectCode(() => unzipBounded(zip, OPEN), 'archive-corrupt');
    expectCode(() => unzipBounded(buildZip([{ name: 'a', data: text('abc'), crc: 1234 }]), OPEN), 'archive-corrupt');
  });

  it('refuses encrypted entries and compression methods other than stored and deflate', () => {
    const encrypted = buildZip([{ name: 'a', data: text('x'), flags: 1 }]);
    const enc = expectCode(() => unzipBounded(encrypted, OPEN), 'archive-corrupt');
    expect(enc.message).toContain('encrypted');
    const lzmaZip = buildZip([{ name: 'a', data: text('x'), method: 14 }]);
    const lzma = expectCode(() => unzipBounded(lzmaZip, OPEN), 'archive-corrupt');
    expect(lzma.message).toContain('method 14');
  });

  it('refuses path tricks and duplicate names', () => {
    for (const name of ['../meta.json', 'a/../../b', '/etc/passwd', 'C:/x', 'a\\b', './meta.json', 'a\0b']) {
      expectCode(() => unzipBounded(buildZip([{ name, data: text('x') }]), OPEN), 'archive-corrupt');
    }
    const dup = buildZip([
      { name: 'a', data: text('1') },
      { name: 'a', data: text('2') },
    ]);
    expectCode(() => unzipBounded(dup, OPEN), 'archive-corrupt');
  });

  it('refuses a stored entry whose sizes disagree, and an entry count the directory cannot hold', () => {
    expectCode(() => unzipBounded(buildZip([{ name: 'a', data: text('abcd'), size: 3 }]), OPEN), 'archive-corrupt');
    const bytes = good.slice();
    new DataView(bytes.buffer).setUint16(bytes.length - 22 + 10, 60000, true);
    expectCode(() => unzipBounded(bytes, OPEN), 'archive-corrupt');
  });
});

describe('zeroBomb, the deflate writer of these tests', () => {
  it('inflates to exactly n zero bytes', () => {
    const n = 100_000;
    const crc = crc32(new Uint8Array(n));
    const zip = buildZip([{ name: 'z', data: new Uint8Array(0), method: 8, deflated: zeroBomb(n), size: n, crc }]);
    expect(same(unzipBounded(zip, OPEN).get('z'), new Uint8Array(n))).toBe(true);
  });
});

describe('crc32', () => {
  it('matches the standard check value', () => {
    expect(crc32(text('123456789'))).toBe(0xcbf43926);
    expect(crc32(new Uint8Array(0))).toBe(0);
  });
});
