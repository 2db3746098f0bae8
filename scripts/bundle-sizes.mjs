// What the library build in dist/ weighs: every .js file raw and gzipped (-9), and the element's page cost, the files
// a page loads before its first frame: relight-viewer-element.js, the chunks it imports statically, the loader worker
// (found by its `new URL("….js", import.meta.url)`) and the worker's static imports. Dynamic imports (the SOG, glTF,
// SPZ readers) load only for such files and are listed apart. Used by scripts/build.mjs and bench/size.bench.ts.
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { gzipSync } from 'node:zlib';

const STATIC_IMPORT = /(?:^|[;}\s])(?:import|export)\s*(?:[^"'`();]*?\bfrom\s*)?["'`](\.{1,2}\/[^"'`]+\.js)["'`]/g;
const DYNAMIC_IMPORT = /\bimport\(\s*["'`](\.{1,2}\/[^"'`]+\.js)["'`]\s*\)/g;
const URL_REFERENCE = /new URL\(\s*["'`]([^"'`:]+\.js)["'`]\s*,\s*import\.meta\.url/g;

function jsFiles(dir) {
  const out = [];
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    if (e.isDirectory()) out.push(...jsFiles(p));
    else if (e.name.endsWith('.js')) out.push(p);
  }
  return out;
}

const matches = (re, text) => [...text.matchAll(re)].map((m) => m[1]);

/**
 * @param {string} dist the build's folder
 * @param {{ entry?: string, skip?: (file: string) => boolean }} [options] skip: files left out of the table (the CLI)
 */
export function bundleSizes(dist, { entry = 'relight-viewer-element.js', skip = () => false } = {}) {
  const files = jsFiles(dist)
    .map((f) => relative(dist, f).split(sep).join('/'))
    .filter((f) => !skip(f))
    .sort();
  const info = new Map(
    files.map((file) => {
      const bytes = readFileSync(join(dist, file));
      const text = bytes.toString('utf8');
      const near = (spec) =>
        relative(dist, resolve(dirname(join(dist, file)), spec))
          .split(sep)
          .join('/');
      return [
        file,
        {
          file,
          raw: statSync(join(dist, file)).size,
          gzip: gzipSync(bytes, { level: 9 }).length,
          imports: matches(STATIC_IMPORT, text).map(near),
          lazy: matches(DYNAMIC_IMPORT, text).map(near),
          // `new URL('assets/x.js', import.meta.url)` is relative to the file, without "./".
          workers: matches(URL_REFERENCE, text).map((spec) => near(spec.startsWith('.') ? spec : `./${spec}`)),
        },
      ];
    }),
  );
  // Static closure from the entry; a worker starts a closure of its own, which the page also loads.
  const firstFrame = [];
  const visit = (file, role) => {
    const f = info.get(file);
    if (!f || firstFrame.some((x) => x.file === file)) return;
    firstFrame.push({ ...f, role });
    for (const i of f.imports) visit(i, role === 'worker' || role === 'worker chunk' ? 'worker chunk' : 'chunk');
    for (const w of f.workers) visit(w, 'worker');
  };
  visit(entry, 'entry');
  const inFirst = new Set(firstFrame.map((f) => f.file));
  const lazy = [...new Set(firstFrame.flatMap((f) => f.lazy))]
    .filter((f) => !inFirst.has(f) && info.has(f))
    .map((f) => info.get(f));
  return {
    files: files.map((f) => info.get(f)),
    firstFrame,
    firstFrameGzip: firstFrame.reduce((s, f) => s + f.gzip, 0),
    lazy,
  };
}

export const kib = (n) => `${(n / 1024).toFixed(1)} KiB`;
