// Dawn devices for the GPU tests: src/node/dawn-node.ts (shared with benches and the CLI), plus the portable helpers.
export {
  dawnGpu,
  gpuAvailable,
  requireGpu,
  createSafariLikeDevice,
  describeGpu,
  type GpuAvailability,
  type SafariLikeDevice,
} from '../../src/node/dawn-node.ts';
export {
  readBuffer,
  runCompute,
  withErrorScopes,
  safariLikeProblems,
  assertSafariLike,
  formatAdapterInfo,
  SAFARI_MISSING_FEATURES,
  SPEC_DEFAULT_LIMITS,
  type AdapterInfo,
  type ComputeBinding,
  type Workgroups,
} from './webgpu-common.ts';
