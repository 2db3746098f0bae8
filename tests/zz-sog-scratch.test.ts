import { it } from 'vitest';
import { readFileSync } from 'node:fs';
import { decodeWebp, readWebpInfo } from '../src/loader/formats/webp-decode.ts';
it('x', async () => {
  for (const f of ['means_l','means_u','quats','scales','sh0','shN_centroids','shN_labels']) {
    const b = new Uint8Array(readFileSync(`/work/main/tests/fixtures/formats/sh3-2k-sog/${f}.webp`));
    console.log(f, readWebpInfo(b, f));
    const img = await decodeWebp(b, f, 1e7);
    console.log(img.width, img.height, Array.from(img.data.slice(0, 16)));
  }
});
