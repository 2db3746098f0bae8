import { readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';

// Protects the one-way layering of docs/ARCHITECTURE.md ("Layers"): ui → viewer → render / ibl / loader →
// gpu / format / util, with cli above everything but ui and Node-only code (src/node) below viewer, imported
// only by the CLI; ibl's float64 verification (src/ibl/verification) is a room of its own that only the CLI may
// import, so it never ships in the element. A room may import only the rooms listed for it; a new folder under
// src/ must be placed here.

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const SRC = join(ROOT, 'src');

/** Rooms: a folder directly under src/, or a module at src/'s top level by its name. */
type Room =
  | 'ui'
  | 'viewer'
  | 'cli'
  | 'index'
  | 'render'
  | 'ibl'
  | 'ibl/verification'
  | 'loader'
  | 'node'
  | 'gpu'
  | 'format'
  | 'util'
  | 'errors';

/** Folders below a room that are rooms of their own. */
const SUBROOMS: readonly Room[] = ['ibl/verification'];

const BASE: readonly Room[] = ['format', 'util', 'errors'];
const ALLOWED: Readonly<Record<Room, readonly Room[]>> = {
  ui: ['viewer'],
  cli: ['viewer', 'render', 'ibl', 'ibl/verification', 'loader', 'node', 'gpu', ...BASE],
  // The library's public entry: the DOM-free core, no element, no Node-only code.
  index: ['viewer', 'render', 'ibl', 'loader', 'gpu', ...BASE],
  viewer: ['render', 'ibl', 'loader', 'gpu', ...BASE],
  // render draws loaded scenes under built environments; ibl and loader know nothing of each other or of render.
  render: ['ibl', 'loader', 'gpu', ...BASE],
  ibl: ['gpu', ...BASE],
  'ibl/verification': ['ibl', 'gpu', ...BASE],
  loader: ['gpu', ...BASE],
  node: ['render', 'ibl', 'loader', 'gpu', ...BASE],
  gpu: [...BASE],
  format: ['util', 'errors'],
  util: ['errors'],
  errors: [],
};

/**
 * Imports that leave src/ for a file outside it and shaders/ (the package ships those two, not scripts/ or tests/).
 * dawn-node's reach into scripts/ goes when issue 16 moves Node's GPU set-up to src/node/.
 */
const OUTSIDE_SRC_ALLOWED = new Set<string>();

function sourceFiles(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const full = join(dir, name);
    if (statSync(full).isDirectory()) return sourceFiles(full);
    return /\.(ts|mts|mjs|js)$/.test(name) && !name.endsWith('.d.ts') ? [full] : [];
  });
}

/** Module specifiers of a file: static imports and re-exports (type-only included), dynamic imports, worker URLs. */
function importSpecifiers(text: string): string[] {
  const patterns = [
    /^[ \t]*(?:import|export)\s[^;'"`]*?\bfrom\s*['"]([^'"]+)['"]/gm,
    /^[ \t]*import\s*['"]([^'"]+)['"]/gm,
    /\bimport\(\s*['"]([^'"]+)['"]\s*\)/g,
    /\bnew URL\(\s*['"](\.{1,2}\/[^'"]+)['"]\s*,\s*import\.meta\.url/g,
    /\bimport\.meta\.glob\(\s*['"]([^'"]+)['"]/g,
  ];
  return patterns.flatMap((p) => [...text.matchAll(p)].map((m) => m[1]));
}

const posix = (p: string): string => p.split(sep).join('/');

function roomOf(file: string): Room {
  const path = posix(relative(SRC, file));
  const sub = SUBROOMS.find((r) => path.startsWith(`${r}/`));
  if (sub) return sub;
  const [first, ...rest] = path.split('/');
  const room = rest.length === 0 ? first.replace(/\.[^.]+$/, '') : first;
  if (!(room in ALLOWED))
    throw new Error(`src/${posix(relative(SRC, file))} is in room '${room}', which the layer table does not place`);
  return room as Room;
}

interface Edge {
  readonly from: string;
  readonly to: string;
}

/** Every relative import of every module under src/, resolved to a path relative to the repository. */
function importEdges(): Edge[] {
  return sourceFiles(SRC).flatMap((file) =>
    importSpecifiers(readFileSync(file, 'utf8'))
      .filter((s) => s.startsWith('.'))
      .map((s) => ({ from: posix(relative(ROOT, file)), to: posix(relative(ROOT, resolve(dirname(file), s))) })),
  );
}

/** Strongly connected components with more than one module (or a module importing itself). */
function importCycles(edges: readonly Edge[]): string[][] {
  const next = new Map<string, string[]>();
  for (const { from, to } of edges) next.set(from, [...(next.get(from) ?? []), to]);
  const index = new Map<string, number>();
  const low = new Map<string, number>();
  const stack: string[] = [];
  const onStack = new Set<string>();
  const cycles: string[][] = [];
  const visit = (v: string): void => {
    index.set(v, index.size);
    low.set(v, index.get(v)!);
    stack.push(v);
    onStack.add(v);
    for (const w of next.get(v) ?? []) {
      if (!index.has(w)) {
        visit(w);
        low.set(v, Math.min(low.get(v)!, low.get(w)!));
      } else if (onStack.has(w)) {
        low.set(v, Math.min(low.get(v)!, index.get(w)!));
      }
    }
    if (low.get(v) === index.get(v)) {
      const component: string[] = [];
      let w: string;
      do {
        w = stack.pop()!;
        onStack.delete(w);
        component.push(w);
      } while (w !== v);
      if (component.length > 1 || (next.get(v) ?? []).includes(v)) cycles.push(component.sort());
    }
  };
  for (const v of next.keys()) if (!index.has(v)) visit(v);
  return cycles;
}

describe('src layers', () => {
  const edges = importEdges();

  it('finds the imports it checks (multi-line, type-only, dynamic, worker URLs)', () => {
    expect(
      importSpecifiers(`import {\n  a,\n  type B,\n} from './x.ts';\nexport type { C } from '../y.ts';\n`),
    ).toEqual(['./x.ts', '../y.ts']);
    expect(
      importSpecifiers(`const m = await import('./z.ts');\nnew Worker(new URL('./w.ts', import.meta.url));`),
    ).toEqual(['./z.ts', './w.ts']);
    expect(importSpecifiers(`export const NAME = 'from';\nconst s = "import x from 'nope'";`)).toEqual([]);
    expect(edges.length).toBeGreaterThan(300);
  });

  it('every relative import names a file that exists', () => {
    const missing = edges
      .filter((e) => !statSafe(join(ROOT, e.to)) && !e.to.includes('*'))
      .map((e) => `${e.from} -> ${e.to}`);
    expect(missing).toEqual([]);
  });

  it('src imports nothing outside src/ but the shaders it inlines', () => {
    const outside = edges
      .filter((e) => !e.to.startsWith('src/') && !e.to.startsWith('shaders/'))
      .map((e) => `${e.from} -> ${e.to}`)
      .filter((e) => !OUTSIDE_SRC_ALLOWED.has(e));
    expect(outside).toEqual([]);
  });

  it('no room imports one above it or beside it that the layer table does not allow', () => {
    const upward = edges
      .filter((e) => e.to.startsWith('src/'))
      .filter((e) => {
        const from = roomOf(join(ROOT, e.from));
        const to = roomOf(join(ROOT, e.to));
        return from !== to && !ALLOWED[from].includes(to);
      })
      .map((e) => `${e.from} -> ${e.to}`);
    expect(upward).toEqual([]);
  });

  it('ui reaches the viewer only through its public API (src/viewer/index.ts)', () => {
    const inner = edges
      .filter((e) => e.from.startsWith('src/ui/') && e.to.startsWith('src/viewer/') && e.to !== 'src/viewer/index.ts')
      .map((e) => `${e.from} -> ${e.to}`);
    expect(inner).toEqual([]);
  });

  it('src has no import cycle (type-only imports included)', () => {
    expect(
      importCycles([
        { from: 'a', to: 'b' },
        { from: 'b', to: 'a' },
        { from: 'b', to: 'c' },
      ]),
    ).toEqual([['a', 'b']]);
    expect(importCycles(edges.filter((e) => e.to.startsWith('src/')))).toEqual([]);
  });
});

function statSafe(path: string): boolean {
  try {
    statSync(path);
    return true;
  } catch {
    return false;
  }
}
