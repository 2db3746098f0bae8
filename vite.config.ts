// Vite config for the demo dev server (`npm start`) and the library build (`npm run build`).
// Vitest has its own vitest.config.ts; the browser-test harness (tests/browser/harness.ts) merges this
// file into its programmatic dev server, so nothing here may fix a port or turn on HMR-only behaviour
// that the tests rely on being off (the harness overrides server.host/port/hmr/watch itself).
import { resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const root = fileURLToPath(new URL('.', import.meta.url));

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
  },
  build: {
    // Top-level await (src/gpu/shader-sources.ts) and class fields need ES2022.
    target: 'es2022',
    outDir: 'dist',
    emptyOutDir: true,
    copyPublicDir: false,
    sourcemap: true,
    // Readable output; consumers minify in their own bundlers.
    minify: false,
    lib: {
      // The DOM-free core and the element (which registers <relight-viewer> on import); shared code is a chunk.
      entry: { 'relight-viewer': resolve(root, 'src/index.ts'), 'relight-viewer-element': resolve(root, 'src/ui/index.ts') },
      formats: ['es'],
      fileName: (_format, name) => `${name}.js`,
    },
  },
}));
