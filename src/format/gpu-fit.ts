import type { SplatKind } from './splat-kind.ts';
import { RECORD_WORDS, shWords } from './splat-layout.ts';

/** The device limits a scene's buffers are checked against (a GPUSupportedLimits has them). */
export interface BufferLimits {
  readonly maxBufferSize: number;
  readonly maxStorageBufferBindingSize: number;
}

/** Bytes of the quantisation box's uniform (src/render/splat-buffers.ts QUANTIZATION_LAYOUT). */
const QUANTIZATION_BYTES = 32;

/** One GPU buffer a scene needs, by the name SplatBuffers gives it, and whether a shader binds it whole as storage. */
export interface SceneBuffer {
  readonly name: 'records' | 'shRest' | 'order' | 'quantization';
  readonly bytes: number;
  readonly storage: boolean;
}

/**
 * Every buffer SplatBuffers creates for a scene of `count` splats of `kind` at SH degree `shDegree`, from the layout
 * (src/format/splat-layout.ts): the records, the SH stream (none at degree 0), the draw order (one u32 per splat) and
 * the quantisation box.
 */
export function sceneBuffers(kind: SplatKind, count: number, shDegree: number): SceneBuffer[] {
  const buffers: SceneBuffer[] = [{ name: 'records', bytes: count * RECORD_WORDS[kind] * 4, storage: true }];
  if (shDegree > 0) buffers.push({ name: 'shRest', bytes: count * shWords(shDegree) * 4, storage: true });
  buffers.push({ name: 'order', bytes: count * 4, storage: true });
  buffers.push({ name: 'quantization', bytes: QUANTIZATION_BYTES, storage: false });
  return buffers;
}

/** The most bytes one storage buffer may hold and be bound whole on this device. */
export function maxStreamBytes(limits: BufferLimits): number {
  return Math.min(limits.maxBufferSize, limits.maxStorageBufferBindingSize);
}

/** Why a scene's buffers do not fit the device (the first buffer over a limit, with its numbers), or null where they do. */
export function sceneFitProblem(kind: SplatKind, count: number, shDegree: number, limits: BufferLimits): string | null {
  for (const b of sceneBuffers(kind, count, shDegree)) {
    const limit = b.storage ? maxStreamBytes(limits) : limits.maxBufferSize;
    if (b.bytes > limit) {
      const which =
        b.storage && limits.maxStorageBufferBindingSize < limits.maxBufferSize ? 'storage binding' : 'buffer';
      const at = shDegree > 0 ? ` at SH degree ${shDegree}` : '';
      return `${count} ${kind} splats${at} need a ${b.name} buffer of ${b.bytes} bytes, over this device's ${which} limit of ${limit}`;
    }
  }
  return null;
}

/** The most splats of `kind` at SH degree `shDegree` whose every buffer fits the device. */
export function maxSplatsThatFit(kind: SplatKind, shDegree: number, limits: BufferLimits): number {
  const perSplat = Math.max(...sceneBuffers(kind, 1, shDegree).map((b) => (b.storage ? b.bytes : 0)));
  return Math.floor(maxStreamBytes(limits) / perSplat);
}

/**
 * The highest SH degree ≤ `wanted` at which `count` splats' SH stream fits a buffer of `streamBytes` (maxStreamBytes;
 * the records are the same at every degree, so they are not this function's to check): SH bands are what a budget
 * drops first.
 */
export function shDegreeThatFits(count: number, wanted: number, streamBytes: number): number {
  let degree = wanted;
  while (degree > 0 && count * shWords(degree) * 4 > streamBytes) degree--;
  return degree;
}
