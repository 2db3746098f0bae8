/**
 * True when the bytes start with the OpenEXR magic number. On its own, so format detection does not load the
 * decoder and its zlib.
 */
export function isExr(bytes: Uint8Array): boolean {
  return bytes.length >= 4 && bytes[0] === 0x76 && bytes[1] === 0x2f && bytes[2] === 0x31 && bytes[3] === 0x01;
}
