// Works out which environment variables a Node process needs so that Dawn
// (npm package `webgpu`) can find a Vulkan driver on Linux.
//
// Dawn's Linux backend dlopen()s `libvulkan.so.1` (the Vulkan loader), and the
// loader then needs at least one ICD (driver manifest). Preference order:
//   1. The machine's own Vulkan loader and ICDs (real GPU, or e.g. Mesa's
//      lavapipe): nothing to add.
//   2. The machine's loader but no ICD: point VK_ICD_FILENAMES at Chromium's
//      SwiftShader manifest.
//   3. No system loader: use the libvulkan.so.1 + SwiftShader that ship with
//      Chromium (Debian: /usr/lib/chromium; Playwright's cache:
//      chrome-linux/). That needs LD_LIBRARY_PATH, which glibc only reads at
//      process start, so the additions must go into the env of a *child*
//      process (scripts/test.mjs does that for vitest, bin/relight.mjs for the
//      CLI; vitest.config.ts also applies them to process.env before vitest
//      forks its workers).
//
// Setting RELIGHT_GPU=swiftshader forces option 3's SwiftShader ICD even when
// a system driver exists (handy for reproducible numbers across machines).
// User-provided VK_ICD_FILENAMES / VK_DRIVER_FILES are always respected.
//
// Used by the CLI and bench launchers (bin/*.mjs), src/node/dawn-node.ts, vitest.config.ts and, through the
// thin scripts/gpu-env.mjs, by scripts/test.mjs and scripts/ensure-chromium.mjs. Node built-ins only, so the
// packaged CLI bundles it.

import { readdirSync, realpathSync, statSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { dirname, join, delimiter } from 'node:path';
import { homedir } from 'node:os';

export type GpuEnvSource =
  | 'not-linux'
  | 'system'
  | 'chromium-loader+system-icd'
  | 'system-loader+swiftshader'
  | 'chromium-swiftshader'
  | 'user'
  | 'none';

export interface GpuEnvInfo {
  /** false: no Vulkan loader or no driver could be found; see `problem`. */
  ok: boolean;
  source: GpuEnvSource;
  /** Variables to add to a child process's env (may be empty). */
  additions: Record<string, string>;
  /** One line, e.g. for logs. */
  summary: string;
  /** One sentence saying what to install, when !ok. */
  problem: string | null;
}

export interface ChromiumSwiftShader {
  dir: string;
  icd: string;
  loader: string | null;
}

type Env = NodeJS.ProcessEnv;

const SWIFTSHADER_ICD = 'vk_swiftshader_icd.json';
const VULKAN_LOADER = 'libvulkan.so.1';

const SYSTEM_LIB_DIRS = [
  '/usr/lib/x86_64-linux-gnu',
  '/usr/lib/aarch64-linux-gnu',
  '/usr/lib64',
  '/usr/lib',
  '/usr/local/lib',
  '/lib/x86_64-linux-gnu',
  '/lib/aarch64-linux-gnu',
  '/lib64',
  '/lib',
];

const SYSTEM_ICD_DIRS = ['/etc/vulkan/icd.d', '/usr/local/share/vulkan/icd.d', '/usr/share/vulkan/icd.d'];

function isFile(p: string): boolean {
  try {
    return statSync(p).isFile();
  } catch {
    return false;
  }
}

/** Does the dynamic linker see a system libvulkan.so.1 (outside Chromium's dir)? */
function findSystemVulkanLoader(): string | null {
  try {
    const out = execFileSync('ldconfig', ['-p'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] });
    for (const line of out.split('\n')) {
      const m = line.match(/^\s*libvulkan\.so\.1\s.*=>\s*(\S+)/);
      if (m && isFile(m[1])) return m[1];
    }
  } catch {
    // no ldconfig on PATH (e.g. non-root PATH without /sbin): fall through
  }
  for (const dir of SYSTEM_LIB_DIRS) {
    const p = join(dir, VULKAN_LOADER);
    if (isFile(p)) return p;
  }
  return null;
}

/** JSON manifests of system-installed Vulkan ICDs. */
function findSystemIcds(): string[] {
  const found: string[] = [];
  const xdg = (process.env.XDG_DATA_DIRS || '')
    .split(':')
    .filter(Boolean)
    .map((d) => join(d, 'vulkan/icd.d'));
  for (const dir of [...new Set([...SYSTEM_ICD_DIRS, ...xdg])]) {
    try {
      for (const f of readdirSync(dir)) if (f.endsWith('.json')) found.push(join(dir, f));
    } catch {
      // missing dir
    }
  }
  return found;
}

/**
 * Directories that may hold Chromium's bundled Vulkan loader + SwiftShader,
 * most specific first.
 */
export function chromiumLibDirCandidates(env: Env = process.env): string[] {
  const dirs: string[] = [];
  if (env.CHROMIUM_PATH) {
    try {
      dirs.push(dirname(realpathSync(env.CHROMIUM_PATH)));
    } catch {
      // dangling CHROMIUM_PATH: ignore here, ensure-chromium reports it
    }
  }
  dirs.push('/usr/lib/chromium', '/usr/lib/chromium-browser', '/snap/chromium/current/usr/lib/chromium-browser');
  const pwCache = env.PLAYWRIGHT_BROWSERS_PATH || join(homedir(), '.cache', 'ms-playwright');
  try {
    for (const d of readdirSync(pwCache).sort().reverse()) {
      if (!d.startsWith('chromium')) continue;
      for (const sub of ['chrome-linux64', 'chrome-linux', 'chrome-headless-shell-linux64'])
        dirs.push(join(pwCache, d, sub));
    }
  } catch {
    // no playwright cache
  }
  return [...new Set(dirs)];
}

/** First Chromium lib dir that has both SwiftShader's ICD and a Vulkan loader. */
export function findChromiumSwiftShader(env: Env = process.env): ChromiumSwiftShader | null {
  for (const dir of chromiumLibDirCandidates(env)) {
    const icd = join(dir, SWIFTSHADER_ICD);
    if (isFile(icd)) {
      const loader = join(dir, VULKAN_LOADER);
      return { dir, icd, loader: isFile(loader) ? loader : null };
    }
  }
  return null;
}

function pathListHas(list: string | undefined, dir: string): boolean {
  return (list || '').split(delimiter).includes(dir);
}

/** Full diagnosis: where Dawn's Vulkan loader and driver come from, and what a child process must be given. */
export function gpuEnvInfo(env: Env = process.env): GpuEnvInfo {
  if (process.platform !== 'linux') {
    return {
      ok: true,
      source: 'not-linux',
      additions: {},
      summary: `${process.platform}: Dawn uses the native GPU API`,
      problem: null,
    };
  }
  const forceSwiftShader = env.RELIGHT_GPU === 'swiftshader';
  const userIcd = env.VK_ICD_FILENAMES || env.VK_DRIVER_FILES;
  const systemLoader = findSystemVulkanLoader();
  const systemIcds = findSystemIcds();
  const chromium = findChromiumSwiftShader(env);
  const additions: Record<string, string> = {};

  // Loader: system one if present, otherwise Chromium's via LD_LIBRARY_PATH.
  let loader = systemLoader;
  if (!loader && chromium?.loader) {
    loader = chromium.loader;
    if (!pathListHas(env.LD_LIBRARY_PATH, chromium.dir)) {
      additions.LD_LIBRARY_PATH = env.LD_LIBRARY_PATH
        ? `${chromium.dir}${delimiter}${env.LD_LIBRARY_PATH}`
        : chromium.dir;
    }
  }
  if (!loader) {
    return {
      ok: false,
      source: 'none',
      additions,
      summary: 'no Vulkan loader found',
      problem:
        "No Vulkan loader (libvulkan.so.1) found for Dawn: install Debian's `chromium` package (it ships /usr/lib/chromium/libvulkan.so.1 and SwiftShader) or `libvulkan1` plus a Vulkan driver (e.g. `mesa-vulkan-drivers`).",
    };
  }

  // ICD: user's choice > system (unless forced) > Chromium's SwiftShader.
  let source: GpuEnvSource;
  if (userIcd) {
    const missing = userIcd.split(delimiter).filter((f) => f && !isFile(f));
    if (missing.length > 0) {
      return {
        ok: false,
        source: 'user',
        additions,
        summary: `VK_ICD_FILENAMES/VK_DRIVER_FILES names missing file(s): ${missing.join(', ')}`,
        problem: `VK_ICD_FILENAMES/VK_DRIVER_FILES names ${missing.join(', ')}, which does not exist: fix or unset it (unset, gpu-env picks the system driver or Chromium's SwiftShader).`,
      };
    }
    source = 'user';
  } else if (systemIcds.length > 0 && !forceSwiftShader) {
    source = systemLoader ? 'system' : 'chromium-loader+system-icd';
  } else if (chromium) {
    additions.VK_ICD_FILENAMES = chromium.icd;
    source = systemLoader ? 'system-loader+swiftshader' : 'chromium-swiftshader';
  } else {
    return {
      ok: false,
      source: 'none',
      additions,
      summary: `Vulkan loader ${loader} but no ICD`,
      problem:
        "A Vulkan loader exists but no Vulkan driver (ICD) was found for Dawn: install Debian's `chromium` package (provides /usr/lib/chromium/vk_swiftshader_icd.json) or `mesa-vulkan-drivers`.",
    };
  }
  const icdDesc = userIcd ?? additions.VK_ICD_FILENAMES ?? systemIcds.join(',');
  return { ok: true, source, additions, summary: `${source}: loader=${loader} icd=${icdDesc}`, problem: null };
}

/** Env additions (possibly empty) to give a child process that runs Dawn. */
export function gpuEnv(env: Env = process.env): Record<string, string> {
  return gpuEnvInfo(env).additions;
}
