import { readdirSync, readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { installAllocationTracking } from '../../scripts/fuzz/allocation-tracking.ts';

installAllocationTracking();
const { FUZZ_REGRESSIONS, fileSetFromBytes } = await import('../../scripts/fuzz/corpus.ts');
const { MEMORY_CONSTANT_BYTES, runInput } = await import('../../scripts/fuzz/fuzz-core.ts');
const { DEFAULT_MAX_RGBE_PIXELS } = await import('../../src/ibl/rgbe/rgbe-decoder.ts');
const { targetNamed } = await import('../../scripts/fuzz/targets.ts');
const { Prng } = await import('../../scripts/fuzz/prng.ts');

/**
 * Every input the fuzzer ever failed on (tests/fixtures/fuzz-regressions/<parser>/<seed>-<iteration>.*), decoded
 * again under several arrival patterns (whole, in chunks, with and without a known size): each must now end as a
 * valid scene or picture or a typed error, within the memory bound.
 */
const ARRIVALS = 6;

/**
 * Inputs whose memory cannot be bounded by their bytes, only by the pixel budget: a lossless WebP's prefix codes
 * may spend zero bits a pixel, so a uniform 8192 × 8192 picture fits in a few hundred bytes, and a header edited
 * to that size makes libwebp allocate it before the data turns out wrong (docs/RELIABILITY.md). For these the
 * bound checked is the default budget's RGBA output, twice, plus the constant.
 */
const BUDGET_BOUND: Readonly<Record<string, number>> = {
  'ldr/3-3346.bin': 2 * 4 * DEFAULT_MAX_RGBE_PIXELS + MEMORY_CONSTANT_BYTES,
};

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
      const budget = BUDGET_BOUND[`${parser}/${file}`];
      for (let a = 0; a < ARRIVALS; a++) {
        const { verdict, peakBytes } = await runInput(target, { set, recipe: [file], rng: new Prng(a) });
        if (budget !== undefined && verdict.kind === 'failure' && verdict.failure === 'memory') {
          expect(peakBytes).toBeLessThanOrEqual(budget);
          continue;
        }
        expect(verdict.kind === 'failure' ? `${verdict.failure}: ${verdict.message}` : 'ok').toBe('ok');
      }
    },
    60_000,
  );
});
