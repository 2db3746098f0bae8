// `npm run bench [-- loader|sort ...] [--quick]`: prints Markdown tables and writes bench/results/<part>.json.
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { machine } from './lib/stats.ts';
import { runLoaderBench } from './loader.bench.ts';
import { runSortBench } from './sort.bench.ts';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const quick = args.includes('--quick');
const parts = args.filter((a) => !a.startsWith('--'));
const PARTS = {
  loader: () => runLoaderBench({ splats: quick ? 100_000 : 1_000_000, runs: quick ? 3 : 5, guitarPath: resolve(root, '../shared/scenes/guitar.ply') }),
  sort: () => runSortBench({ counts: quick ? [100_000] : [100_000, 1_000_000, 3_000_000], runs: quick ? 5 : 11 }),
} as const;
type Part = keyof typeof PARTS;
const selected = (parts.length ? parts : Object.keys(PARTS)) as Part[];
for (const p of selected) {
  if (!(p in PARTS)) {
    process.stderr.write(`bench: unknown part "${p}"; parts: ${Object.keys(PARTS).join(', ')}\n`);
    process.exit(2);
  }
}
const env = { ...machine(), adapter: 'CPU (no GPU used by these parts)', date: new Date().toISOString(), quick };
process.stdout.write(`# relight-viewer benchmarks\n\nMachine: ${env.cpu}, ${env.cores} cores, Node ${env.node}. ${quick ? 'Quick mode (smaller inputs).' : ''}\n\n`);
mkdirSync(join(root, 'bench/results'), { recursive: true });
for (const part of selected) {
  const { markdown, json } = await PARTS[part]();
  process.stdout.write(`## ${part}\n\n${markdown}\n\n`);
  if (!quick) writeFileSync(join(root, 'bench/results', `${part}.json`), JSON.stringify({ machine: env, ...json }, null, 2) + '\n');
}
