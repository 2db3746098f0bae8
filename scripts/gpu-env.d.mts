// Types for scripts/gpu-env.mjs, which re-exports src/node/gpu-env.ts for plain-Node scripts.
export { gpuEnv, gpuEnvInfo, chromiumLibDirCandidates, findChromiumSwiftShader } from '../src/node/gpu-env.ts';
export type { GpuEnvInfo, GpuEnvSource, ChromiumSwiftShader } from '../src/node/gpu-env.ts';
