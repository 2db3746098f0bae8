// A memory probe: a script that measures one load in a fresh Node process and prints its figures as JSON, bundled
// by esbuild. Shared by the formats bench (ours against the peers) and the loader bench (every format's peak).
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build } from 'esbuild';

/** Runs the bundled probe once, in a new process with `--expose-gc`, and parses what it prints. */
export type RunProbe = <R>(args: readonly string[]) => R;

/**
 * Bundles `entry` under node_modules/.cache (so that the packages left external resolve: the WebP decoder finds its
 * WebAssembly), hands `use` a runner for it, and removes the bundle afterwards.
 */
export async function withMemoryProbe<T>(root: string, entry: URL, use: (run: RunProbe) => Promise<T> | T): Promise<T> {
  const cache = join(root, 'node_modules/.cache');
  mkdirSync(cache, { recursive: true });
  const dir = mkdtempSync(join(cache, 'relight-memory-probe-'));
  try {
    const script = join(dir, 'probe.mjs');
    await build({
      entryPoints: [fileURLToPath(entry)],
      bundle: true,
      platform: 'node',
      format: 'esm',
      packages: 'external',
      outfile: script,
      logLevel: 'warning',
    });
    const run: RunProbe = (args) =>
      JSON.parse(execFileSync(process.execPath, ['--expose-gc', script, ...args], { encoding: 'utf8', cwd: root }));
    return await use(run);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
