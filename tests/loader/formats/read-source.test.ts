import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { resolve } from 'node:path';
import { chunksOf } from '../../../src/util/byte-source.ts';
import { parsePly } from '../../../src/loader/ply-parser.ts';
import { SplatCloudBuilder, type SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { describeBytes, sniffContainer } from '../../../src/loader/formats/detect.ts';
import { readSplatSource } from '../../../src/loader/formats/read-source.ts';
import type { ByteSource } from '../../../src/util/byte-source.ts';
import { readAntimatterSplat } from '../../../src/loader/formats/antimatter-splat.ts';
import type { SplatFormat } from '../../../src/loader/formats/splat-format.ts';
import { expectCodeAsync } from '../../helpers/expect-code.ts';

/**
 * The one entry point for every splat file (src/loader/formats/read-source.ts): the container is recognised from
 * its bytes whatever the file is called, PLY still streams, and bytes of no supported format get a typed error
 * that says what they look like.
 */

const FIXTURES = resolve(import.meta.dirname, '../../fixtures/formats');
const fixture = (name: string): Uint8Array => new Uint8Array(readFileSync(resolve(FIXTURES, name)));
const sink = (map: ConstructorParameters<typeof SplatCloudBuilder>[0], n: number | null) =>
  new SplatCloudBuilder(map, n);

function source(bytes: Uint8Array, chunk = 4096, knownSize = true): ByteSource {
  return { totalBytes: knownSize ? bytes.length : null, chunks: chunksOf(bytes, chunk) };
}

const read = (bytes: Uint8Array, options: Parameters<typeof readSplatSource>[2] = {}) =>
  readSplatSource<SplatCloud>(source(bytes), sink, options);

describe('sniffContainer', () => {
  it("names each fixture's container from its first bytes", () => {
    const cases: [string, string][] = [
      ['guitar-3k.ply', 'ply'],
      ['guitar-3k.compressed.ply', 'ply'],
      ['guitar-3k.spz', 'spz-raw'],
      ['guitar-3k.v3.spz', 'gzip'],
      ['guitar-3k.sog', 'zip'],
      ['guitar-3k.glb', 'glb'],
      ['guitar-3k-sog/meta.json', 'json'],
    ];
    for (const [name, container] of cases)
      expect(sniffContainer(fixture(name).subarray(0, 64)).container, name).toBe(container);
    expect(sniffContainer(Uint8Array.of(0x28, 0xb5, 0x2f, 0xfd, 0)).container).toBe('zstd');
    expect(sniffContainer(new TextEncoder().encode('\ufeff  \n{"asset":{}}')).container).toBe('json');
    expect(sniffContainer(new TextEncoder().encode('plyx')).container).toBe('other');
  });

  it('describes unknown bytes as text or as hex', () => {
    expect(describeBytes(new TextEncoder().encode('#?RADIANCE\nFORMAT=32-bit'))).toBe(
      'starts with the text "#?RADIANCE FORMAT=32-bit"',
    );
    expect(describeBytes(Uint8Array.of(0, 1, 2, 0xff))).toBe('starts with the bytes 00 01 02 ff');
    expect(describeBytes(new Uint8Array(0))).toBe('is empty');
  });
});

describe('readSplatSource', () => {
  it('streams a plain PLY into the sink as parsePly reads it, whatever the chunking and with or without a size', async () => {
    const bytes = fixture('sh3-2k.ply');
    const want = parsePly(bytes).cloud;
    for (const [chunk, known] of [
      [7, true],
      [4096, false],
      [1 << 20, true],
    ] as const) {
      const got = await readSplatSource<SplatCloud>(source(bytes, chunk, known), sink);
      expect(got.format).toBe('ply');
      expect(got.upAxis).toBeNull();
      expect(got.declaredCount).toBe(2048);
      expect(got.sourceBytes).toBe(bytes.length);
      expect(got.cloud.positions).toEqual(want.positions);
      expect(got.cloud.shRest).toEqual(want.shRest);
    }
  });

  it('streams a .splat row by row, whatever the chunking and with or without a size, as the whole-file reader reads it', async () => {
    const bytes = fixture('guitar-3k.splat');
    const want = (await readAntimatterSplat(bytes, sink, {})).cloud;
    for (const [chunk, known] of [
      [7, true],
      [33, false],
      [4096, false],
      [1 << 20, true],
    ] as const) {
      const chunked: number[] = [];
      const got = await readSplatSource<SplatCloud>(source(bytes, chunk, known), sink, {
        onRowsChunk: (p) => chunked.push(p.splats),
      });
      expect(got.format).toBe('splat');
      expect(got.declaredCount).toBe(bytes.length / 32);
      expect(got.sourceBytes).toBe(bytes.length);
      expect(got.cloud.positions).toEqual(want.positions);
      expect(got.cloud.rotations).toEqual(want.rotations);
      expect(got.cloud.colors).toEqual(want.colors);
      // Rows reach the sink while the file is still arriving (one report per chunk, whole rows only).
      if (chunk < bytes.length) {
        expect(chunked.length).toBeGreaterThan(1);
        expect(chunked[0]).toBeLessThan(bytes.length / 32);
        expect(chunked.every((n, i) => i === 0 || n >= chunked[i - 1])).toBe(true);
      }
    }
  });

  it('refuses a streamed .splat that ends mid-row, short of its size, past its size or past maxSplats', async () => {
    const bytes = fixture('guitar-3k.splat');
    const cut = bytes.subarray(0, bytes.length - 5);
    const partial = await expectCodeAsync(() => readSplatSource(source(cut, 1000, false), sink), 'format-truncated');
    expect(partial.message).toContain(`${cut.length} bytes`);
    const short: ByteSource = {
      totalBytes: bytes.length,
      chunks: chunksOf(bytes.subarray(0, bytes.length - 64), 1000),
    };
    await expectCodeAsync(() => readSplatSource(short, sink), 'format-truncated');
    const long: ByteSource = { totalBytes: bytes.length - 64, chunks: chunksOf(bytes, 1000) };
    await expectCodeAsync(() => readSplatSource(long, sink), 'format-malformed');
    let made = 0;
    const counting = (m: ConstructorParameters<typeof SplatCloudBuilder>[0], n: number | null) => {
      made++;
      return new SplatCloudBuilder(m, n);
    };
    // A known size is checked before the sink is made; an unknown one stops at the first chunk past the limit.
    await expectCodeAsync(
      () => readSplatSource(source(bytes, 1000, true), counting, { maxSplats: 100 }),
      'format-too-many-splats',
    );
    expect(made).toBe(0);
    const e = await expectCodeAsync(
      () => readSplatSource(source(bytes, 1024, false), sink, { maxSplats: 100 }),
      'format-too-many-splats',
    );
    expect(e.message).toContain('the limit is 100');
  });

  it('reports progress in bytes and splats, ending with the whole file', async () => {
    const bytes = fixture('guitar-3k.ply');
    const progress: { loadedBytes: number; splats: number }[] = [];
    await read(bytes, { onProgress: (p) => progress.push(p) });
    expect(progress.at(-1)).toMatchObject({ loadedBytes: bytes.length, splats: 3029 });
    for (let i = 1; i < progress.length; i++)
      expect(progress[i].loadedBytes).toBeGreaterThanOrEqual(progress[i - 1].loadedBytes);
  });

  it('loads every format splat-transform wrote from the same scene, recognised by content under a wrong name', async () => {
    const cases: [string, SplatFormat, number, 'y' | null][] = [
      ['guitar-3k.compressed.ply', 'compressed-ply', 3029, null],
      ['guitar-3k.spz', 'spz', 3029, null],
      ['guitar-3k.v3.spz', 'spz', 3029, null],
      ['guitar-3k.sog', 'sog', 3029, null],
      ['guitar-3k.glb', 'gltf', 3029, 'y'],
      ['sh3-2k.compressed.ply', 'compressed-ply', 2048, null],
      ['sh3-2k.spz', 'spz', 2048, null],
      ['sh3-2k.sog', 'sog', 2048, null],
      ['sh3-2k.glb', 'gltf', 2048, 'y'],
    ];
    for (const [name, format, count, up] of cases) {
      const got = await read(fixture(name));
      expect(got.format, name).toBe(format);
      expect(got.cloud.count, name).toBe(count);
      expect(got.declaredCount, name).toBe(count);
      expect(got.upAxis, name).toBe(up);
      expect(got.cloud.shDegree, name).toBe(name.startsWith('sh3') ? 3 : 0);
    }
  });

  it('reads an unzipped SOG through the resolver, and says what is missing without one', async () => {
    const meta = fixture('sh3-2k-sog/meta.json');
    const resolveSibling = async (uri: string) => new Uint8Array(await readFile(resolve(FIXTURES, 'sh3-2k-sog', uri)));
    const got = await read(meta, { resolve: resolveSibling });
    expect(got.format).toBe('sog');
    expect(got.cloud.count).toBe(2048);
    await expectCodeAsync(() => read(meta), 'format-missing-resource');
  });

  it('refuses bytes of no supported format with what they look like and what is supported', async () => {
    const hdr = new TextEncoder().encode('#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\n');
    const e = await expectCodeAsync(() => read(hdr), 'format-unknown');
    expect(e.message).toContain('"#?RADIANCE FORMAT=32-bit');
    for (const name of ['PLY', 'compressed PLY', 'SPZ', '.splat', 'SOG', 'glTF']) expect(e.message).toContain(name);
    await expectCodeAsync(() => read(new Uint8Array(0)), 'format-unknown');
    await expectCodeAsync(() => read(Uint8Array.of(0x28, 0xb5, 0x2f, 0xfd, 1, 2, 3, 4)), 'format-unknown');
    await expectCodeAsync(() => read(new TextEncoder().encode('{"hello": 1}')), 'format-unknown');
    await expectCodeAsync(() => read(new TextEncoder().encode('{"asset": ')), 'format-malformed');
  });

  it("still reports PLY's own errors for a broken PLY, and a compressed PLY is never taken for 2DGS", async () => {
    await expectCodeAsync(() => read(fixture('guitar-3k.ply').subarray(0, 5000)), 'ply-truncated');
    await expectCodeAsync(() => read(new TextEncoder().encode('ply\nformat ascii 1.0\n')), 'ply-missing-end-header');
    const compressed = await read(fixture('guitar-3k.compressed.ply'));
    expect(compressed.cloud.kind).toBe('3dgs');
  });

  it('stops with "aborted" once the signal fires', async () => {
    const abort = new AbortController();
    abort.abort();
    await expectCodeAsync(() => read(fixture('guitar-3k.ply'), { signal: abort.signal }), 'aborted');
  });
});
