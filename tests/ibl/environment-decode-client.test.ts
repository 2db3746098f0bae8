// decodeEnvironmentOffThread where there is no Worker (Node, as for the Viewer under Dawn): the same decoders run
// in this thread, loaded on demand, with the same results and codes; an aborted signal stops it before any work.
import { describe, expect, it } from 'vitest';
import { encode as encodePng } from 'fast-png';
import { decodeEnvironmentOffThread } from '../../src/ibl/environment-decode-client.ts';
import { decodeEnvironmentBytes } from '../../src/ibl/environment-decode.ts';

const png = encodePng({ width: 4, height: 2, data: new Uint8Array(32).map((_, i) => i * 8), channels: 4 });

describe('environment decoding without a Worker', () => {
  it('gives what decodeEnvironmentBytes gives, and its codes', async () => {
    expect(typeof (globalThis as { Worker?: unknown }).Worker).toBe('undefined');
    const image = await decodeEnvironmentOffThread({ bytes: png });
    const direct = await decodeEnvironmentBytes(png);
    expect([image.format, image.width, image.height]).toEqual(['png', 4, 2]);
    expect(Array.from(image.data)).toEqual(Array.from(direct.data));
    await expect(decodeEnvironmentOffThread({ bytes: new Uint8Array([9, 9]) })).rejects.toMatchObject({
      code: 'image-unknown',
    });
  });

  it('rejects at once as aborted when the signal already fired', async () => {
    const controller = new AbortController();
    controller.abort();
    await expect(decodeEnvironmentOffThread({ bytes: png }, { signal: controller.signal })).rejects.toMatchObject({
      code: 'aborted',
    });
  });
});
