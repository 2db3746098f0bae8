import type { ShaderSources } from './wgsl-compose.ts';

/**
 * Every file under shaders/, keyed by its path below shaders/ ("common/quaternion.wgsl").
 * Under Vite (dev server, library build, Vitest) the files are inlined at build time, and the packaged CLI's esbuild
 * build inlines them the same way (scripts/build.mjs); under plain Node (tsx: the CLI and benchmarks in a checkout)
 * they are read from disk next to this package. Synchronous either way: a top-level await here would reach every
 * chunk that imports the shaders, and consumers that build for ES2020 cannot take one.
 */
function loadSources(): ShaderSources {
  let globbed: Record<string, string> | null = null;
  try {
    globbed = import.meta.glob('../../shaders/**/*.wgsl', { query: '?raw', import: 'default', eager: true }) as Record<
      string,
      string
    >;
  } catch {
    globbed = null; // not running under Vite
  }
  if (globbed) {
    return Object.fromEntries(Object.entries(globbed).map(([path, text]) => [path.replace(/^.*?shaders\//, ''), text]));
  }
  return readSourcesFromDisk();
}

/** Plain Node: the files under ../../shaders, read through `process.getBuiltinModule` so bundles for the web keep no node: import. */
function readSourcesFromDisk(): ShaderSources {
  if (typeof process !== 'object' || typeof process.getBuiltinModule !== 'function') {
    throw new Error(
      'shader sources: not bundled by Vite, and this runtime has no process.getBuiltinModule (Node >= 20.16)',
    );
  }
  const fs = process.getBuiltinModule('node:fs');
  const path = process.getBuiltinModule('node:path');
  const url = process.getBuiltinModule('node:url');
  const root = path.resolve(path.dirname(url.fileURLToPath(import.meta.url)), '../../shaders');
  const out: Record<string, string> = {};
  const walk = (dir: string): void => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      const full = path.join(dir, entry.name);
      if (entry.isDirectory()) walk(full);
      else if (entry.name.endsWith('.wgsl'))
        out[path.relative(root, full).split(path.sep).join('/')] = fs.readFileSync(full, 'utf8');
    }
  };
  walk(root);
  return out;
}

export const SHADER_SOURCES: ShaderSources = loadSources();
