import decodeWithCodec, { init as initCodec } from '@jsquash/webp/decode.js';
import { RelightError } from '../errors.ts';
import { malformed, readWebpInfo } from './webp-info.ts';

export { readWebpInfo, type WebpInfo } from './webp-info.ts';

/**
 * Exact WebP decoding for data textures (SOG). A browser's <img>/canvas path premultiplies alpha, and SOG keeps
 * opacity and the quaternion mode in alpha, so every byte must come back as stored: libwebp (via @jsquash/webp's
 * wasm) decodes to straight RGBA8 in Node and in a worker alike.
 */

/** A decoded image: straight (not premultiplied) RGBA8, row-major, `width·height·4` bytes. */
export interface RgbaImage {
  readonly width: number;
  readonly height: number;
  readonly data: Uint8Array;
}

type Decode = (buffer: ArrayBuffer) => Promise<ImageData>;

let wasmModule: Promise<WebAssembly.Module | null> | null = null;
let codec: Promise<Decode> | null = null;

/**
 * Where the codec's wasm comes from.
 * - Node (Vitest, the tsx CLI): the Emscripten glue would `fetch` a file: URL, which Node cannot, so we compile the
 *   file ourselves and hand the module to @jsquash/webp's own `init`. `createRequire(import.meta.url).resolve`
 *   finds it through node_modules wherever the package was installed (it has no `exports` map, so the deep path
 *   resolves); the node: modules are imported by computed names so that Vite leaves them out of browser bundles.
 * - Browser or worker: `init()` lets the glue fetch its own `new URL('webp_dec.wasm', import.meta.url)`, which
 *   Vite rewrites in the dev server (also inside pre-bundled deps) and emits or inlines in builds. A second
 *   reference of our own (a `?url` import) would put the wasm into a library build twice.
 * Returns null where the glue is to locate the file itself.
 */
async function loadWasmInNode(): Promise<WebAssembly.Module | null> {
  const isNode = typeof process === 'object' && typeof process.versions?.node === 'string';
  if (!isNode) return null;
  const moduleName = 'node:module';
  const fsName = 'node:fs/promises';
  const { createRequire } = (await import(/* @vite-ignore */ moduleName)) as typeof import('node:module');
  const { readFile } = (await import(/* @vite-ignore */ fsName)) as typeof import('node:fs/promises');
  const path = createRequire(import.meta.url).resolve('@jsquash/webp/codec/dec/webp_dec.wasm');
  return WebAssembly.compile(await readFile(path));
}

/**
 * A 1×1 lossless WebP of the pixel (1, 2, 3, 4), decoded once at start-up: it shows that the instance runs (`init`
 * itself does not wait for the wasm) and that alpha comes back straight, which premultiplication would not keep.
 */
const PROBE_WEBP = new Uint8Array([
  0x52, 0x49, 0x46, 0x46, 0x26, 0x00, 0x00, 0x00, 0x57, 0x45, 0x42, 0x50, 0x56, 0x50, 0x38, 0x4c, 0x19, 0x00, 0x00,
  0x00, 0x2f, 0x00, 0x00, 0x00, 0x10, 0x07, 0x50, 0x81, 0x54, 0x08, 0x20, 0x00, 0x0a, 0x1a, 0x02, 0x49, 0x5b, 0xbc,
  0xed, 0x8f, 0x8f, 0x88, 0xe8, 0x7f, 0x00, 0x00,
]);
const PROBE_PIXEL = [1, 2, 3, 4];

/** Initialises the codec once, lazily; a failed start is forgotten so that a later call can try again. */
function getCodec(): Promise<Decode> {
  codec ??= (async () => {
    wasmModule ??= loadWasmInNode();
    wasmModule.catch(() => {
      wasmModule = null;
    });
    const wasm = await wasmModule;
    // The package types `init` for option overrides only; at run time its first argument may be a compiled module.
    if (wasm) await (initCodec as unknown as (module: WebAssembly.Module) => Promise<void>)(wasm);
    else await initCodec();
    const decode = decodeWithCodec as unknown as Decode;
    const probe = await decode(PROBE_WEBP as unknown as ArrayBuffer);
    if (!PROBE_PIXEL.every((v, i) => probe.data[i] === v)) {
      throw new Error(`the probe pixel decoded as ${Array.from(probe.data.subarray(0, 4)).join(',')}, not 1,2,3,4`);
    }
    return decode;
  })();
  codec.catch(() => {
    codec = null;
  });
  return codec;
}

/**
 * Decodes a WebP to exact RGBA8. `maxPixels` is checked against the header first, so a tiny file declaring a
 * huge canvas is refused before the decoder allocates it. Errors are RelightErrors naming `name`:
 * 'format-malformed' for bytes libwebp rejects, 'format-unsupported' when the codec itself cannot start (a CSP).
 */
export async function decodeWebp(bytes: Uint8Array, name: string, maxPixels: number): Promise<RgbaImage> {
  const info = readWebpInfo(bytes, name);
  if (info.width * info.height > maxPixels) {
    throw malformed(name, `declares ${info.width}×${info.height} pixels, more than the ${maxPixels} expected`);
  }
  let decode: Decode;
  try {
    decode = await getCodec();
  } catch (e) {
    const why = e instanceof Error ? e.message : String(e);
    // Most often a page's Content-Security-Policy without 'wasm-unsafe-eval': SOG cannot be read there.
    throw new RelightError(
      'format-unsupported',
      `SOG's WebP decoder (WebAssembly) could not start: ${why}; a Content-Security-Policy must allow 'wasm-unsafe-eval' for SOG files`,
    );
  }
  let image: ImageData;
  try {
    // The embind wrapper copies the bytes in; a view is accepted where its types say ArrayBuffer.
    image = await decode(bytes as unknown as ArrayBuffer);
  } catch (e) {
    // A wasm trap can leave the Emscripten instance unusable: start a fresh one next time.
    codec = null;
    throw malformed(name, `could not be decoded (${e instanceof Error ? e.message : String(e)})`);
  }
  const data = new Uint8Array(image.data.buffer, image.data.byteOffset, image.data.byteLength);
  if (image.width !== info.width || image.height !== info.height || data.length !== info.width * info.height * 4) {
    throw malformed(name, `decoded to ${image.width}×${image.height}, not its header's ${info.width}×${info.height}`);
  }
  return { width: image.width, height: image.height, data };
}
