// Finds a Chromium for the browser tests (and the SwiftShader Vulkan ICD that
// Dawn-in-Node falls back to), installing Debian's `chromium` package when
// that is possible (root + apt-get on Debian/Ubuntu). Never downloads a browser
// any other way.
//
// Library:  import { ensureChromium, findChromium } from './ensure-chromium.mjs'
// CLI:      node scripts/ensure-chromium.mjs          -> prints the path, exit 0
//           node scripts/ensure-chromium.mjs --no-install
// Lookup order: $CHROMIUM_PATH, /usr/bin/chromium, /usr/bin/chromium-browser,
// Playwright's cache (~/.cache/ms-playwright/chromium-*/chrome-linux*/chrome).

import { accessSync, constants, existsSync, readFileSync, readdirSync, realpathSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { homedir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gpuEnvInfo } from './gpu-env.mjs';

const SYSTEM_PATHS = ['/usr/bin/chromium', '/usr/bin/chromium-browser'];

function isExecutable(p) {
  try {
    accessSync(p, constants.X_OK);
    return true;
  } catch {
    return false;
  }
}

function playwrightCacheCandidates(env) {
  const root = env.PLAYWRIGHT_BROWSERS_PATH || join(homedir(), '.cache', 'ms-playwright');
  const out = [];
  try {
    // Newest revision first.
    const dirs = readdirSync(root)
      .filter((d) => /^chromium-\d+$/.test(d))
      .sort((a, b) => Number(b.split('-')[1]) - Number(a.split('-')[1]));
    for (const d of dirs) {
      out.push(join(root, d, 'chrome-linux64', 'chrome'), join(root, d, 'chrome-linux', 'chrome'));
    }
  } catch {
    // no cache
  }
  return out;
}

/**
 * Path of a usable Chromium binary, or null. Does not install anything.
 * Throws if CHROMIUM_PATH is set but not executable (a typo should not
 * silently fall back to another browser).
 * @param {NodeJS.ProcessEnv} [env]
 * @returns {string | null}
 */
export function findChromium(env = process.env) {
  if (env.CHROMIUM_PATH) {
    if (isExecutable(env.CHROMIUM_PATH)) return env.CHROMIUM_PATH;
    throw new Error(
      `CHROMIUM_PATH=${env.CHROMIUM_PATH} is not an executable file; point it at a Chromium/Chrome binary or unset it.`,
    );
  }
  for (const p of [...SYSTEM_PATHS, ...playwrightCacheCandidates(env)]) {
    if (isExecutable(p)) return p;
  }
  return null;
}

function osRelease() {
  try {
    const kv = {};
    for (const line of readFileSync('/etc/os-release', 'utf8').split('\n')) {
      const m = line.match(/^([A-Z_]+)=(.*)$/);
      if (m) kv[m[1]] = m[2].replace(/^"|"$/g, '');
    }
    return kv;
  } catch {
    return {};
  }
}

function commandExists(cmd) {
  return (process.env.PATH || '/usr/sbin:/usr/bin:/sbin:/bin').split(':').some((d) => d && isExecutable(join(d, cmd)));
}

/** Root on Debian/Ubuntu with apt-get: we may install the `chromium` package. */
export function canAptInstall() {
  const os = osRelease();
  const debianLike = [os.ID, ...(os.ID_LIKE || '').split(/\s+/)].some((x) => x === 'debian' || x === 'ubuntu');
  return process.platform === 'linux' && debianLike && process.getuid?.() === 0 && commandExists('apt-get');
}

function aptInstallChromium(log) {
  log('ensure-chromium: installing Debian package `chromium` (apt-get update && apt-get install -y chromium) ...');
  const env = { ...process.env, DEBIAN_FRONTEND: 'noninteractive' };
  for (const args of [['update'], ['install', '-y', 'chromium']]) {
    const r = spawnSync('apt-get', args, { stdio: ['ignore', 'inherit', 'inherit'], env });
    if (r.status !== 0)
      throw new Error(
        `\`apt-get ${args.join(' ')}\` failed (exit ${r.status ?? r.signal}); install Debian's \`chromium\` package by hand or set CHROMIUM_PATH.`,
      );
  }
}

const INSTALL_HINT =
  "No usable Chromium found: install Debian's `chromium` package (`apt-get install chromium`, which also provides the SwiftShader Vulkan driver at /usr/lib/chromium/vk_swiftshader_icd.json) or set CHROMIUM_PATH to a Chromium binary.";

/**
 * Returns the path of a Chromium binary, installing Debian's `chromium`
 * package if none is found (or if Dawn would have no Vulkan driver) and we
 * are allowed to. Also sets process.env.CHROMIUM_PATH so children inherit it.
 * Throws an Error whose message is one sentence saying what to install.
 * @param {{ install?: boolean, log?: (msg: string) => void }} [opts]
 * @returns {string}
 */
export function ensureChromium(opts = {}) {
  const install = opts.install ?? true;
  const log = opts.log ?? ((m) => process.stderr.write(`${m}\n`));
  let path = findChromium();
  // Dawn needs a Vulkan driver; on a bare Debian box only the chromium package
  // brings one (SwiftShader), so a found-but-foreign Chromium is not enough.
  let gpuOk = gpuEnvInfo({ ...process.env, ...(path ? { CHROMIUM_PATH: path } : {}) }).ok;
  if ((!path || !gpuOk) && install && canAptInstall()) {
    aptInstallChromium(log);
    path = findChromium();
    gpuOk = gpuEnvInfo({ ...process.env, ...(path ? { CHROMIUM_PATH: path } : {}) }).ok;
  }
  if (!path) throw new Error(INSTALL_HINT);
  if (!gpuOk) {
    throw new Error(gpuEnvInfo({ ...process.env, CHROMIUM_PATH: path }).problem ?? INSTALL_HINT);
  }
  process.env.CHROMIUM_PATH = path;
  return path;
}

// CLI
if (
  process.argv[1] &&
  existsSync(process.argv[1]) &&
  realpathSync(process.argv[1]) === realpathSync(fileURLToPath(import.meta.url))
) {
  try {
    const p = ensureChromium({ install: !process.argv.includes('--no-install') });
    process.stdout.write(`${p}\n`);
  } catch (e) {
    process.stderr.write(`${e instanceof Error ? e.message : String(e)}\n`);
    process.exitCode = 1;
  }
}
