import { readdirSync, readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { installAllocationTracking } from '../../scripts/fuzz/allocation-tracking.ts';

installAllocationTracking();
const { FUZZ_REGRESSIONS, fileSetFromBytes } = await import('../../scripts/fuzz/corpus.ts');
const { runInput } = await import('../../scripts/fuzz/fuzz-core.ts');
const { targetNamed } = await import('../../scripts/fuzz/targets.ts');
const { Prng } = await import('../../scripts/fuzz/prng.ts');

/**
 * Every input the fuzzer ever failed on (tests/fixtures/fuzz-regressions/<parser>/<seed>-<iteration>.*), decoded
 * again under several arrival patterns (whole, in chunks, with and without a known size): each must now end as a
 * valid scene or picture or a typed error, within the memory bound.
 */
const ARRIVALS = 6;

const cases = existsSync(FUZZ_REGRESSIONS)
  ? readdirSync(FUZZ_REGRESSIONS).flatMap((parser) =>
      readdirSync(join(FUZZ_REGRESSIONS, parser)).map((file) => ({ parser, file })),
    )
  : [];

describe('fuzz regressions', () => {
  it('has cases to replay', () => {
    expect(cases.length).toBeGreaterThan(0);
  });

  it.each(cases.map((c) => [`${c.parser}/${c.file}`, c] as const))(
    '%s',
    async (_, { parser, file }) => {
      const target = targetNamed(parser);
      const bytes = new Uint8Array(readFileSync(join(FUZZ_REGRESSIONS, parser, file)));
      const set = fileSetFromBytes(file, bytes);
      for (let a = 0; a < ARRIVALS; a++) {
        const { verdict } = await runInput(target, { set, recipe: [file], rng: new Prng(a) });
        expect(verdict.kind === 'failure' ? `${verdict.failure}: ${verdict.message}` : 'ok').toBe('ok');
      }
    },
    60_000,
  );
});
