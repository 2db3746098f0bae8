// Plain-Node entry to src/node/gpu-env.ts (Dawn's Vulkan environment) for scripts/test.mjs and
// scripts/ensure-chromium.mjs, which run before any TypeScript tooling is loaded.
//   eval "$(node scripts/gpu-env.mjs)"   prints the shell exports Dawn needs here.
import { realpathSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

// A TS-aware runner (Vitest, tsx) imports the TypeScript as is; plain Node registers tsx and imports it again (under
// another URL: Node remembers the failed one).
let gpuEnvModule;
try {
  gpuEnvModule = await import('../src/node/gpu-env.ts');
} catch (e) {
  if (e?.code !== 'ERR_UNKNOWN_FILE_EXTENSION') throw e;
  (await import('tsx/esm/api')).register();
  gpuEnvModule = await import('../src/node/gpu-env.ts?tsx');
}
export const { gpuEnv, gpuEnvInfo, chromiumLibDirCandidates, findChromiumSwiftShader } = gpuEnvModule;

// Guarded by the file name too: bundled into another script, import.meta.url is that script's.
if (
  process.argv[1] &&
  process.argv[1].endsWith('gpu-env.mjs') &&
  realpathSync(process.argv[1]) === realpathSync(fileURLToPath(import.meta.url))
) {
  const info = gpuEnvInfo();
  for (const [k, v] of Object.entries(info.additions))
    process.stdout.write(`export ${k}='${v.replaceAll("'", "'\\''")}'\n`);
  process.stderr.write(`# gpu-env: ${info.summary}\n`);
  if (!info.ok) {
    process.stderr.write(`${info.problem}\n`);
    process.exitCode = 1;
  }
}
