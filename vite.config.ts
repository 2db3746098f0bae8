// Vite config for the demo dev server (`npm start`) and the library build (`npm run build`).
// Vitest has its own vitest.config.ts; the browser-test harness (tests/browser/harness.ts) merges this
// file into its programmatic dev server, so nothing here may fix a port or turn on HMR-only behaviour
// that the tests rely on being off (the harness overrides server.host/port/hmr/watch itself).
import { readdirSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { defineConfig, type Plugin } from 'vite';

const root = fileURLToPath(new URL('.', import.meta.url));

/**
 * Library build only: the shaders inlined without their comments and indentation (about half their bytes; WGSL has
 * no string literals and no block comments here, so `//` always starts a comment). Lines are kept for `#include`.
 */
function minifiedWgsl(): Plugin {
  return {
    name: 'relight-minified-wgsl',
    apply: 'build',
    enforce: 'pre',
    load(id) {
      const [file, query] = id.split('?');
      if (!file.endsWith('.wgsl') || query !== 'raw') return null;
      const text = readFileSync(file, 'utf8')
        .split('\n')
        .map((line) => line.replace(/\/\/.*$/, '').trim())
        .filter((line) => line !== '')
        .join('\n');
      return `export default ${JSON.stringify(text)};`;
    },
  };
}

/** Library build only: the bundled panoramas (public/hdri) as dist/hdri/, where the element's default hdriBase points. */
function bundledHdris(): Plugin {
  const dir = resolve(root, 'public/hdri');
  return {
    name: 'relight-bundled-hdris',
    apply: 'build',
    generateBundle() {
      for (const name of readdirSync(dir)) {
        if (name.endsWith('.hdr') || name === 'ATTRIBUTION.md')
          this.emitFile({ type: 'asset', fileName: `hdri/${name}`, source: readFileSync(resolve(dir, name)) });
      }
    },
  };
}

export default defineConfig(({ command }) => ({
  root,
  // Relative asset URLs in the library build, so `new URL('assets/loader-worker-*.js', import.meta.url)`
  // finds the worker next to relight-viewer.js wherever dist/ is hosted (a CDN path, a sub-folder).
  base: command === 'build' ? './' : '/',
  // public/ (generated scenes, HDRIs) is served by the dev server but is not part of the library.
  publicDir: 'public',
  // Multi-page: an unknown path (a scene that was not generated) is a 404, not index.html.
  appType: 'mpa',
  server: {
    host: '127.0.0.1',
    port: 5173,
  },
  preview: {
    host: '127.0.0.1',
  },
  // The loader worker is a module worker (`new Worker(new URL('./loader-worker.ts', import.meta.url),
  // { type: 'module' })`): bundle it as ESM, in its own chunk.
  worker: {
    format: 'es',
    plugins: () => [minifiedWgsl()],
  },
  plugins: [minifiedWgsl(), bundledHdris()],
  build: {
    // Shops' bundlers may target ES2020: no top-level await anywhere (class fields are lowered).
    target: 'es2020',
    outDir: 'dist',
    emptyOutDir: true,
    copyPublicDir: false,
    sourcemap: true,
    // Minified, so the element served as it is from a CDN is small; the source maps keep it debuggable. Vite leaves
    // the whitespace of ES libraries by default; the annotations (/* @__PURE__ */) are kept either way.
    minify: true,
    rolldownOptions: { output: { minify: { codegen: { removeWhitespace: true } } } },
    lib: {
      // The DOM-free core and the element (which registers <relight-viewer> on import); shared code is a chunk.
      entry: {
        'relight-viewer': resolve(root, 'src/index.ts'),
        'relight-viewer-element': resolve(root, 'src/ui/index.ts'),
      },
      formats: ['es'],
      fileName: (_format, name) => `${name}.js`,
    },
  },
}));
