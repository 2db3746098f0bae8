import { defineConfig } from 'vitest/config';
import { gpuEnv } from './src/node/gpu-env.ts';

// Dawn (tests/gpu) needs LD_LIBRARY_PATH / VK_ICD_FILENAMES in the env of the
// worker *processes*; glibc reads LD_LIBRARY_PATH only at process start.
// scripts/test.mjs already sets them for `npm test`; applying them here as well
// makes a bare `npx vitest` work, since the 'forks' pool copies process.env
// into each worker it spawns. gpuEnv() returns nothing that is already set.
Object.assign(process.env, gpuEnv());

// Three groups, run one after the other (sequence.groupOrder):
//   unit    – everything outside tests/browser/ and tests/package/, in parallel
//             (<= 2 workers; the CI box has 2 cores and SwiftShader is itself
//             multi-threaded).
//   browser – tests/browser/**: each file launches a headless Chromium and a
//             Vite dev server, so run one file at a time, after the unit group.
//   package – tests/package/**: npm pack, offline installs into fresh projects,
//             their builds and a Chromium, alone at the end (minutes, not seconds).
export default defineConfig({
  test: {
    pool: 'forks',
    testTimeout: 30_000,
    hookTimeout: 30_000,
    maxWorkers: 2,
    projects: [
      {
        extends: true,
        test: {
          name: 'unit',
          include: ['tests/**/*.test.ts'],
          exclude: ['tests/browser/**', 'tests/package/**', '**/node_modules/**'],
          sequence: { groupOrder: 0 },
        },
      },
      {
        extends: true,
        test: {
          name: 'browser',
          include: ['tests/browser/**/*.test.ts'],
          testTimeout: 60_000,
          hookTimeout: 60_000,
          maxWorkers: 1,
          fileParallelism: false,
          sequence: { groupOrder: 1 },
        },
      },
      {
        extends: true,
        test: {
          name: 'package',
          include: ['tests/package/**/*.test.ts'],
          testTimeout: 240_000,
          hookTimeout: 240_000,
          maxWorkers: 1,
          fileParallelism: false,
          sequence: { groupOrder: 2 },
        },
      },
    ],
  },
});
