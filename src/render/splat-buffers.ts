import type { SplatKind } from '../format/splat-kind.ts';
import type { Vec3Tuple } from '../loader/packed-splats.ts';
import { RECORD_WORDS, shWords } from '../format/splat-layout.ts';
import { packUniform, type UniformLayout } from '../gpu/uniform-layout.ts';

/** Quantization (shaders/common/splat-record.wgsl): the box the fixed-point positions are relative to. */
export const QUANTIZATION_LAYOUT: UniformLayout<'boxMin' | 'boxExtent'> = {
  struct: 'Quantization',
  shader: 'common/splat-record.wgsl',
  size: 32,
  fields: { boxMin: { offset: 0, type: 'vec4f' }, boxExtent: { offset: 16, type: 'vec4f' } },
};

/** What the GPU needs of a loaded scene: the worker's LoadedScene and a PackedSplats both fit. */
export interface UploadableSplats {
  readonly kind: SplatKind;
  readonly count: number;
  readonly shDegree: number;
  readonly quantization: { readonly min: Vec3Tuple; readonly extent: Vec3Tuple };
  readonly records: ArrayBufferView | ArrayBuffer;
  readonly shRest: ArrayBufferView | ArrayBuffer | null;
}

/**
 * The GPU side of a scene: packed records, optional SH, the quantisation box and the sorted index buffer
 * the draw reads. Buffers exist only for what the scene has (no SH buffer at degree 0).
 */
export class SplatBuffers {
  readonly kind: SplatKind;
  readonly count: number;
  readonly shDegree: number;
  readonly records: GPUBuffer;
  readonly shRest: GPUBuffer | null;
  readonly quantization: GPUBuffer;
  /** Back-to-front splat indices; `visibleCount` of them are valid. */
  readonly order: GPUBuffer;
  visibleCount = 0;
  private readonly device: GPUDevice;

  constructor(device: GPUDevice, splats: UploadableSplats) {
    this.device = device;
    this.kind = splats.kind;
    this.count = splats.count;
    this.shDegree = splats.shDegree;
    const records = asBytes(splats.records);
    const expected = splats.count * RECORD_WORDS[splats.kind] * 4;
    if (records.byteLength !== expected) {
      throw new Error(
        `SplatBuffers: ${records.byteLength} record bytes for ${splats.count} ${splats.kind} splats, expected ${expected}`,
      );
    }
    this.records = this.createFilled('SplatBuffers.records', GPUBufferUsage.STORAGE, records);
    if (splats.shDegree > 0) {
      if (!splats.shRest) throw new Error('SplatBuffers: scene has SH degree > 0 but no SH stream');
      const sh = asBytes(splats.shRest);
      if (sh.byteLength !== splats.count * shWords(splats.shDegree) * 4)
        throw new Error('SplatBuffers: SH stream has the wrong size');
      this.shRest = this.createFilled('SplatBuffers.shRest', GPUBufferUsage.STORAGE, sh);
    } else {
      this.shRest = null;
    }
    const q = packUniform(QUANTIZATION_LAYOUT, {
      boxMin: splats.quantization.min,
      boxExtent: splats.quantization.extent,
    });
    this.quantization = this.createFilled('SplatBuffers.quantization', GPUBufferUsage.UNIFORM, new Uint8Array(q));
    this.order = device.createBuffer({
      label: 'SplatBuffers.order',
      size: Math.max(4, splats.count * 4),
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
    });
  }

  /** Uploads a back-to-front order (from the sort worker). */
  setOrder(indices: Uint32Array, visible: number): void {
    if (visible > this.count || indices.length < visible)
      throw new Error('SplatBuffers.setOrder: order longer than the scene');
    this.device.queue.writeBuffer(this.order, 0, indices.buffer, indices.byteOffset, visible * 4);
    this.visibleCount = visible;
  }

  destroy(): void {
    this.records.destroy();
    this.shRest?.destroy();
    this.quantization.destroy();
    this.order.destroy();
  }

  private createFilled(label: string, usage: GPUBufferUsageFlags, bytes: Uint8Array): GPUBuffer {
    const size = Math.max(4, Math.ceil(bytes.byteLength / 4) * 4);
    const buffer = this.device.createBuffer({ label, size, usage, mappedAtCreation: true });
    new Uint8Array(buffer.getMappedRange()).set(bytes);
    buffer.unmap();
    return buffer;
  }
}

function asBytes(data: ArrayBufferView | ArrayBuffer): Uint8Array {
  return data instanceof ArrayBuffer
    ? new Uint8Array(data)
    : new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
}
