#!/usr/bin/env node
// `npm start` runs this first (the "prestart" script): makes sure the demo's scenes exist in public/scenes/.
//
//   - the generated Ref-Gaussian scenes (spheres, chrome-sphere, product): generated with
//     `node --import tsx scripts/generate-scenes.ts` only if one of them is missing (~2 s);
//   - guitar.ply, a real 3DGS capture: copied from tests/fixtures/scenes/guitar.ply when the target is missing.
//
// public/scenes/*.ply is git-ignored. Never fails because the optional guitar is unavailable.
import { spawnSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, renameSync, rmSync } from 'node:fs';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = dirname(dirname(fileURLToPath(import.meta.url)));
const scenesDir = join(root, 'public', 'scenes');
const GENERATED = ['spheres.ply', 'chrome-sphere.ply', 'product.ply'];
const GUITAR_SOURCE = join(root, 'tests', 'fixtures', 'scenes', 'guitar.ply');
const GUITAR_TARGET = join(scenesDir, 'guitar.ply');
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

if (existsSync(GUITAR_TARGET)) {
  log('guitar.ply present');
} else if (existsSync(GUITAR_SOURCE)) {
  // Copy to a temp name first so an interrupted copy never leaves a truncated guitar.ply behind.
  const tmp = `${GUITAR_TARGET}.${process.pid}.tmp`;
  try {
    copyFileSync(GUITAR_SOURCE, tmp);
    renameSync(tmp, GUITAR_TARGET);
    log(`copied ${relative(root, GUITAR_SOURCE)} -> ${relative(root, GUITAR_TARGET)}`);
  } catch (e) {
    rmSync(tmp, { force: true });
    log(`could not copy guitar.ply (${e instanceof Error ? e.message : String(e)}); the demo lists it as unavailable`);
  }
} else {
  log(`${relative(root, GUITAR_SOURCE)} not found; skipping guitar.ply`);
}
