import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from './dawn-device.ts';
import { readBuffer, withErrorScopes } from './webgpu-common.ts';
import { composeWgsl } from '../../src/gpu/wgsl-compose.ts';
import { TEST_SHADER_SOURCES } from '../support/test-shader-sources.ts';
import { splatLayoutWgsl } from '../../src/format/splat-layout.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { packSplats, quaternionNormal, unpackSplat } from '../../src/loader/splat-packing.ts';
import { mortonReorder } from '../../src/loader/morton-reorder.ts';
import { SplatBuffers } from '../../src/render/splat-buffers.ts';
import type { PackedSplats } from '../../src/loader/packed-splats.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';

const DECODED_FLOATS = 24;

let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('splat-decode'));
});
afterAll(() => device?.destroy());

function packedScene(names: string[], n: number): PackedSplats {
  const r = rng(9);
  const rows = Array.from({ length: n }, () => randomRow(names, r));
  return mortonReorder(packSplats(parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud));
}

/** Uploads the scene with SplatBuffers and decodes every splat with tests/shaders/decode-splats.wgsl. */
async function decodeOnGpu(packed: PackedSplats): Promise<Float32Array> {
  const code = composeWgsl(
    'tests/decode-splats.wgsl',
    TEST_SHADER_SOURCES,
    splatLayoutWgsl(packed.kind, packed.shDegree),
  );
  const buffers = new SplatBuffers(device, {
    ...packed,
    records: packed.streams.records.data,
    shRest: packed.streams.shRest?.data ?? null,
  });
  const out = device.createBuffer({
    size: packed.count * DECODED_FLOATS * 4,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
  });
  const count = device.createBuffer({ size: 16, usage: GPUBufferUsage.UNIFORM, mappedAtCreation: true });
  new Uint32Array(count.getMappedRange()).set([packed.count, 0, 0, 0]);
  count.unmap();
  try {
    await withErrorScopes(device, 'decode splats', () => {
      const module = device.createShaderModule({ code });
      const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: 'main' } });
      const bind = device.createBindGroup({
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: { buffer: buffers.records } },
          { binding: 1, resource: { buffer: buffers.quantization } },
          { binding: 2, resource: { buffer: out } },
          { binding: 3, resource: { buffer: count } },
        ],
      });
      const enc = device.createCommandEncoder();
      const pass = enc.beginComputePass();
      pass.setPipeline(pipeline);
      pass.setBindGroup(0, bind);
      pass.dispatchWorkgroups(Math.ceil(packed.count / 64));
      pass.end();
      device.queue.submit([enc.finish()]);
    });
    return new Float32Array(await readBuffer(device, out, out.size));
  } finally {
    buffers.destroy();
    out.destroy();
    count.destroy();
  }
}

describe('WGSL splat decoder (Dawn, default limits, no optional features)', () => {
  const kinds: [string, string[]][] = [
    ['3dgs', gaussianProperties()],
    ['2dgs', gaussianProperties({ scales: 2 })],
    ['ref-gaussian', gaussianProperties({ scales: 2, material: true })],
  ];

  it.each(kinds)('reads %s records exactly as the CPU decoder does', async (kind, names) => {
    const packed = packedScene(names, 1000);
    expect(packed.kind).toBe(kind);
    const gpu = await decodeOnGpu(packed);
    const ext = Math.max(...packed.quantization.extent);
    for (let i = 0; i < packed.count; i++) {
      const cpu = unpackSplat(packed, i);
      const g = gpu.subarray(i * DECODED_FLOATS, (i + 1) * DECODED_FLOATS);
      for (let a = 0; a < 3; a++) expect(Math.abs(g[a] - cpu.position[a])).toBeLessThan(ext * 1e-6);
      for (let a = 0; a < 4; a++) expect(g[3 + a]).toBeCloseTo(cpu.rotation[a], 5);
      expect(g[7]).toBe(Math.fround(cpu.scale[0]));
      expect(g[8]).toBe(Math.fround(cpu.scale[1]));
      expect(g[9]).toBe(kind === '3dgs' ? Math.fround(cpu.scale[2]) : 0);
      for (let c = 0; c < 3; c++) expect(g[10 + c]).toBe(Math.fround(cpu.color[c]));
      expect(g[13]).toBeCloseTo(cpu.opacity, 6);
      if (cpu.material) {
        expect(g[14]).toBeCloseTo(cpu.material.reflectance, 6);
        expect(g[15]).toBeCloseTo(cpu.material.roughness, 6);
        for (let c = 0; c < 3; c++) expect(g[16 + c]).toBeCloseTo(cpu.material.albedo[c], 6);
      } else {
        expect([g[14], g[15], g[16]]).toEqual([0, 0, 0]);
      }
      const n = quaternionNormal(...cpu.rotation);
      for (let a = 0; a < 3; a++) expect(g[19 + a]).toBeCloseTo(n[a], 5);
    }
  });
});
