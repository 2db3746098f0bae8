import { isRelightError, type RelightErrorCode } from '../../src/errors.ts';
import { ERROR_FAMILY } from '../../src/ui/error-families.ts';
import { AllocationRefused, startCounting, stopCounting } from './allocation-tracking.ts';
import { boundariesOf } from './boundaries.ts';
import type { FileSet, Seed } from './corpus.ts';
import { BYTE_MUTATIONS, splice } from './mutate-bytes.ts';
import { inputSeed, Prng } from './prng.ts';
import type { FuzzTarget } from './targets.ts';

/** Every code of src/errors.ts's union (the error-family table is a Record over it, so it lists them all). */
export const KNOWN_CODES: ReadonlySet<string> = new Set(Object.keys(ERROR_FAMILY));
/** Codes that mean a bug or a misuse by the fuzzer, not bad input: an input ending in one is a failure. */
const BUG_CODES: ReadonlySet<RelightErrorCode> = new Set(['internal', 'bad-option', 'aborted']);

/**
 * The memory bound per input: typed-array bytes allocated during the decode plus the JS heap's growth must stay
 * under MEMORY_MULTIPLE × the decoded arrays' bytes + MEMORY_CONSTANT_BYTES (issue 18: ≤ 4× the decoded size + a
 * constant). The constant covers a streaming reader's first capacity guess (PLY: 65,536 rows before it knows the
 * count) and the decoders' fixed tables.
 */
export const MEMORY_MULTIPLE = 4;
export const MEMORY_CONSTANT_BYTES = 64 * 2 ** 20;

export interface GeneratedInput {
  readonly set: FileSet;
  /** The seed's name and each mutation applied, in order. */
  readonly recipe: readonly string[];
  /** The input's generator, already advanced past generation: the decode draws its arrival pattern from it. */
  readonly rng: Prng;
}

/** Input `iteration` of a run: a seed, at most one structural mutation, then byte mutations of one of its files. */
export function makeInput(target: FuzzTarget, seeds: readonly Seed[], seed: number, iteration: number): GeneratedInput {
  const rng = new Prng(inputSeed(target.name, seed, iteration));
  const base = rng.pick(seeds);
  const recipe: string[] = [base.name];
  let set = base.set;
  if (target.structural.length > 0 && rng.chance(0.55)) {
    const m = rng.pick(target.structural);
    let edited: FileSet | null = null;
    try {
      edited = m.apply(rng, set, seeds);
    } catch (e) {
      // A mutation that cannot handle what earlier edits left is the fuzzer's bug, not the reader's: named in the
      // recipe, and the input goes on with byte mutations.
      recipe.push(`${m.name} (threw ${e instanceof Error ? e.message : String(e)})`);
    }
    if (edited) {
      set = edited;
      recipe.push(m.name);
    }
  }
  if (recipe.length === 1 || rng.chance(0.35)) {
    const names = [...set.files.keys()];
    const name = rng.chance(0.75) ? set.main : rng.pick(names);
    let bytes = set.files.get(name)!;
    for (let k = rng.geometric(4); k > 0; k--) {
      const boundaries = boundariesOf(bytes);
      if (rng.chance(0.05)) {
        const other = rng.pick(seeds).set;
        bytes = splice(rng, bytes, other.files.get(other.main)!, boundaries);
        recipe.push(`splice:${name}`);
      } else {
        const m = rng.pick(BYTE_MUTATIONS);
        bytes = m.apply(rng, bytes, boundaries);
        recipe.push(`${m.name}:${name}`);
      }
    }
    const files = new Map(set.files);
    files.set(name, bytes);
    set = { main: set.main, files };
  }
  return { set, recipe, rng };
}

export type Verdict =
  | { readonly kind: 'decoded' }
  | { readonly kind: 'typed'; readonly code: RelightErrorCode }
  /** An untyped exception, a bug code, an invariant broken or memory out of proportion. */
  | { readonly kind: 'failure'; readonly failure: string; readonly message: string };

export interface InputResult {
  readonly verdict: Verdict;
  readonly inputBytes: number;
  readonly decodedBytes: number;
  /** Typed-array bytes allocated during the decode plus the JS heap's growth over it. */
  readonly peakBytes: number;
  readonly milliseconds: number;
}

const inputSize = (set: FileSet): number => [...set.files.values()].reduce((n, b) => n + b.length, 0);

/** Decodes one input and judges it against the oracle. */
export async function runInput(target: FuzzTarget, input: GeneratedInput): Promise<InputResult> {
  const heapBefore = process.memoryUsage().heapUsed;
  const t0 = performance.now();
  let verdict: Verdict;
  let decodedBytes = 0;
  startCounting();
  try {
    const decoded = await target.decode(input.set, input.rng);
    decodedBytes = decoded.decodedBytes;
    verdict = decoded.violation
      ? { kind: 'failure', failure: 'invariant', message: decoded.violation }
      : { kind: 'decoded' };
  } catch (e) {
    verdict = classify(e);
  }
  const { allocated } = stopCounting();
  const milliseconds = performance.now() - t0;
  const peakBytes = allocated + Math.max(0, process.memoryUsage().heapUsed - heapBefore);
  const limit = MEMORY_MULTIPLE * decodedBytes + MEMORY_CONSTANT_BYTES;
  if (verdict.kind !== 'failure' && peakBytes > limit) {
    verdict = {
      kind: 'failure',
      failure: 'memory',
      message: `allocated ${peakBytes} bytes for ${decodedBytes} decoded (limit ${limit})`,
    };
  }
  return { verdict, inputBytes: inputSize(input.set), decodedBytes, peakBytes, milliseconds };
}

export function classify(e: unknown): Verdict {
  if (e instanceof AllocationRefused) return { kind: 'failure', failure: 'memory', message: e.message };
  if (isRelightError(e)) {
    if (!KNOWN_CODES.has(e.code))
      return { kind: 'failure', failure: 'unknown-code', message: `${e.code}: ${e.message}` };
    if (BUG_CODES.has(e.code)) return { kind: 'failure', failure: `code-${e.code}`, message: e.message };
    return { kind: 'typed', code: e.code };
  }
  const message =
    e instanceof Error ? `${e.name}: ${e.message}\n${e.stack?.split('\n').slice(1, 6).join('\n') ?? ''}` : String(e);
  return { kind: 'failure', failure: 'untyped', message };
}
