import { PlyStreamParser, type SplatSinkFactory } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';

/** Parses a whole PLY file in 1 MiB chunks, as the loader worker receives them from fetch (into float arrays, or `sink`'s form). */
export function parseChunked(bytes: Uint8Array): SplatCloud;
export function parseChunked<R>(bytes: Uint8Array, sink: SplatSinkFactory<R>): R;
export function parseChunked<R>(bytes: Uint8Array, sink?: SplatSinkFactory<R>): R | SplatCloud {
  const parser = new PlyStreamParser<R | SplatCloud>({ totalBytes: bytes.length }, sink);
  for (let i = 0; i < bytes.length && !parser.done; i += 1 << 20)
    parser.push(bytes.subarray(i, Math.min(bytes.length, i + (1 << 20))));
  return parser.finish().cloud;
}
