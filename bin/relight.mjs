#!/usr/bin/env node
// The `relight` command. In a checkout it runs the TypeScript sources through tsx (a devDependency), so tests and
// benches need no build step; installed from the package (no src/) it runs the bundle `npm run build` made,
// dist/cli/relight.js. Commands that use the GPU (Dawn) need LD_LIBRARY_PATH / VK_ICD_FILENAMES from process start
// (glibc reads LD_LIBRARY_PATH only then): when gpu-env says some are missing, run again as a child with them set.
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

async function loadCli() {
  if (existsSync(new URL('../src/cli/relight.ts', import.meta.url))) {
    const tsx = await import('tsx/esm/api').catch(() => null);
    if (tsx) {
      tsx.register();
      return import('../src/cli/relight.ts');
    }
  }
  return import('../dist/cli/relight.js');
}

const args = process.argv.slice(2);
const { main, gpuEnv } = await loadCli();
const GPU_COMMANDS = new Set(['ibl-report', 'render', 'convert']);
const missing = GPU_COMMANDS.has(args[0]) ? gpuEnv() : {};
if (Object.keys(missing).length > 0 && !process.env.RELIGHT_GPU_ENV_APPLIED) {
  const child = spawnSync(process.execPath, [...process.execArgv, fileURLToPath(import.meta.url), ...args], {
    stdio: 'inherit',
    env: { ...process.env, ...missing, RELIGHT_GPU_ENV_APPLIED: '1' },
  });
  process.exitCode = child.status ?? 1;
} else {
  process.exitCode = await main(args);
}
