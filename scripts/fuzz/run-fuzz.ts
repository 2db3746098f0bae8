/**
 * `npm run fuzz -- [parser ...] [--iterations N] [--seed S] [--from I] [--jobs J] [--batch B] [--hang-ms T] [--no-save] [--json PATH]`
 *
 * Seeded mutation fuzzing of every reader a page's bytes reach (scripts/fuzz/targets.ts lists them). Each input is
 * decoded in a worker thread under a watchdog; it must end as a scene or picture that passes the invariants
 * (scripts/fuzz/oracle.ts) or as a RelightError with a code of src/errors.ts, within the memory bound
 * (scripts/fuzz/fuzz-core.ts). Anything else is a failure: its input is saved under
 * tests/fixtures/fuzz-regressions/<parser>/<seed>-<iteration>.<ext>, and replays alone from (parser, seed, iteration).
 * Prints a table per parser and writes it as JSON (default bench/results/fuzz.json).
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import { FUZZ_REGRESSIONS, fileSetToBytes, loadSeeds } from './corpus.ts';
import { makeInput, type InputResult } from './fuzz-core.ts';
import { FUZZ_TARGETS, targetNamed } from './targets.ts';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');

interface Args {
  parsers: string[];
  iterations: number;
  seed: number;
  from: number;
  hangMs: number;
  /** Worker threads at once. */
  jobs: number;
  /** Iterations per work item: a run goes round the parsers in batches of this many (0: one item per parser). */
  batch: number;
  save: boolean;
  json: string;
}

function parseArgs(argv: string[]): Args {
  const args: Args = {
    parsers: [],
    iterations: 1000,
    seed: 1,
    from: 0,
    hangMs: 10_000,
    jobs: 1,
    batch: 0,
    save: true,
    json: join(root, 'bench/results/fuzz.json'),
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => {
      const v = argv[++i];
      if (v === undefined) throw new Error(`${a} needs a value`);
      return v;
    };
    const integer = (v: string) => {
      const n = Number(v);
      if (!Number.isInteger(n) || n < 0) throw new Error(`${a} wants a non-negative integer, got ${v}`);
      return n;
    };
    if (a === '--iterations') args.iterations = integer(value());
    else if (a === '--seed') args.seed = integer(value());
    else if (a === '--from') args.from = integer(value());
    else if (a === '--hang-ms') args.hangMs = integer(value());
    else if (a === '--jobs') args.jobs = Math.max(1, integer(value()));
    else if (a === '--batch') args.batch = integer(value());
    else if (a === '--no-save') args.save = false;
    else if (a === '--json') args.json = resolve(value());
    else if (a.startsWith('--')) throw new Error(`unknown option ${a}`);
    else args.parsers.push(targetNamed(a).name);
  }
  if (args.parsers.length === 0) args.parsers = FUZZ_TARGETS.map((t) => t.name);
  return args;
}

interface Failure {
  readonly iteration: number;
  readonly failure: string;
  readonly message: string;
  readonly recipe: readonly string[];
  readonly saved: string | null;
}

interface ParserReport {
  parser: string;
  seed: number;
  from: number;
  iterations: number;
  tried: number;
  /** The iteration ranges [from, to) run, in the order they ran (a long run goes round the parsers in batches). */
  ranges: [number, number][];
  decoded: number;
  typed: Record<string, number>;
  failures: Failure[];
  seconds: number;
  inputsPerSecond: number;
  slowest: { iteration: number; milliseconds: number; inputBytes: number } | null;
  largestInputBytes: number;
  peakMemory: { iteration: number; peakBytes: number; inputBytes: number; decodedBytes: number } | null;
  /** The largest peak over (decoded + input) bytes among inputs over 64 kB of peak, a proportion check. */
  worstPeakPerInputByte: number;
}

/** Every parser's report since it started, with its start time (for a checkpoint of a run still going). */
const live: { report: ParserReport; t0: number }[] = [];

function saveCase(
  args: Args,
  parser: string,
  iteration: number,
  bytes: { bytes: Uint8Array; extension: string },
): string | null {
  if (!args.save) return null;
  const dir = join(FUZZ_REGRESSIONS, parser);
  mkdirSync(dir, { recursive: true });
  const file = join(dir, `${args.seed}-${iteration}${bytes.extension}`);
  writeFileSync(file, bytes.bytes);
  return file.slice(root.length + 1);
}

function newReport(args: Args, parser: string): ParserReport {
  return {
    parser,
    seed: args.seed,
    from: args.from,
    iterations: args.iterations,
    tried: 0,
    ranges: [],
    decoded: 0,
    typed: {},
    failures: [],
    seconds: 0,
    inputsPerSecond: 0,
    slowest: null,
    largestInputBytes: 0,
    peakMemory: null,
    worstPeakPerInputByte: 0,
  };
}

/** Runs one parser's iterations [from, to), restarting the worker after a hang or a crash. */
async function fuzzRange(
  args: Args,
  report: ParserReport,
  from: number,
  to: number,
  log: (s: string) => void,
): Promise<void> {
  const parser = report.parser;
  const target = targetNamed(parser);
  const seeds = loadSeeds(parser);
  const regenerate = (iteration: number) => fileSetToBytes(makeInput(target, seeds, args.seed, iteration).set);
  const t0 = performance.now();
  const end = to;
  let next = from;
  const range: [number, number] = [from, from];
  report.ranges.push(range);
  let lastReport = t0;
  while (next < end) {
    next = await new Promise<number>((resolveRange) => {
      const worker = new Worker(new URL('./fuzz-worker-boot.mjs', import.meta.url), {
        workerData: { parser, seed: args.seed, from: next, to: end },
        resourceLimits: { maxOldGenerationSizeMb: 2048 },
      });
      let heard = false;
      let current = next;
      let started = performance.now();
      let finished = false;
      const stop = (failure: string, message: string) => {
        if (finished) return;
        // A worker that fails before its first input is the harness failing, not an input.
        if (!heard) throw new Error(`fuzz worker for ${parser} failed to start: ${message}`);
        finished = true;
        clearInterval(watchdog);
        void worker.terminate();
        report.tried++;
        range[1] = current + 1;
        const saved = saveCase(args, parser, current, regenerate(current));
        report.failures.push({
          iteration: current,
          failure,
          message,
          recipe: makeInput(target, seeds, args.seed, current).recipe,
          saved,
        });
        log(`  ${parser} #${current}: ${failure}: ${message}`);
        resolveRange(current + 1);
      };
      const watchdog = setInterval(() => {
        // Before its first message the worker is loading and warming up (seconds on a loaded machine).
        const limit = heard ? args.hangMs : Math.max(10 * args.hangMs, 300_000);
        if (performance.now() - started > limit) stop('hang', `no result after ${limit} ms`);
      }, 250);
      worker.on(
        'message',
        (m: {
          type: string;
          iteration: number;
          result: InputResult;
          recipe: string[];
          saved?: { bytes: Uint8Array; extension: string };
        }) => {
          heard = true;
          if (m.type === 'ready') started = performance.now();
          else if (m.type === 'start') {
            current = m.iteration;
            started = performance.now();
          } else if (m.type === 'result') {
            range[1] = m.iteration + 1;
            record(report, args, parser, m.iteration, m.result, m.recipe, m.saved, log);
            const now = performance.now();
            if (now - lastReport > 30_000) {
              lastReport = now;
              log(
                `  ${parser}: ${report.tried}/${args.iterations} (${((report.tried / (now - t0)) * 1000).toFixed(0)}/s), ${report.failures.length} failures`,
              );
            }
          } else if (m.type === 'done') {
            finished = true;
            clearInterval(watchdog);
            void worker.terminate();
            resolveRange(end);
          }
        },
      );
      worker.on('error', (e) => stop('crash', e instanceof Error ? `${e.name}: ${e.message}` : String(e)));
      worker.on('exit', (code) => {
        if (!finished) stop('crash', `worker exited with code ${code}`);
      });
    });
  }
  report.seconds += (performance.now() - t0) / 1000;
  report.inputsPerSecond = report.tried / report.seconds;
}

function record(
  report: ParserReport,
  args: Args,
  parser: string,
  iteration: number,
  r: InputResult,
  recipe: string[],
  saved: { bytes: Uint8Array; extension: string } | undefined,
  log: (s: string) => void,
): void {
  report.tried++;
  const v = r.verdict;
  if (v.kind === 'decoded') report.decoded++;
  else if (v.kind === 'typed') report.typed[v.code] = (report.typed[v.code] ?? 0) + 1;
  else {
    const file = saved ? saveCase(args, parser, iteration, saved) : null;
    report.failures.push({ iteration, failure: v.failure, message: v.message, recipe, saved: file });
    log(`  ${parser} #${iteration}: ${v.failure}: ${v.message.split('\n')[0]} [${recipe.join(' → ')}]`);
  }
  if (!report.slowest || r.milliseconds > report.slowest.milliseconds)
    report.slowest = { iteration, milliseconds: Math.round(r.milliseconds * 10) / 10, inputBytes: r.inputBytes };
  if (!report.peakMemory || r.peakBytes > report.peakMemory.peakBytes)
    report.peakMemory = { iteration, peakBytes: r.peakBytes, inputBytes: r.inputBytes, decodedBytes: r.decodedBytes };
  report.largestInputBytes = Math.max(report.largestInputBytes, r.inputBytes);
  if (r.peakBytes > 65536)
    report.worstPeakPerInputByte = Math.max(
      report.worstPeakPerInputByte,
      r.peakBytes / (r.decodedBytes + r.inputBytes),
    );
}

const mib = (n: number) => `${(n / 2 ** 20).toFixed(1)} MiB`;

function table(reports: readonly ParserReport[]): string {
  const rows = [
    '| parser | inputs | decoded | typed errors (top codes) | untyped | other failures | slowest (its input) | peak memory (its input) |',
    '|---|---:|---:|---|---:|---:|---:|---:|',
  ];
  for (const r of reports) {
    const codes = Object.entries(r.typed).sort((a, b) => b[1] - a[1]);
    const typed = codes.reduce((n, [, c]) => n + c, 0);
    const top = codes
      .slice(0, 4)
      .map(([c, n]) => `${c} ${n}`)
      .join(', ');
    const untyped = r.failures.filter((f) => f.failure === 'untyped').length;
    const kinds = new Map<string, number>();
    for (const f of r.failures) if (f.failure !== 'untyped') kinds.set(f.failure, (kinds.get(f.failure) ?? 0) + 1);
    const other = kinds.size ? [...kinds].map(([k, n]) => `${n} ${k}`).join(', ') : '0';
    const slow = r.slowest ? `${r.slowest.milliseconds} ms (${(r.slowest.inputBytes / 1024).toFixed(0)} kB)` : '–';
    const peak = r.peakMemory
      ? `${mib(r.peakMemory.peakBytes)} (${(r.peakMemory.inputBytes / 1024).toFixed(0)} kB)`
      : '–';
    rows.push(
      `| ${r.parser} | ${r.tried} | ${r.decoded} | ${typed}: ${top}${codes.length > 4 ? ', …' : ''} | ${untyped} | ${other} | ${slow} | ${peak} |`,
    );
  }
  return rows.join('\n');
}

const args = parseArgs(process.argv.slice(2));
const log = (s: string) => process.stdout.write(`${s}\n`);
log(`fuzz: ${args.parsers.join(', ')}; ${args.iterations} inputs each from ${args.from}, seed ${args.seed}`);
const reports: ParserReport[] = new Array(args.parsers.length);
// A long run may be stopped: its JSON is rewritten every 30 s, and on SIGINT or SIGTERM with what ran (each
// parser's inputs are the contiguous range from --from).
const checkpoint = setInterval(() => writeJson(liveReports()), 30_000);
for (const signal of ['SIGINT', 'SIGTERM'] as const) {
  process.on(signal, () => {
    finish(liveReports());
    process.exit(process.exitCode ?? 0);
  });
}
// Work items: every parser's iterations in batches, round the parsers in turn, so that a run stopped early has
// covered every parser about equally; without --batch, one item per parser.
const batch = args.batch > 0 ? args.batch : args.iterations;
const items: { k: number; from: number; to: number }[] = [];
for (let at = args.from; at < args.from + args.iterations; at += batch)
  args.parsers.forEach((_, k) => items.push({ k, from: at, to: Math.min(args.from + args.iterations, at + batch) }));
args.parsers.forEach((parser, k) => {
  reports[k] = newReport(args, parser);
  live.push({ report: reports[k], t0: performance.now() });
});
let nextItem = 0;
const lane = async () => {
  while (nextItem < items.length) {
    const { k, from, to } = items[nextItem++];
    await fuzzRange(args, reports[k], from, to, log);
    const r = reports[k];
    if (to === args.from + args.iterations)
      log(
        `  ${r.parser}: ${r.tried} inputs in ${r.seconds.toFixed(1)} s (${r.inputsPerSecond.toFixed(0)}/s), ${r.decoded} decoded, ${r.failures.length} failures`,
      );
  }
};
await Promise.all(Array.from({ length: Math.max(1, args.jobs) }, lane));
clearInterval(checkpoint);
finish(reports);

function writeJson(list: readonly ParserReport[]): void {
  mkdirSync(dirname(args.json), { recursive: true });
  const machine = {
    cpu: cpus()[0]?.model ?? 'unknown',
    cores: cpus().length,
    node: process.version,
    platform: `${process.platform}-${process.arch}`,
    date: new Date().toISOString(),
  };
  const command = `npm run fuzz -- ${process.argv.slice(2).join(' ')}`;
  writeFileSync(args.json, `${JSON.stringify({ machine, command, reports: list }, null, 2)}\n`);
}

/** The reports so far (a running batch's inputs counted, its time not yet). */
function liveReports(): ParserReport[] {
  return live.map((l) => l.report);
}

function finish(list: readonly ParserReport[]): void {
  log('');
  log(table(list));
  writeJson(list);
  log(`\nfuzz: wrote ${args.json.startsWith(root) ? args.json.slice(root.length + 1) : args.json}`);
  process.exitCode = list.some((r) => r.failures.length > 0) ? 1 : 0;
}
