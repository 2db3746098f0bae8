import { RelightError } from '../../errors.ts';

/**
 * Finds the gain map of an UltraHDR / Adobe gain-map JPEG: the primary image's MPF index (CIPA DC-007, APP2 "MPF")
 * names the second JPEG in the file, and that image's XMP carries the hdrgm:* parameters
 * (https://helpx.adobe.com/camera-raw/using/gain-map.html, Gain Map spec 1.0; the same fields as ISO 21496-1).
 * Only the XMP form of the metadata is read; a JPEG with no MPF-indexed gain map is a plain photo.
 */

/** The hdrgm:* parameters, per channel (a single value in the XMP applies to all three). Log values are log2. */
export interface GainMapMetadata {
  readonly gainMapMin: readonly [number, number, number];
  readonly gainMapMax: readonly [number, number, number];
  readonly gamma: readonly [number, number, number];
  readonly offsetSdr: readonly [number, number, number];
  readonly offsetHdr: readonly [number, number, number];
  readonly hdrCapacityMin: number;
  readonly hdrCapacityMax: number;
  readonly baseRenditionIsHdr: boolean;
}

export interface GainMapJpeg {
  /** The whole file (its primary image is the SDR base). */
  readonly base: Uint8Array;
  /** The gain map's own JPEG, a view into the file. */
  readonly gainMap: Uint8Array;
  readonly metadata: GainMapMetadata;
}

/** Stops a hostile file from making the boost overflow float32: 2^32 is already far past any display. */
const MAX_LOG2_BOOST = 32;

const bad = (what: string) => new RelightError('gainmap-malformed', `gain-map JPEG ${what}`);

interface JpegSegment {
  readonly marker: number;
  /** Payload: after the two length bytes. */
  readonly start: number;
  readonly end: number;
}

/** The marker segments before the first scan (SOS), where APPn metadata lives. */
function headerSegments(bytes: Uint8Array): JpegSegment[] {
  const segments: JpegSegment[] = [];
  let at = 2;
  while (at + 4 <= bytes.length) {
    if (bytes[at] !== 0xff) return segments;
    const marker = bytes[at + 1]!;
    if (marker === 0xff) {
      at++; // fill byte
      continue;
    }
    if (marker === 0xda || marker === 0xd9) return segments;
    const length = (bytes[at + 2]! << 8) | bytes[at + 3]!;
    if (length < 2 || at + 2 + length > bytes.length) return segments;
    segments.push({ marker, start: at + 4, end: at + 2 + length });
    at += 2 + length;
  }
  return segments;
}

const ascii = (b: Uint8Array, at: number, n: number) => String.fromCharCode(...b.subarray(at, at + n));
const XMP_NS = 'http://ns.adobe.com/xap/1.0/\0';

/** The XMP packet of a JPEG (APP1 with the XMP namespace), as text; '' when there is none. */
export function jpegXmp(bytes: Uint8Array): string {
  for (const s of headerSegments(bytes)) {
    if (s.marker === 0xe1 && s.end - s.start > XMP_NS.length && ascii(bytes, s.start, XMP_NS.length) === XMP_NS) {
      return new TextDecoder().decode(bytes.subarray(s.start + XMP_NS.length, s.end));
    }
  }
  return '';
}

/** Byte ranges of the images an MPF index lists (offsets from its TIFF header; the first image is at 0). */
function mpfImages(bytes: Uint8Array): { offset: number; size: number }[] {
  for (const s of headerSegments(bytes)) {
    if (s.marker !== 0xe2 || s.end - s.start < 16 || ascii(bytes, s.start, 4) !== 'MPF\0') continue;
    const tiff = s.start + 4;
    const view = new DataView(bytes.buffer, bytes.byteOffset + tiff, s.end - tiff);
    const order = ascii(bytes, tiff, 2);
    if (order !== 'II' && order !== 'MM') throw bad('has an MPF index without a TIFF byte order');
    const le = order === 'II';
    const ifd = view.getUint32(4, le);
    if (ifd + 2 > view.byteLength) throw bad('has an MPF index cut short');
    const count = view.getUint16(ifd, le);
    for (let e = 0; e < count; e++) {
      const entry = ifd + 2 + e * 12;
      if (entry + 12 > view.byteLength) throw bad('has an MPF index cut short');
      if (view.getUint16(entry, le) !== 0xb002) continue;
      const n = view.getUint32(entry + 4, le);
      const at = view.getUint32(entry + 8, le);
      if (n % 16 !== 0 || at + n > view.byteLength) throw bad('has an MP entry table that does not fit its segment');
      const images: { offset: number; size: number }[] = [];
      for (let i = 0; i < n / 16; i++) {
        const size = view.getUint32(at + i * 16 + 4, le);
        const offset = view.getUint32(at + i * 16 + 8, le);
        images.push({ offset: i === 0 ? 0 : tiff + offset, size });
      }
      return images;
    }
  }
  return [];
}

/** One hdrgm field: an attribute `hdrgm:Name="v"` or an element holding a value or an rdf:Seq of three. */
function field(xmp: string, name: string): string[] | null {
  const attribute = new RegExp(`hdrgm:${name}\\s*=\\s*["']([^"']*)["']`).exec(xmp);
  if (attribute) return [attribute[1]!.trim()];
  const element = new RegExp(`<hdrgm:${name}>([\\s\\S]*?)</hdrgm:${name}>`).exec(xmp);
  if (!element) return null;
  const items = [...element[1]!.matchAll(/<rdf:li[^>]*>([^<]*)<\/rdf:li>/g)].map((m) => m[1]!.trim());
  return items.length > 0 ? items : [element[1]!.trim()];
}

function numbers(xmp: string, name: string, fallback: number): [number, number, number] {
  const values = field(xmp, name);
  if (!values) return [fallback, fallback, fallback];
  if (values.length !== 1 && values.length !== 3) throw bad(`has ${values.length} values for hdrgm:${name} (1 or 3)`);
  const v = values.map(Number);
  if (!v.every(Number.isFinite)) throw bad(`has hdrgm:${name} = "${values.join(', ')}", not a number`);
  return values.length === 1 ? [v[0]!, v[0]!, v[0]!] : [v[0]!, v[1]!, v[2]!];
}

/** Reads and checks the hdrgm:* fields (defaults per the spec where a field is absent); null when there are none. */
export function parseGainMapXmp(xmp: string): GainMapMetadata | null {
  if (!/hdrgm:Version/.test(xmp) || field(xmp, 'GainMapMax') === null) return null;
  const gainMapMin = numbers(xmp, 'GainMapMin', 0);
  const gainMapMax = numbers(xmp, 'GainMapMax', 1);
  const gamma = numbers(xmp, 'Gamma', 1);
  const offsetSdr = numbers(xmp, 'OffsetSDR', 1 / 64);
  const offsetHdr = numbers(xmp, 'OffsetHDR', 1 / 64);
  const hdrCapacityMin = numbers(xmp, 'HDRCapacityMin', 0)[0];
  const hdrCapacityMax = numbers(xmp, 'HDRCapacityMax', 1)[0];
  const isHdr = field(xmp, 'BaseRenditionIsHDR')?.[0]?.toLowerCase();
  if (isHdr !== undefined && isHdr !== 'true' && isHdr !== 'false') {
    throw bad(`has hdrgm:BaseRenditionIsHDR = "${isHdr}", not True or False`);
  }
  for (let c = 0; c < 3; c++) {
    if (gainMapMax[c]! < gainMapMin[c]!) throw bad('has hdrgm:GainMapMax below hdrgm:GainMapMin');
    if (Math.abs(gainMapMin[c]!) > MAX_LOG2_BOOST || Math.abs(gainMapMax[c]!) > MAX_LOG2_BOOST) {
      throw bad(`asks for a boost beyond 2^${MAX_LOG2_BOOST} (hdrgm:GainMapMin/Max are log2)`);
    }
    if (!(gamma[c]! > 0)) throw bad('has hdrgm:Gamma ≤ 0');
    if (!(offsetSdr[c]! >= 0 && offsetHdr[c]! >= 0 && offsetSdr[c]! <= 1 && offsetHdr[c]! <= 1)) {
      throw bad('has hdrgm:OffsetSDR/OffsetHDR outside 0 … 1');
    }
  }
  if (!(hdrCapacityMax > hdrCapacityMin && hdrCapacityMin >= 0)) {
    throw bad('has hdrgm:HDRCapacityMax not above hdrgm:HDRCapacityMin ≥ 0');
  }
  return {
    gainMapMin,
    gainMapMax,
    gamma,
    offsetSdr,
    offsetHdr,
    hdrCapacityMin,
    hdrCapacityMax,
    baseRenditionIsHdr: isHdr === 'true',
  };
}

/** The gain map of a JPEG, or null for a plain JPEG (no MPF index or no image in it with hdrgm metadata). */
export function findGainMap(bytes: Uint8Array): GainMapJpeg | null {
  const images = mpfImages(bytes);
  for (const image of images.slice(1)) {
    if (image.offset + image.size > bytes.length || image.size < 4)
      throw bad('has an MPF image past the end of the file');
    const jpeg = bytes.subarray(image.offset, image.offset + image.size);
    if (jpeg[0] !== 0xff || jpeg[1] !== 0xd8) throw bad('has an MPF entry that does not point at a JPEG');
    const metadata = parseGainMapXmp(jpegXmp(jpeg));
    if (metadata) return { base: bytes, gainMap: jpeg, metadata };
  }
  return null;
}
