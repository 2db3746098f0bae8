// Types for scripts/bundle-sizes.mjs (plain JS: scripts/build.mjs runs it before any TypeScript tooling).

export interface BundleFile {
  /** Path below dist/, with forward slashes. */
  file: string;
  raw: number;
  gzip: number;
  /** Static imports, worker scripts and dynamic imports, as paths below dist/. */
  imports: string[];
  workers: string[];
  lazy: string[];
}

export interface FirstFrameFile extends BundleFile {
  role: 'entry' | 'chunk' | 'worker' | 'worker chunk';
}

export interface BundleSizes {
  files: BundleFile[];
  /** What the entry loads before its first frame: its static closure, the workers it starts and theirs. */
  firstFrame: FirstFrameFile[];
  firstFrameGzip: number;
  /** Chunks that closure imports dynamically (loaded only when needed). */
  lazy: BundleFile[];
}

export function bundleSizes(dist: string, options?: { entry?: string; skip?: (file: string) => boolean }): BundleSizes;
export function kib(bytes: number): string;
