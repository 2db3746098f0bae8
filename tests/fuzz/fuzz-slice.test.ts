import { describe, expect, it } from 'vitest';
import { installAllocationTracking } from '../../scripts/fuzz/allocation-tracking.ts';

// Counting constructors before any reader loads, as the fuzzer's worker does (see allocation-tracking.ts).
installAllocationTracking();
const { loadSeeds } = await import('../../scripts/fuzz/corpus.ts');
const { makeInput, runInput } = await import('../../scripts/fuzz/fuzz-core.ts');
const { FUZZ_TARGETS } = await import('../../scripts/fuzz/targets.ts');

/**
 * A short, fixed slice of `npm run fuzz` (seed 1, the first SLICE inputs of every parser): each input must end as a
 * scene or picture that passes the invariants, or as a RelightError with a code of src/errors.ts, within the memory
 * bound. The long runs (docs/RELIABILITY.md) cover far more; this keeps a reader change from breaking them unseen.
 */
const SEED = 1;
const SLICE = 100;

describe('fuzz slice: seed 1, the first inputs of every parser', () => {
  it.each(FUZZ_TARGETS.map((t) => t.name))(
    '%s: only typed errors and valid scenes',
    async (name) => {
      const target = FUZZ_TARGETS.find((t) => t.name === name)!;
      const seeds = loadSeeds(name);
      const failures: string[] = [];
      const outcomes = { decoded: 0, typed: 0 };
      for (let i = 0; i < SLICE; i++) {
        const input = makeInput(target, seeds, SEED, i);
        const { verdict } = await runInput(target, input);
        if (verdict.kind === 'failure') failures.push(`#${i} ${verdict.failure}: ${verdict.message.split('\n')[0]}`);
        else outcomes[verdict.kind === 'decoded' ? 'decoded' : 'typed']++;
      }
      expect(failures).toEqual([]);
      // The mutations must reach both outcomes: a slice where nothing decodes (or nothing fails) tests too little.
      expect(outcomes.decoded).toBeGreaterThan(0);
      expect(outcomes.typed).toBeGreaterThan(0);
    },
    120_000,
  );
});
