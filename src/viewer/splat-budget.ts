import { maxSplatsThatFit, maxStreamBytes, type BufferLimits } from '../format/gpu-fit.ts';
import { DEFAULT_MAX_SPLATS } from '../format/splat-limits.ts';

/**
 * What one load may put on the device: the splat count above which a scene is refused ('scene-too-large'), the SH
 * degree above which bands are dropped, and the largest buffer one stream may fill (SH bands are dropped further
 * until the SH stream fits it). The `load` event reports it.
 */
export interface SplatBudget {
  readonly maxSplats: number;
  readonly maxShDegree: number;
  readonly maxStreamBytes: number;
  /** Where maxSplats came from: the page's max-splats, or the device's limits and memory. */
  readonly maxSplatsSource: 'page' | 'device';
}

/**
 * The loader's peak memory per splat for the largest common input (an SH3 PLY: 299 B/splat, bench/README.md's loader
 * section), which the budget's share of the device's memory is divided by.
 */
export const LOAD_PEAK_BYTES_PER_SPLAT = 300;

/** The share of `navigator.deviceMemory` one scene's load may take (a tab shares the device with the OS and the page). */
export const DEVICE_MEMORY_SHARE = 1 / 4;

/**
 * The default splat budget: the fewest of the readers' hostile-file guard (DEFAULT_MAX_SPLATS), the most splats whose
 * smallest records still fit one storage buffer of the device (no kind can fit more), and, where the browser tells
 * the device's memory (`navigator.deviceMemory`, GiB; Chrome rounds it and caps it at 8, Safari tells none),
 * DEVICE_MEMORY_SHARE of it at LOAD_PEAK_BYTES_PER_SPLAT.
 */
export function defaultMaxSplats(limits: BufferLimits, deviceMemoryGiB: number | undefined): number {
  let max = Math.min(DEFAULT_MAX_SPLATS, maxSplatsThatFit('2dgs', 0, limits));
  if (deviceMemoryGiB !== undefined && Number.isFinite(deviceMemoryGiB) && deviceMemoryGiB > 0) {
    max = Math.min(max, Math.floor((deviceMemoryGiB * 2 ** 30 * DEVICE_MEMORY_SHARE) / LOAD_PEAK_BYTES_PER_SPLAT));
  }
  return Math.max(1, max);
}

/** The budget of one load: the page's max-splats and max-sh-degree where it set them (null: the device's default). */
export function splatBudget(
  page: { readonly maxSplats: number | null; readonly maxShDegree: number | null },
  limits: BufferLimits,
  deviceMemoryGiB: number | undefined,
): SplatBudget {
  return {
    maxSplats: page.maxSplats ?? defaultMaxSplats(limits, deviceMemoryGiB),
    maxShDegree: page.maxShDegree ?? 3,
    maxStreamBytes: maxStreamBytes(limits),
    maxSplatsSource: page.maxSplats === null ? 'device' : 'page',
  };
}

/** `navigator.deviceMemory` where the browser has it (GiB), else undefined (Safari, Firefox, Node). */
export function deviceMemoryGiB(): number | undefined {
  const memory = (globalThis.navigator as (Navigator & { deviceMemory?: unknown }) | undefined)?.deviceMemory;
  return typeof memory === 'number' ? memory : undefined;
}
