/**
 * Writes the environment fixtures in tests/fixtures/environments/: one procedural 128×64 sky (blue gradient,
 * brown ground, a 60× sun) as every non-Radiance format the viewer reads: sky.png, sky.jpg, sky.webp (lossy),
 * sky-gainmap.jpg (SDR base + gain map, Adobe/UltraHDR layout) and sky.exr (HALF RGB, ZIP). Procedural, so nothing
 * is read from outside the repo. Run once after changing it:
 *   node --import tsx scripts/generate-environment-fixtures.ts
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { encode as encodePng } from 'fast-png';
import { encode as encodeJpeg } from 'jpeg-js';
import { srgbEncode, writeExr, writeGainMapJpeg, writeWebp } from '../tests/helpers/environment-writers.ts';

const W = 128,
  H = 64;
const OUT = join(import.meta.dirname, '..', 'tests', 'fixtures', 'environments');

/** Linear radiance of the sky at pixel (x, y): equirect, row 0 at the zenith. */
function sky(x: number, y: number): [number, number, number] {
  const elevation = 90 - ((y + 0.5) / H) * 180;
  const dx = Math.min(Math.abs(x - 40), W - Math.abs(x - 40)),
    dy = y - 16;
  if (dx * dx + dy * dy <= 5) return [60, 56, 48];
  if (elevation < 0) return [0.12, 0.08, 0.05];
  const t = elevation / 90;
  return [0.5 - 0.3 * t, 0.65 - 0.25 * t, 0.9];
}

export function skyRadiance(): Float32Array {
  const data = new Float32Array(W * H * 3);
  for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) data.set(sky(x, y), (y * W + x) * 3);
  return data;
}

async function main(): Promise<void> {
  mkdirSync(OUT, { recursive: true });
  const hdr = skyRadiance();
  const rgba = new Uint8Array(W * H * 4);
  for (let i = 0; i < W * H; i++) {
    for (let c = 0; c < 3; c++) rgba[i * 4 + c] = Math.round(srgbEncode(hdr[i * 3 + c]!) * 255);
    rgba[i * 4 + 3] = 255;
  }
  writeFileSync(join(OUT, 'sky.png'), encodePng({ width: W, height: H, data: rgba, channels: 4 }));
  writeFileSync(join(OUT, 'sky.jpg'), encodeJpeg({ width: W, height: H, data: rgba }, 90).data);
  writeFileSync(join(OUT, 'sky.webp'), await writeWebp(W, H, rgba, false));
  writeFileSync(
    join(OUT, 'sky-gainmap.jpg'),
    writeGainMapJpeg(hdr, W, H, {
      gainMapMin: 0,
      gainMapMax: 6,
      gamma: 1,
      offsetSdr: 1 / 64,
      offsetHdr: 1 / 64,
      hdrCapacityMin: 0,
      hdrCapacityMax: 6,
    }),
  );
  const channel = (c: number) => ({
    name: 'RGB'[c]!,
    type: 'half' as const,
    values: hdr.filter((_, i) => i % 3 === c),
  });
  writeFileSync(join(OUT, 'sky.exr'), writeExr(W, H, [0, 1, 2].map(channel), 'zip'));
}

await main();
