// Types for scripts/ensure-chromium.mjs (plain JS so it runs without tooling).

/** Path of a usable Chromium, or null; never installs. Throws if CHROMIUM_PATH is set but invalid. */
export function findChromium(env?: NodeJS.ProcessEnv): string | null;
/** Root + apt-get on Debian/Ubuntu. */
export function canAptInstall(): boolean;
/**
 * Chromium path (installing Debian's `chromium` if allowed and needed); also
 * sets process.env.CHROMIUM_PATH. Throws an Error with a one-sentence fix.
 */
export function ensureChromium(opts?: { install?: boolean; log?: (msg: string) => void }): string;
