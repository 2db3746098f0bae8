// Child process of the formats bench's memory table: loads one file of one format with one loader and prints, as
// JSON, how much resident memory the load added at its peak. The method of bench/lib/load-memory.ts (which the loader
// bench keeps for PLY): the formats bench bundles this file with esbuild (the packages left external, so the peers
// find their own WebAssembly files) and runs
//   node --expose-gc <bundle> <ours|splat-transform|spark> <format> <file> <warm-up file>
// in a fresh process per load. The resident high-water mark (VmHWM) is reset just before the baseline (Linux's
// /proc/self/clear_refs), so start-up and the warm-up load cannot hide this load's peak under their own.
import { readFileSync, writeFileSync } from 'node:fs';
import { residentPeak } from './resident-peak.ts';
import { BENCH_FORMATS, FORMAT_PEERS, loadOurs, type BenchFormat } from './format-peers.ts';
import type { PeerLoad } from './peer-loaders.ts';

export interface FormatLoadMemory {
  /** The process's peak resident memory minus its resident memory just before the load (bytes). */
  peakBytes: number;
  splats: number;
}

const [loader, format, file, warmFile] = process.argv.slice(2);
const gc = (globalThis as { gc?: () => void }).gc;
const peer = FORMAT_PEERS.find((p) => p.id === loader);
if (!gc || !file || !warmFile || !BENCH_FORMATS.some((f) => f.id === format) || (loader !== 'ours' && !peer)) {
  process.stderr.write(
    'usage: node --expose-gc <bundled format-load-memory.mjs> <ours|splat-transform|spark> <format> <file> ' +
      '<warm-up file>\n',
  );
  process.exit(2);
}
const load = (bytes: Uint8Array): Promise<PeerLoad> =>
  peer ? peer.load(bytes, format as BenchFormat) : loadOurs(bytes);
await peer?.setUp?.();
// One small file of the same format first: one-time starts (a codec's WebAssembly instance, lazily built tables)
// belong to the page, not to this file.
await load(new Uint8Array(readFileSync(warmFile)));
// The Buffer itself (its own ArrayBuffer for a file this size): copying it would leave a freed file-sized block
// resident before the baseline, which a load could then reuse without raising the peak.
const bytes: Uint8Array = readFileSync(file);
gc();
gc();
// Freed pages can leave the resident set a moment after the collection: let them, then collect once more.
await new Promise((resolve) => setTimeout(resolve, 50));
gc();
try {
  writeFileSync('/proc/self/clear_refs', '5');
} catch {
  process.stderr.write('format-load-memory: cannot reset VmHWM (/proc/self/clear_refs); the peak may be hidden\n');
}
const before = process.memoryUsage.rss();
if (residentPeak() > before + (8 << 20)) {
  process.stderr.write('format-load-memory: the high-water mark is above the baseline\n');
}
const loaded = await load(bytes);
const result: FormatLoadMemory = { peakBytes: residentPeak() - before, splats: loaded.splats };
process.stdout.write(JSON.stringify(result) + '\n');
void loaded.held;
