// Child process of the loader bench's memory table: loads one PLY file with one loader and prints, as JSON, how
// much resident memory the load added at its peak.
// The loader bench bundles it with esbuild and runs `node --expose-gc <bundle> <ours|peer id> <file.ply>`:
// a fresh process per load, with no module compilation before it, so the process's peak resident memory (VmHWM,
// the high-water mark of this process image: getrusage's maxRSS would carry the parent's over exec) is the load's
// own and one loader's garbage cannot count against the other.
import { readFileSync } from 'node:fs';
import { residentPeak } from './resident-peak.ts';

import { runLoadPipeline } from '../../src/loader/load-pipeline.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import { PEER_LOADERS } from './peer-loaders.ts';

export interface LoadMemory {
  /** The process's peak resident memory minus its resident memory just before the load (bytes). */
  peakBytes: number;
  splats: number;
}

const [loader, file] = process.argv.slice(2);
const gc = (globalThis as { gc?: () => void }).gc;
if (!gc || !loader || !file) {
  process.stderr.write(
    'usage: node --expose-gc <bundled load-memory.mjs> <ours|splat-transform|gaussian-splats-3d|spark> <file.ply>\n',
  );
  process.exit(2);
}
// The Buffer itself (its own ArrayBuffer for a file this size): copying it would leave a freed file-sized block
// resident before the baseline, which a load could then reuse without raising the peak.
const bytes: Uint8Array = readFileSync(file);
const peer = PEER_LOADERS.find((p) => p.id === loader);
await peer?.setUp?.();
gc();
gc();
const before = process.memoryUsage.rss();
if (residentPeak() > before + (8 << 20))
  process.stderr.write('load-memory: start-up peaked above the baseline; run the bundled script, not through tsx\n');
let held: unknown,
  splats = 0;
if (loader === 'ours') {
  // The loader worker's own path (parse 1 MiB chunks as they arrive, pack, Morton order), on the file in memory.
  const result = await runLoadPipeline({ totalBytes: bytes.length, chunks: chunksOf(bytes) }, {});
  held = result.packed;
  splats = result.packed.count;
} else {
  if (!peer) {
    process.stderr.write(`unknown loader ${loader}\n`);
    process.exit(2);
  }
  const loaded = await peer.load(bytes);
  held = loaded.held;
  splats = loaded.splats;
}
const peakBytes = residentPeak() - before;
const result: LoadMemory = { peakBytes, splats };
process.stdout.write(JSON.stringify(result) + '\n');
void held;
