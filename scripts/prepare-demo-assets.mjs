#!/usr/bin/env node
// `npm start` runs this first (the "prestart" script): makes sure the demo's generated Ref-Gaussian scenes (spheres,
// chrome-sphere, product) exist in public/scenes/, running `node --import tsx scripts/generate-scenes.ts` only if one
// of them is missing (~2 s). public/scenes/*.ply is git-ignored. Everything else the demo offers is committed: the
// guitar capture (public/captures/guitar.spz), the panoramas and their thumbnails (public/hdri/).
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = dirname(dirname(fileURLToPath(import.meta.url)));
const scenesDir = join(root, 'public', 'scenes');
const GENERATED = ['spheres.ply', 'chrome-sphere.ply', 'product.ply'];
const log = (m) => process.stdout.write(`prepare-demo-assets: ${m}\n`);

mkdirSync(scenesDir, { recursive: true });

const missing = GENERATED.filter((f) => !existsSync(join(scenesDir, f)));
if (missing.length > 0) {
  log(`generating scenes (missing: ${missing.join(', ')})`);
  const r = spawnSync(process.execPath, ['--import', 'tsx', join(root, 'scripts', 'generate-scenes.ts')], {
    cwd: root,
    stdio: 'inherit',
  });
  if (r.status !== 0) {
    log(`scene generator failed (${r.error?.message ?? `exit code ${r.status}`})`);
    process.exit(1);
  }
} else {
  log('generated scenes present');
}
