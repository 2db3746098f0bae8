/**
 * `npm run fuzz -- [parser ...] [--iterations N] [--seed S] [--from I] [--hang-ms T] [--no-save] [--json PATH]`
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

/** Runs one parser's iterations, restarting the worker after a hang or a crash. */
async function fuzzParser(args: Args, parser: string, log: (s: string) => void): Promise<ParserReport> {
  const report: ParserReport = {
    parser,
    seed: args.seed,
    from: args.from,
    iterations: args.iterations,
    tried: 0,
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
  const target = targetNamed(parser);
  const seeds = loadSeeds(parser);
  const regenerate = (iteration: number) => fileSetToBytes(makeInput(target, seeds, args.seed, iteration).set);
  const t0 = performance.now();
  const end = args.from + args.iterations;
  let next = args.from;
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
        if (performance.now() - started > args.hangMs) stop('hang', `no result after ${args.hangMs} ms`);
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
          if (m.type === 'start') {
            current = m.iteration;
            started = performance.now();
          } else if (m.type === 'result') {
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
  report.seconds = (performance.now() - t0) / 1000;
  report.inputsPerSecond = report.tried / report.seconds;
  return report;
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

function table(reports: ParserReport[]): string {
  const rows = [
    '| parser | inputs | decoded | typed errors (top codes) | untyped / other failures | slowest | peak memory (its input) |',
    '|---|---:|---:|---|---:|---:|---:|',
  ];
  for (const r of reports) {
    const codes = Object.entries(r.typed).sort((a, b) => b[1] - a[1]);
    const typed = codes.reduce((n, [, c]) => n + c, 0);
    const top = codes
      .slice(0, 4)
      .map(([c, n]) => `${c} ${n}`)
      .join(', ');
    const slow = r.slowest ? `${r.slowest.milliseconds} ms (${(r.slowest.inputBytes / 1024).toFixed(0)} kB)` : '–';
    const peak = r.peakMemory
      ? `${mib(r.peakMemory.peakBytes)} (${(r.peakMemory.inputBytes / 1024).toFixed(0)} kB)`
      : '–';
    rows.push(
      `| ${r.parser} | ${r.tried} | ${r.decoded} | ${typed}: ${top}${codes.length > 4 ? ', …' : ''} | ${r.failures.length} | ${slow} | ${peak} |`,
    );
  }
  return rows.join('\n');
}

const args = parseArgs(process.argv.slice(2));
const log = (s: string) => process.stdout.write(`${s}\n`);
log(`fuzz: ${args.parsers.join(', ')}; ${args.iterations} inputs each from ${args.from}, seed ${args.seed}`);
const reports: ParserReport[] = [];
for (const parser of args.parsers) {
  const r = await fuzzParser(args, parser, log);
  reports.push(r);
  log(
    `  ${parser}: ${r.tried} inputs in ${r.seconds.toFixed(1)} s (${r.inputsPerSecond.toFixed(0)}/s), ${r.decoded} decoded, ${r.failures.length} failures`,
  );
}
log('');
log(table(reports));
mkdirSync(dirname(args.json), { recursive: true });
const machine = {
  cpu: cpus()[0]?.model ?? 'unknown',
  cores: cpus().length,
  node: process.version,
  platform: `${process.platform}-${process.arch}`,
  date: new Date().toISOString(),
};
writeFileSync(
  args.json,
  `${JSON.stringify({ machine, command: `npm run fuzz -- ${process.argv.slice(2).join(' ')}`, reports }, null, 2)}\n`,
);
log(`\nfuzz: wrote ${args.json.startsWith(root) ? args.json.slice(root.length + 1) : args.json}`);
process.exitCode = reports.some((r) => r.failures.length > 0) ? 1 : 0;
