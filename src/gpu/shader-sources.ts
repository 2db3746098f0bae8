import type { ShaderSources } from './wgsl-compose.ts';

/**
 * Every file under shaders/, keyed by its path below shaders/ ("common/quaternion.wgsl").
 * Under Vite (dev server, library build, Vitest) the files are inlined at build time; under plain Node
 * (tsx: the CLI and benchmarks) they are read from disk next to this package.
 */
async function loadSources(): Promise<ShaderSources> {
  let globbed: Record<string, string> | null = null;
  try {
    globbed = import.meta.glob('../../shaders/**/*.wgsl', { query: '?raw', import: 'default', eager: true }) as Record<string, string>;
  } catch {
    globbed = null; // not running under Vite
  }
  if (globbed) {
    return Object.fromEntries(Object.entries(globbed).map(([path, text]) => [path.replace(/^.*?shaders\//, ''), text]));
  }
  const fsName = 'node:fs';
  const pathName = 'node:path';
  const urlName = 'node:url';
  const fs = (await import(/* @vite-ignore */ fsName)) as typeof import('node:fs');
  const path = (await import(/* @vite-ignore */ pathName)) as typeof import('node:path');
  const url = (await import(/* @vite-ignore */ urlName)) as typeof import('node:url');
  const root = path.resolve(path.dirname(url.fileURLToPath(import.meta.url)), '../../shaders');
  const out: Record<string, string> = {};
  const walk = (dir: string): void => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      const full = path.join(dir, entry.name);
      if (entry.isDirectory()) walk(full);
      else if (entry.name.endsWith('.wgsl')) out[path.relative(root, full).split(path.sep).join('/')] = fs.readFileSync(full, 'utf8');
    }
  };
  walk(root);
  return out;
}

export const SHADER_SOURCES: ShaderSources = await loadSources();
