#!/usr/bin/env node
// The `relight` command. Runs the TypeScript sources through tsx, so a checkout needs no build step.
// Commands that use the GPU (Dawn) need LD_LIBRARY_PATH / VK_ICD_FILENAMES from process start (glibc reads
// LD_LIBRARY_PATH only then): when scripts/gpu-env.mjs says some are missing, run again as a child with them set.
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { register } from 'tsx/esm/api';
import { gpuEnv } from '../scripts/gpu-env.mjs';

const args = process.argv.slice(2);
const GPU_COMMANDS = new Set(['ibl-report', 'render', 'convert']);
const missing = GPU_COMMANDS.has(args[0]) ? gpuEnv() : {};
if (Object.keys(missing).length > 0 && !process.env.RELIGHT_GPU_ENV_APPLIED) {
  const child = spawnSync(process.execPath, [...process.execArgv, fileURLToPath(import.meta.url), ...args], {
    stdio: 'inherit',
    env: { ...process.env, ...missing, RELIGHT_GPU_ENV_APPLIED: '1' },
  });
  process.exitCode = child.status ?? 1;
} else {
  register();
  const { main } = await import('../src/cli/relight.ts');
  process.exitCode = await main(args);
}
