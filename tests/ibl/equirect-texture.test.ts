import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { createEquirectTexture } from '../../src/ibl/equirect-texture.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';

/**
 * The equirect upload (src/ibl/equirect-texture.ts): every texel is its pixel × scale in f16, finite and non-negative,
 * alpha 1, whatever the chunking of the rows (the upload encodes a bounded number of rows at a time).
 */

const WIDTH = 37,
  HEIGHT = 29;
const SPECIAL = [Number.NaN, -3, -0, Number.POSITIVE_INFINITY, Number.NEGATIVE_INFINITY, 1e6, 65504, 70000, 1e-6, 3e-8];

function testMap(): HdrImage {
  const data = new Float32Array(WIDTH * HEIGHT * 3);
  for (let i = 0; i < data.length; i++)
    data[i] = i % 7 === 3 ? SPECIAL[((i / 7) % SPECIAL.length) | 0] : ((i * 2654435761) % 1000) / 97;
  return { width: WIDTH, height: HEIGHT, data };
}

/** What a texel must hold: NaN and negatives 0, the rest × scale clamped to the f16 maximum, to f16 rounding. */
function expected(v: number, scale: number): number {
  if (!(v > 0)) return 0;
  return Math.min(v * scale, 65504);
}

/** The texture is sampled, never copied from (no COPY_SRC): read it back through textureLoad in a compute pass. */
async function readTexels(device: GPUDevice, texture: GPUTexture): Promise<Float32Array> {
  const { width, height } = texture;
  const code = `
    @group(0) @binding(0) var src: texture_2d<f32>;
    @group(0) @binding(1) var<storage, read_write> dst: array<vec4f>;
    @compute @workgroup_size(8, 8) fn main(@builtin(global_invocation_id) id: vec3u) {
      if (id.x < ${width}u && id.y < ${height}u) { dst[id.y * ${width}u + id.x] = textureLoad(src, vec2u(id.xy), 0); }
    }`;
  const pipeline = device.createComputePipeline({
    layout: 'auto',
    compute: { module: device.createShaderModule({ code }), entryPoint: 'main' },
  });
  const size = width * height * 16;
  const out = device.createBuffer({ size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
  const staging = device.createBuffer({ size, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
  const encoder = device.createCommandEncoder();
  const pass = encoder.beginComputePass();
  pass.setPipeline(pipeline);
  pass.setBindGroup(
    0,
    device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: texture.createView() },
        { binding: 1, resource: { buffer: out } },
      ],
    }),
  );
  pass.dispatchWorkgroups(Math.ceil(width / 8), Math.ceil(height / 8));
  pass.end();
  encoder.copyBufferToBuffer(out, 0, staging, 0, size);
  device.queue.submit([encoder.finish()]);
  await staging.mapAsync(GPUMapMode.READ);
  const texels = new Float32Array(staging.getMappedRange().slice(0));
  out.destroy();
  staging.destroy();
  return texels;
}

describe('createEquirectTexture (GPU, Safari-like device)', () => {
  let device: GPUDevice;
  beforeAll(async () => {
    ({ device } = await createSafariLikeDevice('equirect-texture'));
  }, 60_000);
  afterAll(() => device?.destroy());

  const upload = async (image: HdrImage, scale: number, chunkTexels?: number) => {
    const texture = await withErrorScopes(device, 'equirect upload', () =>
      createEquirectTexture(device, image, scale, chunkTexels),
    );
    try {
      return await readTexels(device, texture);
    } finally {
      texture.destroy();
    }
  };

  for (const scale of [1, 4, 1 / 8]) {
    it(`stores pixel × ${scale} sanitised to f16 in every texel, the same in one chunk as in chunks of 2 rows (the last one short)`, async () => {
      const image = testMap();
      const whole = await upload(image, scale);
      const chunked = await upload(image, scale, 2 * WIDTH + 5);
      expect(Array.from(chunked)).toEqual(Array.from(whole));
      for (let t = 0; t < WIDTH * HEIGHT; t++) {
        for (let c = 0; c < 3; c++) {
          const want = expected(image.data[3 * t + c], scale);
          // f16: 11 significant bits; below 2^-14 its subnormal step 2^-24.
          expect(Math.abs(chunked[4 * t + c] - want)).toBeLessThanOrEqual(Math.max(want * 2 ** -11, 2 ** -25));
        }
        expect(chunked[4 * t + 3]).toBe(1);
      }
    });
  }

  it("leaves the caller's pixels as they were", async () => {
    const image = testMap();
    const before = Float32Array.from(image.data);
    await upload(image, 4, WIDTH);
    expect(Array.from(image.data).map(String)).toEqual(Array.from(before).map(String));
  });
});
