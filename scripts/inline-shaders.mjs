// An esbuild plugin that inlines shaders/**/*.wgsl into src/gpu/shader-sources.ts as Vite's glob would, so a bundle
// made by esbuild (the CLI in dist/cli, the GPU machine's benchmarks) reads no shader files at run time.
import { readdirSync, readFileSync } from 'node:fs';
import { join, relative } from 'node:path';

const SHADERS_GLOB = "import.meta.glob('../../shaders/**/*.wgsl', { query: '?raw', import: 'default', eager: true })";

/** @param {string} root the repository root */
export function inlineShaders(root) {
  return {
    name: 'relight-inline-shaders',
    setup(build) {
      build.onLoad({ filter: /[\\/]src[\\/]gpu[\\/]shader-sources\.ts$/ }, (args) => {
        const text = readFileSync(args.path, 'utf8');
        // Fails loudly rather than shipping a bundle that looks for files, should the glob change.
        if (!text.includes(SHADERS_GLOB))
          throw new Error(`${args.path}: the shader glob changed; update scripts/inline-shaders.mjs`);
        const shaders = {};
        const walk = (dir) => {
          for (const e of readdirSync(dir, { withFileTypes: true })) {
            const p = join(dir, e.name);
            if (e.isDirectory()) walk(p);
            else if (e.name.endsWith('.wgsl'))
              shaders[`../../${relative(root, p).split('\\').join('/')}`] = readFileSync(p, 'utf8');
          }
        };
        walk(join(root, 'shaders'));
        return { contents: text.replace(SHADERS_GLOB, JSON.stringify(shaders)), loader: 'ts' };
      });
    },
  };
}
