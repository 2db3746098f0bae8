// A package-lock.json for a fresh consumer project, cut from this repo's lockfile: the named packages and everything
// they depend on, at exactly the versions the repo installed, so `npm ci --offline` finds every tarball in the npm
// cache that the repo's own `npm install` filled (an unlocked install would resolve the newest matching versions,
// which the cache may not hold).

interface LockEntry {
  version?: string;
  name?: string;
  resolved?: string;
  integrity?: string;
  dependencies?: Record<string, string>;
  optionalDependencies?: Record<string, string>;
  peerDependencies?: Record<string, string>;
  peerDependenciesMeta?: Record<string, { optional?: boolean }>;
  dev?: boolean;
  devOptional?: boolean;
  optional?: boolean;
  peer?: boolean;
  [key: string]: unknown;
}

export interface Lockfile {
  name?: string;
  lockfileVersion: number;
  requires?: boolean;
  packages: Record<string, LockEntry>;
}

/** Where Node would find `dep` from the package installed at `from` (a lockfile path): nearest node_modules first. */
function resolveFrom(packages: Record<string, LockEntry>, from: string, dep: string): string | null {
  for (let dir = from; ; ) {
    const candidate = `${dir ? `${dir}/` : ''}node_modules/${dep}`;
    if (packages[candidate]) return candidate;
    if (!dir) return null;
    const i = dir.lastIndexOf('/node_modules/');
    dir = i < 0 ? '' : dir.slice(0, i);
  }
}

export interface ConsumerLockOptions {
  /** The consumer's package.json name. */
  readonly name: string;
  /** Top-level packages taken from the repo's lock, by the consumer's name → the repo's lock path. */
  readonly fromRepo: Readonly<Record<string, string>>;
  /** The tarball under test: its package.json and its file name beside the consumer's package.json's folder. */
  readonly tarball: {
    readonly manifest: LockEntry & { name: string; version: string };
    readonly file: string;
    readonly integrity: string;
  };
}

/**
 * The consumer's lockfile and the dependencies its package.json must list (npm ci checks the two agree). The
 * tarball's own dependencies and non-optional peers are resolved in the repo's lock like any other.
 */
export function consumerLock(
  repo: Lockfile,
  options: ConsumerLockOptions,
): { lock: Lockfile; dependencies: Record<string, string> } {
  const source = repo.packages;
  const out: Record<string, LockEntry> = {};
  const strip = (entry: LockEntry): LockEntry => {
    const { dev: _dev, devOptional: _devOptional, peer: _peer, name: _alias, ...rest } = entry;
    return rest;
  };
  // Copies `repoPath` to `targetPath`, then what it needs. Everything keeps its place in the repo's tree (a subset of
  // a working tree resolves the same way); only a renamed top-level package (an npm alias) moves.
  const queue: string[] = [];
  const add = (repoPath: string, targetPath = repoPath) => {
    if (out[targetPath]) return;
    out[targetPath] = strip(source[repoPath]!);
    queue.push(repoPath);
  };
  const manifest = options.tarball.manifest;
  const dependencies: Record<string, string> = { [manifest.name]: `file:${options.tarball.file}` };
  for (const [name, repoPath] of Object.entries(options.fromRepo)) {
    const entry = source[repoPath];
    if (!entry?.version) throw new Error(`the repo's lockfile has no ${repoPath}`);
    dependencies[name] = entry.version;
    add(repoPath, `node_modules/${name}`);
  }
  const needs = (entry: LockEntry): string[] => {
    const optionalPeers = new Set(
      Object.entries(entry.peerDependenciesMeta ?? {})
        .filter(([, m]) => m.optional)
        .map(([n]) => n),
    );
    return [
      ...Object.keys(entry.dependencies ?? {}),
      ...Object.keys(entry.optionalDependencies ?? {}),
      ...Object.keys(entry.peerDependencies ?? {}).filter((n) => !optionalPeers.has(n)),
    ];
  };
  // The tarball's dependencies come from the repo's top level, where its own dependencies are installed.
  out[`node_modules/${manifest.name}`] = {
    version: manifest.version,
    resolved: `file:${options.tarball.file}`,
    integrity: options.tarball.integrity,
    ...Object.fromEntries(
      ['license', 'dependencies', 'peerDependencies', 'peerDependenciesMeta', 'bin', 'engines']
        .filter((k) => manifest[k] !== undefined)
        .map((k) => [k, manifest[k]]),
    ),
  };
  for (const dep of needs(manifest)) {
    const at = resolveFrom(source, '', dep);
    if (!at) throw new Error(`the repo's lockfile has no ${dep}, which ${manifest.name} needs`);
    add(at);
  }
  while (queue.length > 0) {
    const repoPath = queue.shift()!;
    for (const dep of needs(source[repoPath]!)) {
      const at = resolveFrom(source, repoPath, dep);
      if (at) add(at); // none: an optional dependency for another platform, never installed here
    }
  }
  const lock: Lockfile = {
    name: options.name,
    lockfileVersion: 3,
    requires: true,
    packages: { '': { name: options.name, dependencies }, ...out },
  };
  return { lock, dependencies };
}
