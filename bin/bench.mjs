#!/usr/bin/env node
// `npm run bench`: runs bench/run.ts through tsx. The GPU parts (ibl, render) use Dawn, which needs
// LD_LIBRARY_PATH / VK_ICD_FILENAMES from process start (see src/node/gpu-env.ts): when some are missing, run again
// as a child with them set, as bin/relight.mjs does.
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { register } from 'tsx/esm/api';

register();
const { gpuEnv } = await import('../src/node/gpu-env.ts');
const missing = gpuEnv();
if (Object.keys(missing).length > 0 && !process.env.RELIGHT_GPU_ENV_APPLIED) {
  const child = spawnSync(
    process.execPath,
    [...process.execArgv, fileURLToPath(import.meta.url), ...process.argv.slice(2)],
    {
      stdio: 'inherit',
      env: { ...process.env, ...missing, RELIGHT_GPU_ENV_APPLIED: '1' },
    },
  );
  process.exitCode = child.status ?? 1;
} else {
  await import('../bench/run.ts');
}
