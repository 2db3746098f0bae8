// WebGPU in Node for tests, benches and the CLI, through Dawn (npm package `webgpu`).
//
// Every device made here is "Safari-like": created with NO requiredFeatures
// (benches may add 'timestamp-query', which only measures) and NO
// requiredLimits, then checked (src/gpu/safari-like.ts), so a kernel that
// needs float32-filterable, subgroups or a raised limit fails in CI the way it
// would fail on an iPhone.
//
// On Linux, Dawn needs a Vulkan loader + driver. `npm test` (scripts/test.mjs),
// vitest.config.ts and bin/relight.mjs put the right LD_LIBRARY_PATH /
// VK_ICD_FILENAMES in the environment (./gpu-env.ts decides: system
// Vulkan if present, else the SwiftShader that ships with Debian's chromium
// package). When no adapter appears, the errors below say what is missing.

import { create, globals } from 'webgpu';
import {
  adapterInfoOf,
  assertSafariLike,
  formatAdapterInfo,
  safariLikeDeviceDescriptor,
  type AdapterInfo,
} from '../gpu/safari-like.ts';
import { gpuEnvInfo } from './gpu-env.ts';

// Dawn's GPUBufferUsage, GPUMapMode, GPUTextureUsage, ... as globals, the way
// browser code expects them. Never overwrite ones that already exist.
for (const [k, v] of Object.entries(globals as Record<string, unknown>)) {
  if (!(k in globalThis)) Object.defineProperty(globalThis, k, { value: v, writable: true, configurable: true });
}

let gpuInstance: GPU | null = null;

/** The process-wide Dawn GPU object (navigator.gpu equivalent). */
export function dawnGpu(): GPU {
  gpuInstance ??= create([]);
  return gpuInstance;
}

export type GpuAvailability = { ok: true; adapterInfo: AdapterInfo } | { ok: false; reason: string };

function missingAdapterReason(): string {
  const env = gpuEnvInfo();
  const vars = `LD_LIBRARY_PATH=${process.env.LD_LIBRARY_PATH ?? '(unset)'} VK_ICD_FILENAMES=${process.env.VK_ICD_FILENAMES ?? '(unset)'}`;
  const missingVars = Object.entries(env.additions)
    .filter(([k, v]) => !(process.env[k] ?? '').split(':').includes(v.split(':')[0]!))
    .map(([k, v]) => `${k}=${v}`);
  const fix = !env.ok
    ? env.problem
    : missingVars.length > 0
      ? `this process was started without ${missingVars.join(' ')}; run the tests with \`npm test\` (scripts/test.mjs sets them) or export them before starting node`
      : "the Vulkan environment looks right, so the driver itself failed to start (check Dawn's warnings on stderr; in a checkout `node scripts/gpu-env.mjs` prints what was found)";
  return `Dawn (npm package 'webgpu') returned no GPU adapter: ${(fix ?? '').replace(/\.$/, '')}. [gpu-env: ${env.summary}; ${vars}]`;
}

let availability: Promise<GpuAvailability> | null = null;

/** Whether Dawn can get an adapter here (cached). Never throws. */
export function gpuAvailable(): Promise<GpuAvailability> {
  availability ??= (async (): Promise<GpuAvailability> => {
    try {
      const adapter = await dawnGpu().requestAdapter();
      if (!adapter) return { ok: false, reason: missingAdapterReason() };
      return { ok: true, adapterInfo: adapterInfoOf(adapter) };
    } catch (e) {
      return {
        ok: false,
        reason: `Dawn (npm package 'webgpu') failed to load or request an adapter: ${e instanceof Error ? e.message : String(e)}. ${missingAdapterReason()}`,
      };
    }
  })();
  return availability;
}

/**
 * Throws a clear Error (rather than skipping) when there is no adapter. Call
 * it first in GPU tests so CI fails with the reason, not a null dereference.
 */
export async function requireGpu(): Promise<AdapterInfo> {
  const a = await gpuAvailable();
  if (!a.ok) throw new Error(a.reason);
  return a.adapterInfo;
}

export interface SafariLikeDevice {
  device: GPUDevice;
  adapterInfo: AdapterInfo;
}

/**
 * A Dawn device with no features and spec-default limits (asserted), plus the
 * adapter's info. Uncaptured GPU errors are printed to stderr. Destroy the
 * device when done (`device.destroy()`), e.g. in afterAll.
 */
export async function createSafariLikeDevice(
  label = 'test device',
  options: { timestamps?: boolean } = {},
): Promise<SafariLikeDevice> {
  await requireGpu();
  const adapter = await dawnGpu().requestAdapter();
  if (!adapter) throw new Error(missingAdapterReason());
  // Benches may ask for timestamp queries where the adapter has them: measurement only, no shader depends on it.
  const extra: GPUFeatureName[] =
    options.timestamps && adapter.features.has('timestamp-query') ? ['timestamp-query'] : [];
  const device = await adapter.requestDevice(safariLikeDeviceDescriptor(label, extra));
  try {
    assertSafariLike(device, extra);
  } catch (e) {
    device.destroy();
    throw e;
  }
  device.addEventListener('uncapturederror', (ev) => {
    process.stderr.write(`[${label}] uncaptured WebGPU error: ${(ev as GPUUncapturedErrorEvent).error.message}\n`);
  });
  return { device, adapterInfo: adapterInfoOf(adapter) };
}

/** One-line description of the adapter, for logs. */
export async function describeGpu(): Promise<string> {
  const a = await gpuAvailable();
  return a.ok ? formatAdapterInfo(a.adapterInfo) : `no adapter (${a.reason})`;
}
