// The element's download before its first frame, gzipped, against the budget (issue 16: element + its chunks +
// worker ≤ 80 KB gz): the library is built (scripts/build.mjs; a quick run reuses an existing dist/), then
// scripts/bundle-sizes.mjs follows relight-viewer-element.js's static imports and the loader worker it starts.
// Each first-frame file is also attributed to its sources through its source map, so a regression names what grew.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { bundleSizes, kib } from '../scripts/bundle-sizes.mjs';
import { table } from './lib/stats.ts';

export interface SizeBenchOptions {
  readonly root: string;
  /** Build first (the default); false reads the dist/ that is there. */
  readonly build: boolean;
}

/** The budget, in bytes of gzip -9. */
export const FIRST_FRAME_BUDGET = 80 * 1024;

const BASE64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';

/**
 * Bytes of `file` per source file of its source map (generated columns between mapping segments), largest first.
 * Unmapped bytes (the inlined WGSL strings, glue) count under '(unmapped)'.
 */
function bytesBySource(file: string): [string, number][] {
  const code = readFileSync(file, 'utf8').split('\n');
  const map = JSON.parse(readFileSync(`${file}.map`, 'utf8')) as { sources: string[]; mappings: string };
  const bytes = new Map<string, number>();
  let source = 0;
  map.mappings.split(';').forEach((line, row) => {
    const segments: [number, number | null][] = [];
    let column = 0;
    for (const segment of line.split(',')) {
      if (!segment) continue;
      const fields: number[] = [];
      let value = 0,
        shift = 0;
      for (const ch of segment) {
        const digit = BASE64.indexOf(ch);
        value += (digit & 31) << shift;
        if (digit & 32) shift += 5;
        else {
          fields.push(value & 1 ? -(value >> 1) : value >> 1);
          value = 0;
          shift = 0;
        }
      }
      column += fields[0]!;
      if (fields.length > 1) source += fields[1]!;
      segments.push([column, fields.length > 1 ? source : null]);
    }
    const length = code[row]?.length ?? 0;
    const count = (name: string, n: number) => bytes.set(name, (bytes.get(name) ?? 0) + n);
    count('(unmapped)', segments.length > 0 ? segments[0]![0] : length);
    segments.forEach(([start, src], i) => {
      const end = i + 1 < segments.length ? segments[i + 1]![0] : length;
      count(src === null ? '(unmapped)' : map.sources[src]!.replace(/^(\.\.\/)+/, ''), end - start);
    });
  });
  return [...bytes].sort((a, b) => b[1] - a[1]);
}

export async function runSizeBench(o: SizeBenchOptions): Promise<{ markdown: string; json: Record<string, unknown> }> {
  const dist = join(o.root, 'dist');
  if (o.build || !existsSync(join(dist, 'relight-viewer-element.js'))) {
    const r = spawnSync(process.execPath, [join(o.root, 'scripts/build.mjs')], { cwd: o.root, encoding: 'utf8' });
    if (r.status !== 0) throw new Error(`scripts/build.mjs failed:\n${r.stdout}\n${r.stderr}`);
  }
  const sizes = bundleSizes(dist, { skip: (f) => f.startsWith('cli/') });
  const met = sizes.firstFrameGzip <= FIRST_FRAME_BUDGET;
  const firstFrame = sizes.firstFrame.map((f) => ({
    file: f.file,
    role: f.role,
    raw: f.raw,
    gzip: f.gzip,
    largestSources: bytesBySource(join(dist, f.file))
      .slice(0, 5)
      .map(([source, bytes]) => ({ source, bytes })),
  }));
  const markdown = [
    `What a page loads before the element's first frame, gzip -9 (budget ${kib(FIRST_FRAME_BUDGET)}):`,
    '',
    table(
      ['file', 'role', 'raw', 'gzip', 'largest sources (minified bytes)'],
      [
        ...firstFrame.map((f) => [
          f.file,
          f.role,
          kib(f.raw),
          kib(f.gzip),
          f.largestSources
            .map((s) => `${s.source.replace(/^.*node_modules\//, '')} ${(s.bytes / 1024).toFixed(1)}k`)
            .join(', '),
        ]),
        [
          '**total**',
          '',
          kib(firstFrame.reduce((s, f) => s + f.raw, 0)),
          `**${kib(sizes.firstFrameGzip)}**`,
          met ? 'within the budget' : 'OVER the budget',
        ],
      ],
    ),
    '',
    `Loaded on demand (a format's reader, when such a file is opened): ${sizes.lazy.map((f) => `${f.file} ${kib(f.gzip)}`).join(', ')}.`,
  ].join('\n');
  return {
    markdown,
    json: {
      budgetBytes: FIRST_FRAME_BUDGET,
      firstFrameGzip: sizes.firstFrameGzip,
      met,
      firstFrame,
      lazy: sizes.lazy.map((f) => ({ file: f.file, raw: f.raw, gzip: f.gzip })),
      files: sizes.files.map((f) => ({ file: f.file, raw: f.raw, gzip: f.gzip })),
    },
  };
}
