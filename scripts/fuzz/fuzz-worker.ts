/**
 * The fuzzer's worker thread: generates and decodes one range of a parser's inputs, posting a 'start' before each
 * (so the main thread's watchdog knows which input hangs) and its result after. Allocation tracking is installed
 * before any reader is imported, so the libraries' captured constructors are the counting ones.
 */
import { parentPort, workerData } from 'node:worker_threads';
import { installAllocationTracking } from './allocation-tracking.ts';

installAllocationTracking();
const { loadSeeds, fileSetToBytes } = await import('./corpus.ts');
const { makeInput, runInput } = await import('./fuzz-core.ts');
const { targetNamed } = await import('./targets.ts');

export interface FuzzWorkerJob {
  readonly parser: string;
  readonly seed: number;
  readonly from: number;
  readonly to: number;
}

const job = workerData as FuzzWorkerJob;
const target = targetNamed(job.parser);
const seeds = loadSeeds(job.parser);
const port = parentPort!;
// Warm up, unmeasured: the first decode of each reader loads its modules and compiles its WebAssembly, which a
// page pays once, not per file; without this the slowest input of every batch would be its first.
const { Prng } = await import('./prng.ts');
for (const s of seeds) await target.decode(s.set, new Prng(0)).catch(() => undefined);
port.postMessage({ type: 'ready' });
for (let iteration = job.from; iteration < job.to; iteration++) {
  port.postMessage({ type: 'start', iteration });
  const input = makeInput(target, seeds, job.seed, iteration);
  const result = await runInput(target, input);
  const failed = result.verdict.kind === 'failure';
  port.postMessage({
    type: 'result',
    iteration,
    result,
    recipe: input.recipe,
    ...(failed ? { saved: fileSetToBytes(input.set) } : {}),
  });
}
port.postMessage({ type: 'done' });
