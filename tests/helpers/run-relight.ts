// Runs the `relight` CLI (bin/relight.mjs) as a child process, as a user would, for the CLI tests.
import { execFile } from 'node:child_process';
import { join, resolve } from 'node:path';

export const REPO = resolve(import.meta.dirname, '../..');

export interface RelightRun {
  readonly code: number;
  readonly stdout: string;
  readonly stderr: string;
}

export function relight(...args: string[]): Promise<RelightRun> {
  return new Promise((done) => {
    execFile(
      process.execPath,
      [join(REPO, 'bin/relight.mjs'), ...args],
      { cwd: REPO, maxBuffer: 1 << 24 },
      (error, stdout, stderr) => {
        done({ code: error ? (typeof error.code === 'number' ? error.code : 1) : 0, stdout, stderr });
      },
    );
  });
}
