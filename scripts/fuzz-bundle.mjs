#!/usr/bin/env node
// Bundles the fuzzer (scripts/fuzz/run-fuzz.ts and its worker) into plain ES modules for a machine with Node but
// not this repo's node_modules or tsx, such as the lent machine's 16 cores (docs/RELIABILITY.md, "Fuzzing every
// reader"):
//   node scripts/fuzz-bundle.mjs [OUT]   →  OUT/run-fuzz.mjs, OUT/fuzz-worker-boot.mjs, chunks, node_modules/
// OUT (default test-results/fuzzbundle, git-ignored) must lie two folders below the repo root: the bundled
// modules find tests/fixtures/fuzz-seeds and fuzz-regressions at '../..' from themselves, as the sources do.
// Then: node OUT/run-fuzz.mjs [the same arguments as `npm run fuzz --`].
import { build } from 'esbuild';
import { copyFileSync, cpSync, mkdirSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = dirname(dirname(fileURLToPath(import.meta.url)));
const out = resolve(process.argv[2] ?? join(root, 'test-results/fuzzbundle'));
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });

const common = {
  bundle: true,
  platform: 'node',
  format: 'esm',
  target: 'node20',
  outdir: out,
  outExtension: { '.js': '.mjs' },
  // Bundled CommonJS dependencies call require().
  banner: { js: "import { createRequire as __cr } from 'node:module'; const require = __cr(import.meta.url);" },
  logLevel: 'warning',
};
// The runner: one file. It starts workers from './fuzz-worker-boot.mjs' next to itself.
await build({ ...common, entryPoints: { 'run-fuzz': join(root, 'scripts/fuzz/run-fuzz.ts') } });
// The worker, split: it installs allocation tracking before it imports the readers, so the readers and their
// libraries must stay in chunks loaded by its dynamic imports, not hoisted into the entry.
await build({
  ...common,
  entryPoints: { 'fuzz-worker': join(root, 'scripts/fuzz/fuzz-worker.ts') },
  splitting: true,
  // jpeg-js is CommonJS imported with `await import()`: bundled into a split chunk its named exports are lost
  // (`decode is not a function`), so Node's own loader imports it from OUT/node_modules.
  external: ['jpeg-js'],
  chunkNames: 'chunk-[hash]',
});
writeFileSync(join(out, 'fuzz-worker-boot.mjs'), "await import('./fuzz-worker.mjs');\n");

// Read from node_modules at run time: the WebP decoder's wasm (src/format/webp-decode.ts resolves it with
// createRequire from the bundled module, which finds OUT/node_modules first) and jpeg-js (external, above).
const require = createRequire(join(root, 'package.json'));
const jpegJs = dirname(require.resolve('jpeg-js/package.json'));
cpSync(jpegJs, join(out, 'node_modules/jpeg-js'), { recursive: true });
for (const file of ['@jsquash/webp/package.json', '@jsquash/webp/codec/dec/webp_dec.wasm']) {
  const target = join(out, 'node_modules', file);
  mkdirSync(dirname(target), { recursive: true });
  copyFileSync(require.resolve(file), target);
}
process.stdout.write(`fuzz-bundle: ${relative(process.cwd(), join(out, 'run-fuzz.mjs'))}\n`);
