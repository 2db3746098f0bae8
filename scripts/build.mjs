#!/usr/bin/env node
// `npm run build` (and `npm pack`, through prepack): the package's dist/ —
//   - the library (vite.config.ts): minified ES2020 modules, the DOM-free core `relight-viewer.js`, the element
//     `relight-viewer-element.js` that registers <relight-viewer>, shared chunks, the loader worker as its own chunk
//     under assets/, and the bundled panoramas in hdri/;
//   - the type declarations under types/ (tsconfig.build.json), whose entries reference @webgpu/types;
//   - the CLI, cli/relight.js (esbuild, Node ESM), which bin/relight.mjs runs where there are no sources;
// then the gzipped size of each bundle and of what the element loads before its first frame.
import { spawnSync } from 'node:child_process';
import { readFileSync, rmSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build } from 'esbuild';
import { bundleSizes, kib } from './bundle-sizes.mjs';
import { inlineShaders } from './inline-shaders.mjs';

const root = dirname(dirname(fileURLToPath(import.meta.url)));
const dist = join(root, 'dist');
const bin = (name) => join(root, 'node_modules', '.bin', name);
const run = (cmd, args, env = process.env) => {
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit', env });
  if (r.status !== 0) process.exit(r.status ?? 1);
};

// Always a production build: Vite derives import.meta.env.DEV from NODE_ENV, and a caller's NODE_ENV=test (npm pack
// run from Vitest) would otherwise ship the dev-server paths (src/ui/bundled-assets.ts).
run(bin('vite'), ['build'], { ...process.env, NODE_ENV: 'production' });

// Declarations. The entries name @webgpu/types (a peer dependency) so a consumer's tsc knows GPUDevice & co.
// without adding it to its own `types`.
rmSync(join(dist, 'types'), { recursive: true, force: true });
// The repo's TypeScript by path: node_modules/.bin/tsc may be the consumer test's typescript-5 alias instead.
run(process.execPath, [join(root, 'node_modules', 'typescript', 'bin', 'tsc'), '-p', 'tsconfig.build.json']);
for (const entry of ['index.d.ts', 'ui/index.d.ts']) {
  const file = join(dist, 'types', entry);
  writeFileSync(file, `/// <reference types="@webgpu/types" />\n${readFileSync(file, 'utf8')}`);
}

// The CLI. Runtime dependencies stay imports (they are the package's dependencies; @jsquash/webp finds its wasm
// through them); `webgpu` is an optional peer that src/cli/dawn.ts imports when a GPU command runs, so with
// splitting it stays in its own chunk and `relight inspect` loads without it. Chunks sit beside the entry, where
// src/cli/convert.ts looks for ../hdri. The shaders are inlined (scripts/inline-shaders.mjs).
rmSync(join(dist, 'cli'), { recursive: true, force: true });
await build({
  entryPoints: { relight: join(root, 'src/cli/relight.ts') },
  outdir: join(dist, 'cli'),
  chunkNames: '[name]-[hash]',
  bundle: true,
  splitting: true,
  platform: 'node',
  format: 'esm',
  target: 'node20',
  packages: 'external',
  plugins: [inlineShaders(root)],
  logLevel: 'warning',
});

const sizes = bundleSizes(dist, { skip: (f) => f.startsWith('cli/') });
process.stdout.write('\nbundle sizes (gzip -9):\n');
for (const r of sizes.files)
  process.stdout.write(`  ${r.file.padEnd(48)} ${kib(r.raw).padStart(10)}  gzip ${kib(r.gzip).padStart(9)}\n`);
const parts = sizes.firstFrame.map((f) => `${f.file.replace(/-[\w-]{8}\.js$/, '')} ${kib(f.gzip)}`).join(' + ');
process.stdout.write(
  `element before its first frame: ${kib(sizes.firstFrameGzip)} gzip (${parts}); loaded on demand: ${sizes.lazy.map((f) => f.file).join(', ') || 'none'}\n`,
);
