#!/usr/bin/env node
// `npm test` -> this script. Runs the whole vitest suite (unit, Dawn GPU and
// headless-Chromium browser tests) with the environment they need, and ends
// with ONE summary line, always the last line of output:
//
//     N passed, N failed[, N skipped]
//
// Extra args go to vitest: `npm test -- tests/loader`, `npm test -- -t parser`.
// Exit status is non-zero if any test failed or vitest itself failed.
//
// Steps:
//   1. scripts/ensure-chromium.mjs: find Chromium (installing Debian's
//      `chromium` when root on Debian/Ubuntu), export CHROMIUM_PATH. If that
//      is impossible we still run vitest: unit tests still report, and the
//      GPU/browser tests fail with the same one-sentence fix.
//   2. scripts/gpu-env.mjs: LD_LIBRARY_PATH / VK_ICD_FILENAMES for Dawn,
//      which must be in the vitest process's env from its start.
//   3. vitest run, default reporter for humans + JSON reporter to
//      test-results/vitest.json for the summary counts.
// Type checking is a separate step (`npm run typecheck`).

import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ensureChromium } from './ensure-chromium.mjs';
import { gpuEnvInfo } from './gpu-env.mjs';

const root = dirname(dirname(fileURLToPath(import.meta.url)));
const log = (m) => process.stdout.write(`${m}\n`);

// 1. Chromium
try {
  const chromium = ensureChromium({ log });
  log(`test: Chromium ${chromium}`);
} catch (e) {
  log(`test: WARNING: ${e instanceof Error ? e.message : String(e)} (browser tests will fail)`);
}

// 2. Dawn's Vulkan environment
const gpu = gpuEnvInfo();
log(`test: GPU env ${gpu.summary}${gpu.ok ? '' : ` -- ${gpu.problem} (GPU tests will fail)`}`);
const env = { ...process.env, ...gpu.additions };

// 3. vitest
const vitestBin = join(root, 'node_modules', 'vitest', 'vitest.mjs');
if (!existsSync(vitestBin)) {
  log('test: vitest is not installed: run `npm ci` (or `npm install`) first.');
  log('0 passed, 1 failed');
  process.exit(1);
}
// test-results/ is git-ignored; the JSON stays there for tools to read.
const jsonFile = join(root, 'test-results', 'vitest.json');
mkdirSync(dirname(jsonFile), { recursive: true });
rmSync(jsonFile, { force: true });
const args = [
  vitestBin,
  'run',
  '--reporter=default',
  '--reporter=json',
  `--outputFile.json=${jsonFile}`,
  ...process.argv.slice(2),
];

const child = spawn(process.execPath, args, { cwd: root, env, stdio: ['ignore', 'inherit', 'inherit'] });
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => child.kill(sig));
const code = await new Promise((resolve) => {
  child.on('error', (e) => {
    log(`test: could not start vitest: ${e.message}`);
    resolve(1);
  });
  child.on('close', (c, signal) => resolve(c ?? (signal ? 1 : 0)));
});

let passed = 0;
let failed = 0;
let skipped = 0;
let failedFiles = 0;
try {
  const report = JSON.parse(readFileSync(jsonFile, 'utf8'));
  passed = report.numPassedTests ?? 0;
  failed = report.numFailedTests ?? 0;
  skipped = (report.numPendingTests ?? 0) + (report.numTodoTests ?? 0);
  // A file that fails without a failing test (syntax error, throwing import,
  // failing beforeAll: vitest then reports its tests as skipped) counts its
  // unrun tests as failed, or as one failure if it has none.
  for (const f of report.testResults ?? []) {
    const results = f.assertionResults ?? [];
    if (f.status !== 'failed' || results.some((a) => a.status === 'failed')) continue;
    const unrun = results.filter((a) => a.status !== 'passed').length;
    failedFiles += Math.max(1, unrun);
    skipped -= unrun;
  }
} catch {
  log(`test: vitest wrote no JSON report (exit code ${code}).`);
}

failed += failedFiles;
// vitest failed for a reason not tied to a test (unhandled error, no test
// files matched, crash): never print "0 failed" next to a failing exit code.
if (code !== 0 && failed === 0) {
  log(`test: vitest exited with code ${code} without a failing test (see its output above); counting it as 1 failure.`);
  failed = 1;
}

log(`${passed} passed, ${failed} failed${skipped > 0 ? `, ${skipped} skipped` : ''}`);
process.exitCode = failed > 0 || code !== 0 ? 1 : 0;
