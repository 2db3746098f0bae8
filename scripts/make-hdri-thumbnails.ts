// Writes the demo's environment thumbnails, public/hdri/thumbnails/<name>.webp, from the bundled panoramas:
//   node --import tsx scripts/make-hdri-thumbnails.ts
// Run once when a panorama is added or changed; the thumbnails are committed, so the demo page shows them without
// fetching and decoding eight 0.5 MB .hdr files. Each one is the equirect box-filtered in linear light, then put
// through the viewer's own display transform (PBR Neutral at 0 EV, sRGB: src/render/tonemap.ts), so it looks like
// the sky the viewer draws behind the product.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import encodeWebp, { init as initWebpEncoder } from '@jsquash/webp/encode.js';
import { decodeRgbe } from '../src/ibl/rgbe/rgbe-decoder.ts';
import type { HdrImage } from '../src/ibl/rgbe/rgbe-image.ts';
import { DEFAULT_TONE_MAP, displayFromLinear } from '../src/render/tonemap.ts';
import { BUNDLED_HDRIS } from '../src/viewer/environment-source.ts';

const root = resolve(fileURLToPath(new URL('..', import.meta.url)));
const outDir = join(root, 'public/hdri/thumbnails');
/** 2:1 like the equirects; shown at 96×48 CSS px, so sharp on 2× screens. */
export const THUMBNAIL_WIDTH = 192,
  THUMBNAIL_HEIGHT = 96;
const WEBP_QUALITY = 82;

/** Mean linear radiance of each output pixel's block of source texels, then the display transform, as RGBA8. */
export function thumbnailPixels(image: HdrImage, width: number, height: number): Uint8ClampedArray {
  const out = new Uint8ClampedArray(width * height * 4);
  for (let y = 0; y < height; y++) {
    const y0 = Math.floor((y * image.height) / height),
      y1 = Math.max(y0 + 1, Math.floor(((y + 1) * image.height) / height));
    for (let x = 0; x < width; x++) {
      const x0 = Math.floor((x * image.width) / width),
        x1 = Math.max(x0 + 1, Math.floor(((x + 1) * image.width) / width));
      const sum = [0, 0, 0];
      for (let sy = y0; sy < y1; sy++) {
        for (let sx = x0; sx < x1; sx++) {
          const i = (sy * image.width + sx) * 3;
          // Non-finite or negative texels (a damaged file) count as black rather than spread NaN.
          for (let c = 0; c < 3; c++) sum[c] += Number.isFinite(image.data[i + c]) ? Math.max(0, image.data[i + c]) : 0;
        }
      }
      const n = (y1 - y0) * (x1 - x0);
      const display = displayFromLinear([sum[0] / n, sum[1] / n, sum[2] / n], 0, DEFAULT_TONE_MAP);
      const o = (y * width + x) * 4;
      for (let c = 0; c < 3; c++) out[o + c] = Math.round(display[c] * 255);
      out[o + 3] = 255;
    }
  }
  return out;
}

async function startEncoder(): Promise<void> {
  // Node cannot fetch the codec's file: URL itself, so compile the build the glue will pick: the SIMD one wherever
  // the engine validates SIMD code (the glue's own feature test), else the plain one.
  const read = (file: string) =>
    readFileSync(createRequire(import.meta.url).resolve(`@jsquash/webp/codec/enc/${file}`));
  const simdBuild = read('webp_enc_simd.wasm');
  const wasm = WebAssembly.validate(simdBuild) ? simdBuild : read('webp_enc.wasm');
  await initWebpEncoder(await WebAssembly.compile(wasm));
}

async function main(): Promise<void> {
  await startEncoder();
  mkdirSync(outDir, { recursive: true });
  for (const name of BUNDLED_HDRIS) {
    const image = decodeRgbe(new Uint8Array(readFileSync(join(root, 'public/hdri', `${name}.hdr`))));
    const data = thumbnailPixels(image, THUMBNAIL_WIDTH, THUMBNAIL_HEIGHT);
    const webp = await encodeWebp(
      { data, width: THUMBNAIL_WIDTH, height: THUMBNAIL_HEIGHT, colorSpace: 'srgb' } as ImageData,
      { quality: WEBP_QUALITY },
    );
    const file = join(outDir, `${name}.webp`);
    writeFileSync(file, new Uint8Array(webp));
    process.stdout.write(`${relative(root, file)}: ${(webp.byteLength / 1024).toFixed(1)} KB\n`);
  }
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) await main();
