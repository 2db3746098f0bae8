// Child process of the loader bench's per-format memory table: one load of one file through the loader worker's own
// code (LoaderWorkerCore.handle, in this process: fetch → detect → decode + pack → up axis → Morton order → the
// `loaded` message), printing as JSON how much memory the load took at its peak and what it kept.
// The loader bench bundles this file with esbuild (packages external) and runs
//   node --expose-gc <bundle> <file> <warm-up file> [--siblings]
// in a fresh process per load. `fetch` is answered from memory: the file (with --siblings, every file beside it: an
// unbundled SOG's images) is read before the baseline (the network's bytes, not the worker's) and served as 64 KiB chunks copied out as they are read, with Content-Length, as a
// server sends them; a reader that needs the whole file gathers its own copy, which counts. Two measures:
// - tracked peak: the JS heap plus external memory (ArrayBuffers, WebAssembly memory) above the baseline taken
//   after forced collections, sampled at every allocation of 64 KiB or more and every millisecond
//   (bench/lib/allocation-peak.ts), so it is the memory the load held at its worst, garbage not yet collected included;
// - resident peak: the process's resident high-water mark (VmHWM, reset before the baseline) minus its resident
//   memory then: everything, allocator slack included, but blind to pages freed earlier and reused.
import { readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { AllocationPeak } from './allocation-peak.ts';
import { residentPeak } from './resident-peak.ts';

export interface LoaderPeakMemory {
  splats: number;
  format: string;
  kind: string;
  shDegree: number;
  fileBytes: number;
  /** What the load hands on: the records and SH transferred for the GPU, the float centres the worker sorts by. */
  packedBytes: number;
  trackedPeakBytes: number;
  residentPeakBytes: number;
  /** Heap + external above the baseline after the load and a collection: what the loaded scene holds. */
  retainedBytes: number;
  largeAllocations: number;
}

const [mode, file, warmFile, flag] = process.argv.slice(2);
const siblings = flag === '--siblings';
const gc = (globalThis as { gc?: () => void }).gc;
if (!gc || (mode !== 'live' && mode !== 'as-collected') || !file || !warmFile || (flag !== undefined && !siblings)) {
  process.stderr.write(
    'usage: node --expose-gc <bundled loader-peak-memory.mjs> <live|as-collected> <file> <warm-up file> [--siblings]\n',
  );
  process.exit(2);
}

const trace = process.env.LOADER_MEMORY_TRACE === '1';
// Twice: V8 frees the backing stores of collected ArrayBuffers concurrently, after the collection returns; the next
// collection waits for that sweep to finish, so only after the second is `external` down to what is reachable.
const tracker = new AllocationPeak({ trace, ...(mode === 'live' ? { collect: () => (gc(), gc()) } : {}) });
tracker.install();
// After the hook, so that the loader's modules capture the wrapped constructors.
const { LoaderWorkerCore } = await import('../../src/loader/loader-worker-core.ts');
type FromWorker = import('../../src/loader/messages.ts').FromWorker;

/** What a browser's fetch hands a reader at a time: Chromium's network service fills 64 KiB at most per read. */
const CHUNK_BYTES = 64 << 10;
const ORIGIN = 'http://loader-bench.invalid/';
const network = new Map<string, Uint8Array>();
const served = (path: string) => new URL(path, ORIGIN).pathname;
/** Bytes served for one asset (its siblings included). */
const serve = (path: string): number => {
  const paths = siblings ? readdirSync(dirname(path)).map((name) => join(dirname(path), name)) : [path];
  let bytes = 0;
  for (const p of paths) {
    const data = readFileSync(p);
    network.set(served(p), data);
    bytes += data.length;
  }
  return bytes;
};
const fileBytes = serve(file);
serve(warmFile);
const originalSlice = Uint8Array.prototype.slice;
globalThis.fetch = (async (input: string | URL | Request) => {
  const url = new URL(typeof input === 'string' || input instanceof URL ? input : input.url);
  const bytes = network.get(url.pathname);
  if (!bytes) return new Response(null, { status: 404 });
  let at = 0;
  const body = new ReadableStream<Uint8Array>({
    pull(controller) {
      if (at >= bytes.length) return controller.close();
      controller.enqueue(originalSlice.call(bytes, at, Math.min(bytes.length, at + CHUNK_BYTES)));
      at += CHUNK_BYTES;
    },
  });
  return new Response(body, { headers: { 'content-length': String(bytes.length) } });
}) as typeof fetch;

async function load(path: string): Promise<Extract<FromWorker, { type: 'loaded' }>> {
  let loaded: Extract<FromWorker, { type: 'loaded' }> | null = null;
  let failed = '';
  const core = new LoaderWorkerCore((message) => {
    if (message.type === 'loaded') loaded = message;
    if (message.type === 'error') failed = `${message.code}: ${message.message}`;
  });
  await core.handle({
    command: 'load',
    requestId: 1,
    source: { url: new URL(served(path), ORIGIN).href },
    options: {},
  });
  if (!loaded) throw new Error(`loader-peak-memory: ${path} did not load (${failed})`);
  // The core keeps the scene's centres for sorting: hold the core as the worker does, with the message.
  held.push(core);
  return loaded;
}

const held: unknown[] = [];
// One small file of the same format first: one-time starts (a codec's WebAssembly, lazily made tables, compiled code)
// belong to the page, not to this file.
await load(warmFile);
held.length = 0;
const settle = async () => {
  gc();
  gc();
  // Freed pages can leave the resident set a moment after the collection: let them, then collect once more.
  await new Promise((resolve) => setTimeout(resolve, 50));
  gc();
};
await settle();
try {
  writeFileSync('/proc/self/clear_refs', '5');
} catch {
  process.stderr.write(
    'loader-peak-memory: cannot reset VmHWM (/proc/self/clear_refs); the resident peak may be hidden\n',
  );
}
const residentBefore = process.memoryUsage.rss();
tracker.start();
const message = await load(file);
const trackedPeakBytes = tracker.stop();
const residentPeakBytes = residentPeak() - residentBefore;
held.push(message);
await settle();
const { scene } = message;
const result: LoaderPeakMemory = {
  splats: scene.count,
  format: scene.format,
  kind: scene.kind,
  shDegree: scene.shDegree,
  fileBytes,
  packedBytes: scene.records.byteLength + (scene.shRest?.byteLength ?? 0) + scene.count * 12,
  trackedPeakBytes,
  residentPeakBytes,
  retainedBytes: tracker.aboveBaseline(),
  largeAllocations: tracker.allocations,
};
if (trace) process.stderr.write(`${tracker.log.join('\n')}\npeak at: ${tracker.peakSite}\n`);
process.stdout.write(JSON.stringify(result) + '\n');
