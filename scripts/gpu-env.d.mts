// Types for scripts/gpu-env.mjs (the .mjs stays plain JS so it runs before any
// TypeScript tooling is installed; tsconfig has no allowJs).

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

export function gpuEnvInfo(env?: NodeJS.ProcessEnv): GpuEnvInfo;
export function gpuEnv(env?: NodeJS.ProcessEnv): Record<string, string>;
export function chromiumLibDirCandidates(env?: NodeJS.ProcessEnv): string[];
export function findChromiumSwiftShader(env?: NodeJS.ProcessEnv): ChromiumSwiftShader | null;
