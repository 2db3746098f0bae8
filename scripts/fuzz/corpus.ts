import { readdirSync, readFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { unzipSync, zipSync } from 'fflate';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');

/** The committed seed corpus (scripts/fuzz/write-seeds.ts writes it), one folder per parser. */
export const FUZZ_SEEDS = resolve(root, 'tests/fixtures/fuzz-seeds');
/** Every input that ever failed, one folder per parser, replayed by tests/fuzz/fuzz-regressions.test.ts. */
export const FUZZ_REGRESSIONS = resolve(root, 'tests/fixtures/fuzz-regressions');

/**
 * One fuzz input: the file a page names plus, for multi-file assets (an unzipped SOG, a .gltf with an external
 * buffer), the siblings its resolver serves. Single files are stored as themselves; sets as a `.bundle.zip`.
 */
export interface FileSet {
  readonly main: string;
  readonly files: Map<string, Uint8Array>;
}

/** The document a bundle's reader opens first: its one .gltf or meta.json. */
const isMain = (name: string): boolean => name.endsWith('.gltf') || name === 'meta.json';

export function fileSetFromBytes(name: string, bytes: Uint8Array): FileSet {
  if (!name.endsWith('.bundle.zip')) return { main: name, files: new Map([[name, bytes]]) };
  const files = new Map(Object.entries(unzipSync(bytes)));
  const main = [...files.keys()].find(isMain);
  if (!main) throw new Error(`fuzz bundle ${name} has no .gltf or meta.json`);
  return { main, files };
}

/** The bytes a regression case is stored as: the file itself, or a stored (level 0) zip of the set. */
export function fileSetToBytes(set: FileSet): { bytes: Uint8Array; extension: string } {
  if (set.files.size === 1) return { bytes: set.files.get(set.main)!, extension: '.bin' };
  return { bytes: zipSync(Object.fromEntries(set.files), { level: 0 }), extension: '.bundle.zip' };
}

export interface Seed {
  readonly name: string;
  readonly set: FileSet;
}

/** A parser's seeds, in name order (so the corpus's index in an input's recipe is stable). */
export function loadSeeds(parser: string): Seed[] {
  const dir = resolve(FUZZ_SEEDS, parser);
  return readdirSync(dir)
    .sort()
    .map((name) => ({ name, set: fileSetFromBytes(name, new Uint8Array(readFileSync(resolve(dir, name)))) }));
}
