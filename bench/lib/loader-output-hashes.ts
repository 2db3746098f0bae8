// `node --import tsx bench/lib/loader-output-hashes.ts <file>...`: one line per file with a SHA-256 of everything the
// loader worker's pipeline hands on (every packed stream, the scene's facts, the up axis), so a change meant to save
// memory can be checked to leave the packed output bit for bit as it was (run before and after, compare the lines).
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { runLoadPipeline } from '../../src/loader/load-pipeline.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import { robustBounds } from '../../src/loader/robust-bounds.ts';

for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(readFileSync(file));
  const resolve = async (uri: string) => new Uint8Array(readFileSync(join(dirname(file), uri)));
  const result = await runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, { resolve });
  const { packed } = result;
  const h = createHash('sha256');
  for (const [name, stream] of Object.entries(packed.streams).sort(([a], [b]) => a.localeCompare(b))) {
    h.update(name);
    h.update(String(stream.stride));
    h.update(new Uint8Array(stream.data.buffer, stream.data.byteOffset, stream.data.byteLength));
  }
  const { streams: _streams, ...facts } = packed;
  h.update(JSON.stringify(facts));
  h.update(JSON.stringify(robustBounds(packed.streams.centers.data, packed.count)));
  h.update(`${result.format} ${result.upAxis} ${result.upAxisSource} ${result.sourceBytes}`);
  process.stdout.write(`${h.digest('hex')}  ${packed.count} ${result.format} ${result.upAxis}  ${file}\n`);
}
