import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';

/**
 * The tree is as the formatter writes it and passes the linter (biome.json: 2-space indent, single quotes, lines of at
 * most 120 columns; unused code, `any` and loose equality refused). `npm run format` rewrites, `npm run lint` checks.
 */
const ROOT = join(import.meta.dirname, '../..');
const BIOME = join(ROOT, 'node_modules/@biomejs/biome/bin/biome');

describe('format and lint (Biome)', () => {
  it('biome ci finds nothing to change', () => {
    const r = spawnSync(process.execPath, [BIOME, 'ci', '--reporter=summary', '.'], { cwd: ROOT, encoding: 'utf8' });
    expect(r.status, `${r.stdout}\n${r.stderr}`.slice(-4000)).toBe(0);
  }, 120_000);
});
