#!/usr/bin/env node
// `npm run build`: the library in dist/ — ES modules (the DOM-free core `relight-viewer.js`, the element
// `relight-viewer-element.js` that registers <relight-viewer>, the loader worker as its own chunk) and the type
// declarations under dist/types/ — then the gzipped size of each bundle, the element's first.
import { spawnSync } from 'node:child_process';
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';

const root = dirname(dirname(fileURLToPath(import.meta.url)));
const bin = (name) => join(root, 'node_modules', '.bin', name);
const run = (cmd, args) => {
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit' });
  if (r.status !== 0) process.exit(r.status ?? 1);
};
run(bin('vite'), ['build']);
run(bin('tsc'), ['-p', 'tsconfig.build.json']);

const dist = join(root, 'dist');
const files = [];
const walk = (dir) => {
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    if (e.isDirectory()) walk(p);
    else if (e.name.endsWith('.js')) files.push(p);
  }
};
walk(dist);
const kb = (n) => `${(n / 1024).toFixed(1)} KiB`;
const rows = files
  .map((f) => ({ file: f.slice(dist.length + 1), raw: statSync(f).size, gzip: gzipSync(readFileSync(f), { level: 9 }).length }))
  .sort((a, b) => (a.file.startsWith('relight-viewer-element') ? -1 : b.file.startsWith('relight-viewer-element') ? 1 : a.file.localeCompare(b.file)));
process.stdout.write('\nbundle sizes (gzip -9):\n');
for (const r of rows) process.stdout.write(`  ${r.file.padEnd(48)} ${kb(r.raw).padStart(10)}  gzip ${kb(r.gzip).padStart(9)}\n`);
const element = rows.find((r) => r.file === 'relight-viewer-element.js');
if (element) {
  // The element imports the shared chunks; its page cost is the element file plus the chunks it pulls in.
  const chunks = rows.filter((r) => !r.file.startsWith('relight-viewer') || r.file === 'relight-viewer-element.js');
  process.stdout.write(`element bundle: ${kb(element.gzip)} gzip (with its chunks and the worker: ${kb(chunks.reduce((s, r) => s + r.gzip, 0))})\n`);
}
