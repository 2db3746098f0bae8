import { describe, expect, it } from 'vitest';
import { PlyStreamParser } from '../../src/loader/ply-parser.ts';
import { streamingPackSink, type StreamPacked } from '../../src/loader/streaming-pack.ts';
import { runLoadPipeline } from '../../src/loader/load-pipeline.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import { fixture } from '../helpers/format-fixtures.ts';

/**
 * A format that names its up axis (glTF) is loaded without the float opacities and colours the up-axis guess reads
 * (16 B/splat less at the load's peak); the packed scene must be the same either way.
 */

function streamPack(bytes: Uint8Array, upAxisInput: boolean): StreamPacked {
  const parser = new PlyStreamParser({ totalBytes: bytes.length }, streamingPackSink({ upAxisInput }));
  for (let i = 0; i < bytes.length; i += 65536) parser.push(bytes.subarray(i, Math.min(bytes.length, i + 65536)));
  return parser.finish().cloud;
}

const words = (a: Uint32Array | Float32Array) => new Uint32Array(a.buffer, a.byteOffset, a.length);

describe('StreamingPackSink without the up-axis input', () => {
  it('packs the same scene, word for word, and keeps no guess input', () => {
    const bytes = fixture('sh3-2k.ply');
    const kept = streamPack(bytes, true);
    const dropped = streamPack(bytes, false);
    expect(kept.upAxisInput?.count).toBe(kept.packed.count);
    expect(dropped.upAxisInput).toBeNull();
    const { streams: a, ...factsA } = kept.packed;
    const { streams: b, ...factsB } = dropped.packed;
    expect(factsB).toEqual(factsA);
    for (const name of Object.keys(a) as (keyof typeof a)[]) {
      expect(Array.from(words(b[name]!.data)), name).toEqual(Array.from(words(a[name]!.data)));
    }
  });

  it('is what the pipeline uses for glTF, whose axis the file names; PLY still gets its guess', async () => {
    const load = (name: string) => {
      const bytes = fixture(name);
      return runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, {});
    };
    const glb = await load('sh3-2k.glb');
    expect([glb.format, glb.upAxis, glb.upAxisSource]).toEqual(['gltf', 'y', 'format']);
    const ply = await load('sh3-2k.ply');
    expect([ply.format, ply.upAxisSource]).toEqual(['ply', 'guess']);
  });
});
