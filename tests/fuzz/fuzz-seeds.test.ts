import { describe, expect, it } from 'vitest';
import { loadSeeds } from '../../scripts/fuzz/corpus.ts';
import { classify } from '../../scripts/fuzz/fuzz-core.ts';
import { Prng } from '../../scripts/fuzz/prng.ts';
import { FUZZ_TARGETS } from '../../scripts/fuzz/targets.ts';

/**
 * Every seed of the fuzzer's corpus decodes (through its target, as the fuzzer decodes it) to a scene or picture
 * that passes the oracle: a seed that always fails would leave its reader's deeper paths unfuzzed (a quantised
 * glb without KHR_mesh_quantization once kept meshopt out of reach). The one exception is a PIZ OpenEXR, which the
 * reader refuses by design.
 */
const EXPECTED_ERRORS: Readonly<Record<string, string>> = { 'exr/16x8-piz.exr': 'exr-unsupported' };

describe('fuzz seeds', () => {
  it.each(FUZZ_TARGETS.flatMap((t) => loadSeeds(t.name).map((s) => [`${t.name}/${s.name}`, t, s] as const)))(
    '%s decodes',
    async (key, target, seed) => {
      let outcome: string;
      try {
        const decoded = await target.decode(seed.set, new Prng(1));
        outcome = decoded.violation ?? 'ok';
      } catch (e) {
        const verdict = classify(e);
        outcome = verdict.kind === 'typed' ? verdict.code : `${verdict.kind}`;
      }
      expect(outcome).toBe(EXPECTED_ERRORS[key] ?? 'ok');
    },
  );
});
