// What "Safari-like" means for every device this project creates in Node (tests, benches, the CLI) and for the
// in-browser test pages. Pure TypeScript + WebGPU API, no Node or DOM imports.
//
// Our target is Safari on iPhone. It lacks (at least) float32-filterable and
// subgroups, and we must not rely on any limit above the WebGPU spec defaults.
// Both Dawn/SwiftShader and Chromium offer far more, so every test device is
// created with NO requiredFeatures and NO requiredLimits, and then checked
// here: if a helper ever starts requesting extras, the checks fail loudly.

/** Features our code must never depend on (absent on Safari/iOS). */
export const SAFARI_MISSING_FEATURES: readonly GPUFeatureName[] = ['float32-filterable', 'subgroups'];

/**
 * Features a device created with no requiredFeatures may still report:
 * 'core-features-and-limits' is implicitly enabled on every core-WebGPU
 * device (Dawn and Chromium both add it).
 */
export const IMPLICIT_FEATURES: readonly string[] = ['core-features-and-limits'];

/** WebGPU spec default ("core") limits, i.e. what a device gets when requiredLimits is empty. */
export const SPEC_DEFAULT_LIMITS = {
  maxTextureDimension1D: 8192,
  maxTextureDimension2D: 8192,
  maxTextureDimension3D: 2048,
  maxTextureArrayLayers: 256,
  maxBindGroups: 4,
  maxBindGroupsPlusVertexBuffers: 24,
  maxBindingsPerBindGroup: 1000,
  maxDynamicUniformBuffersPerPipelineLayout: 8,
  maxDynamicStorageBuffersPerPipelineLayout: 4,
  maxSampledTexturesPerShaderStage: 16,
  maxSamplersPerShaderStage: 16,
  maxStorageBuffersPerShaderStage: 8,
  maxStorageTexturesPerShaderStage: 4,
  maxUniformBuffersPerShaderStage: 12,
  maxUniformBufferBindingSize: 65536,
  maxStorageBufferBindingSize: 134217728,
  minUniformBufferOffsetAlignment: 256,
  minStorageBufferOffsetAlignment: 256,
  maxVertexBuffers: 8,
  maxBufferSize: 268435456,
  maxVertexAttributes: 16,
  maxVertexBufferArrayStride: 2048,
  maxInterStageShaderVariables: 16,
  maxColorAttachments: 8,
  maxColorAttachmentBytesPerSample: 32,
  maxComputeWorkgroupStorageSize: 16384,
  maxComputeInvocationsPerWorkgroup: 256,
  maxComputeWorkgroupSizeX: 256,
  maxComputeWorkgroupSizeY: 256,
  maxComputeWorkgroupSizeZ: 64,
  maxComputeWorkgroupsPerDimension: 65535,
} as const satisfies Partial<Record<keyof GPUSupportedLimits, number>>;

export type SpecLimitName = keyof typeof SPEC_DEFAULT_LIMITS;

/** Plain-object copy of GPUAdapterInfo (survives structured clone / JSON). */
export interface AdapterInfo {
  vendor: string;
  architecture: string;
  device: string;
  description: string;
  /** undefined where the implementation does not expose it. */
  isFallbackAdapter?: boolean;
}

export function adapterInfoOf(adapter: GPUAdapter): AdapterInfo {
  const i = adapter.info;
  const out: AdapterInfo = {
    vendor: i.vendor,
    architecture: i.architecture,
    device: i.device,
    description: i.description,
  };
  const fb = (i as GPUAdapterInfo & { isFallbackAdapter?: unknown }).isFallbackAdapter;
  if (typeof fb === 'boolean') out.isFallbackAdapter = fb;
  return out;
}

export function formatAdapterInfo(info: AdapterInfo): string {
  const parts = [`vendor=${info.vendor || '?'}`, `architecture=${info.architecture || '?'}`];
  if (info.device) parts.push(`device=${info.device}`);
  if (info.description) parts.push(`description=${info.description}`);
  if (info.isFallbackAdapter !== undefined) parts.push(`fallback=${info.isFallbackAdapter}`);
  return parts.join(' ');
}

/**
 * Problems that make `device` not Safari-like (empty list = fine): a feature
 * Safari lacks, any feature beyond the implicit ones, or a limit that differs
 * from the spec default.
 */
export function safariLikeProblems(device: GPUDevice, allowedFeatures: readonly GPUFeatureName[] = []): string[] {
  const problems: string[] = [];
  const features = [...device.features];
  for (const f of SAFARI_MISSING_FEATURES) {
    if (device.features.has(f)) problems.push(`device has feature '${f}', which Safari/iOS lacks`);
  }
  for (const f of features) {
    if (
      !IMPLICIT_FEATURES.includes(f) &&
      !allowedFeatures.includes(f as GPUFeatureName) &&
      !SAFARI_MISSING_FEATURES.includes(f as GPUFeatureName)
    ) {
      problems.push(`device has non-default feature '${f}' (create devices with no requiredFeatures)`);
    }
  }
  for (const name of Object.keys(SPEC_DEFAULT_LIMITS) as SpecLimitName[]) {
    const want = SPEC_DEFAULT_LIMITS[name];
    const got = device.limits[name];
    if (got !== want)
      problems.push(`device.limits.${name} is ${got}, spec default is ${want} (create devices with no requiredLimits)`);
  }
  return problems;
}

/** `allowedFeatures`: measurement-only features a bench may add ('timestamp-query'); no shader may depend on them. */
export function assertSafariLike(device: GPUDevice, allowedFeatures: readonly GPUFeatureName[] = []): void {
  const problems = safariLikeProblems(device, allowedFeatures);
  if (problems.length > 0) throw new Error(`GPU device is not Safari-like:\n  ${problems.join('\n  ')}`);
}

/** The descriptor every test device is created with: nothing required. */
export function safariLikeDeviceDescriptor(
  label: string,
  allowedFeatures: readonly GPUFeatureName[] = [],
): GPUDeviceDescriptor {
  return { label, requiredFeatures: [...allowedFeatures], requiredLimits: {} };
}
