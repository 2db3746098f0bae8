/**
 * Replays one fuzz input in this process and prints its recipe and outcome:
 *   node --import tsx scripts/fuzz/replay.ts <parser> <seed> <iteration> [--write PATH]
 */
import { writeFileSync } from 'node:fs';
import { installAllocationTracking } from './allocation-tracking.ts';

installAllocationTracking();
const { fileSetToBytes, loadSeeds } = await import('./corpus.ts');
const { makeInput, runInput } = await import('./fuzz-core.ts');
const { targetNamed } = await import('./targets.ts');

const [parser, seed, iteration] = process.argv.slice(2);
const target = targetNamed(parser);
const input = makeInput(target, loadSeeds(parser), Number(seed), Number(iteration));
const write = process.argv.indexOf('--write');
if (write > 0) writeFileSync(process.argv[write + 1], fileSetToBytes(input.set).bytes);
process.stdout.write(`recipe: ${input.recipe.join(' → ')}\n`);
const result = await runInput(target, input);
process.stdout.write(`${JSON.stringify(result, null, 2)}\n`);
