import { RelightError } from '../../errors.ts';
import { maxSplatsOf, noUsableSplats, throwIfAborted } from './decode-guards.ts';
import type { UpAxis } from '../../format/up-axis.ts';
import {
  gunzipBounded,
  gzipDeclaredSize,
  gunzipPrefix,
  isGzip,
  zstdDecompressBounded,
  zstdMaxDecompressedSize,
} from './bounded-inflate.ts';
import { canonicalRowLayout, logit } from './canonical-row.ts';
import type { SplatFormatReader } from './splat-format.ts';

/**
 * Niantic's SPZ (https://github.com/nianticlabs/spz, README "File Format" and src/cc/load-spz.cc).
 * - Versions 2 and 3: one gzip stream of a 16-byte header (magic "NGSP", version, count, SH degree, fractional
 *   bits, flags, reserved), then attribute-major blocks: positions (3 × 24-bit fixed point), alphas (u8),
 *   colours (u8), scales (u8, log), rotations (v2: 3 bytes xyz; v3: 4 bytes smallest-three), SH (u8,
 *   coefficient-major with the colour channel inner). Extension records may follow the SH block.
 * - Version 4: a plaintext 32-byte header (adds the stream count and the table of contents' offset), extension
 *   records up to the TOC, a TOC of (compressed, uncompressed) u64 pairs, then one zstd stream per block.
 * Data is stored in RUB (+Y up) unless an SPZ_ADOBE_coordinate_system extension names another frame.
 */

const NAME = 'SPZ';
const MAGIC = 0x5053474e; // "NGSP" little-endian
const LEGACY_HEADER_BYTES = 16;
const V4_HEADER_BYTES = 32;
const FLAG_ANTIALIASED = 0x1;
const FLAG_EXTENSIONS = 0x2;
/** SPZ stores the degree-0 SH coefficient as colour byte / 255 = 0.5 + 0.15 · f_dc (not C0). */
const COLOR_SCALE = 0.15;
/** Bytes of SH per splat by degree (all three channels); degree 4 is valid SPZ but beyond our row (≤ 3). */
const SH_BYTES = [0, 9, 24, 45, 72];
/** Trailing bytes a legacy stream may carry after its blocks (extension records) beyond what the count needs. */
const LEGACY_TRAILER_SLACK = 1024 * 1024;
/** Deflate inflates one byte to at most 1032 (see bounded-inflate.ts). */
const DEFLATE_MAX_RATIO = 1032;
const EXTENSION_COORDINATE_SYSTEM = 0xadbe0003;

const STREAM_NAMES = ['position', 'alpha', 'colour', 'scale', 'rotation', 'SH'] as const;

interface SpzHeader {
  readonly version: number;
  readonly count: number;
  readonly shDegree: number;
  readonly fractionalBits: number;
  readonly flags: number;
}

/** The decompressed blocks, in file order, plus what the extensions say about the frame. */
interface SpzBlocks {
  readonly header: SpzHeader;
  /** positions, alphas, colours, scales, rotations, SH. */
  readonly streams: readonly Uint8Array[];
  readonly upAxis: UpAxis | null;
}

const count = (n: number): string => n.toLocaleString('en-US');

const sizeText = (n: number): string => {
  if (n < 1024) return `${n}-byte`;
  if (n < 1024 * 1024) return `${(n / 1024).toFixed(1)} kB`;
  if (n < 1024 * 1024 * 1024) return `${(n / (1024 * 1024)).toFixed(1)} MB`;
  return `${(n / (1024 * 1024 * 1024)).toFixed(2)} GB`;
};

const u32 = (b: Uint8Array, o: number): number => (b[o] | (b[o + 1] << 8) | (b[o + 2] << 16) | (b[o + 3] << 24)) >>> 0;

/** Byte sizes of the six blocks for `count` splats, in file order. */
function blockSizes(h: SpzHeader): number[] {
  return [9, 1, 3, 3, h.version === 2 ? 3 : 4, SH_BYTES[h.shDegree]].map((perSplat) => perSplat * h.count);
}

const bytesPerSplat = (h: SpzHeader): number => blockSizes({ ...h, count: 1 }).reduce((a, b) => a + b, 0);

/** The 16 bytes every version shares, checked for what the decoder relies on. */
function parseHeader(b: Uint8Array, where: string): SpzHeader {
  if (u32(b, 0) !== MAGIC) {
    throw new RelightError('format-unknown', `not an SPZ file: ${where} does not start with "NGSP"`);
  }
  const version = u32(b, 4);
  if (version < 2 || version > 4) {
    const why = version === 1 ? ' (it stored float16 positions and was never released)' : '';
    throw new RelightError(
      'format-unsupported-version',
      `${NAME} version ${version} is not supported${why}; ` + 'versions 2 to 4 are',
    );
  }
  const shDegree = b[12];
  if (shDegree === 4) {
    throw new RelightError('format-unsupported', `${NAME} file has SH degree 4; the viewer reads degrees 0 to 3`);
  }
  if (shDegree > 4) {
    throw new RelightError('format-malformed', `${NAME} header declares SH degree ${shDegree} (0 to 4)`);
  }
  const flags = b[14];
  if (flags & ~(FLAG_ANTIALIASED | FLAG_EXTENSIONS)) {
    throw new RelightError(
      'format-unsupported',
      `${NAME} header has unknown flag bits ` +
        `0x${(flags & ~3).toString(16)} (known: 0x1 antialiased, 0x2 extensions), which may change its layout`,
    );
  }
  const n = u32(b, 8);
  if (n === 0) throw new RelightError('format-malformed', `${NAME} header declares no splats`);
  return { version, count: n, shDegree, fractionalBits: b[13], flags };
}

function checkCount(h: SpzHeader, maxSplats: number): void {
  if (h.count > maxSplats) {
    throw new RelightError(
      'format-too-many-splats',
      `${NAME} header declares ${count(h.count)} splats; ` + `the limit is ${count(maxSplats)}`,
    );
  }
}

/**
 * Up axis from the extension records in `zone` ([u32 type][u32 length][payload], extensions/README.md): the
 * SPZ_ADOBE_coordinate_system record names the stored frame; without it (or with 0, unspecified) null: the spec says
 * RUB, which the reader passes on as a lean for the guess instead. Unknown records are
 * skipped by length and a cut-off record ends the list, as the reference reader does.
 */
function upAxisFromExtensions(zone: Uint8Array): UpAxis | null {
  let axis: UpAxis | null = null;
  for (let at = 0; at + 8 <= zone.length; ) {
    const type = u32(zone, at);
    const length = u32(zone, at + 4);
    if (length > zone.length - at - 8) break;
    if (type === EXTENSION_COORDINATE_SYSTEM && length >= 4) axis = axisOfFrame(u32(zone, at + 8));
    at += 8 + length;
  }
  return axis;
}

/**
 * The up axis of each of the reference's 16 named frames (src/cc/splat-types.h CoordinateSystem, 1 = LDB …
 * 16 = RBU): the letters give +X, +Y, +Z. Z down has no UpAxis (null); 0 or an unknown value means RUB.
 */
const FRAME_UP: readonly (UpAxis | null)[] = [
  '-y',
  '-y',
  'y',
  'y',
  '-y',
  '-y',
  'y',
  'y', // LDB RDB LUB RUB LDF RDF LUF RUF
  null,
  null,
  'z',
  'z',
  null,
  null,
  'z',
  'z', // LFD RFD LFU RFU LBD RBD LBU RBU
];

function axisOfFrame(frame: number): UpAxis | null {
  return frame >= 1 && frame <= 16 ? FRAME_UP[frame - 1] : null;
}

/** Versions 2 and 3 (or 4 in the legacy container, which the reference also reads): 16-byte header then blocks. */
function legacyBlocks(data: Uint8Array, h: SpzHeader, where: string): SpzBlocks {
  const sizes = blockSizes(h);
  const need = LEGACY_HEADER_BYTES + sizes.reduce((a, b) => a + b, 0);
  if (data.length < need) {
    throw new RelightError(
      'format-truncated',
      `${NAME} header declares ${count(h.count)} splats (${count(need)} ` +
        `bytes), but ${where} holds ${count(data.length)} bytes, room for ${count(
          Math.max(0, Math.floor((data.length - LEGACY_HEADER_BYTES) / bytesPerSplat(h))),
        )}`,
    );
  }
  const streams: Uint8Array[] = [];
  let at = LEGACY_HEADER_BYTES;
  for (const size of sizes) {
    streams.push(data.subarray(at, at + size));
    at += size;
  }
  const upAxis = h.flags & FLAG_EXTENSIONS ? upAxisFromExtensions(data.subarray(at)) : null;
  return { header: h, streams, upAxis };
}

function gzipBlocks(bytes: Uint8Array, maxSplats: number): SpzBlocks {
  const what = `${NAME} file`;
  const head = gunzipPrefix(bytes, LEGACY_HEADER_BYTES, what, true);
  if (head.length < LEGACY_HEADER_BYTES) {
    throw new RelightError(
      'format-truncated',
      `${NAME} gzip stream inflates to ${head.length} bytes, ` + `less than its ${LEGACY_HEADER_BYTES}-byte header`,
    );
  }
  const h = parseHeader(head, 'the inflated gzip stream');
  checkCount(h, maxSplats);
  const need = LEGACY_HEADER_BYTES + bytesPerSplat(h) * h.count;
  // Refuse a count no stream of this size can hold before inflating anything more.
  const most = (bytes.length - 18) * DEFLATE_MAX_RATIO;
  if (need > most) {
    throw new RelightError(
      'format-truncated',
      `${NAME} header declares ${count(h.count)} splats, but the ` +
        `${sizeText(bytes.length)} gzip stream inflates to at most ${count(most)} bytes, room for at most ` +
        `${count(Math.floor(Math.max(0, most - LEGACY_HEADER_BYTES) / bytesPerSplat(h)))}`,
    );
  }
  // A valid stream's trailer (ISIZE, the size mod 2³²) lies between what the count needs and that plus the slack.
  // Outside it the stream is short, padded, altered or a bomb, an error whichever: said before inflating any of it.
  const declared = gzipDeclaredSize(bytes);
  if (need + LEGACY_TRAILER_SLACK < 2 ** 32 && declared < need) {
    throw new RelightError(
      'format-truncated',
      `${NAME} header declares ${count(h.count)} splats, but its gzip trailer declares ${count(declared)} ` +
        `inflated bytes, room for ${count(Math.floor(Math.max(0, declared - LEGACY_HEADER_BYTES) / bytesPerSplat(h)))}`,
    );
  }
  if (need + LEGACY_TRAILER_SLACK < 2 ** 32 && declared > need + LEGACY_TRAILER_SLACK) {
    throw new RelightError(
      'archive-corrupt',
      `${NAME} header declares ${count(h.count)} splats (${count(need)} bytes), but its gzip trailer declares ` +
        `${count(declared)} inflated bytes: the file is truncated, altered or a decompression bomb`,
    );
  }
  const data = gunzipBounded(bytes, need + LEGACY_TRAILER_SLACK, what);
  return legacyBlocks(data, h, 'the inflated gzip stream');
}

function v4Blocks(bytes: Uint8Array, h: SpzHeader): SpzBlocks {
  if (bytes.length < V4_HEADER_BYTES) {
    throw new RelightError(
      'format-truncated',
      `${NAME} file of ${bytes.length} bytes ends inside its ` + `${V4_HEADER_BYTES}-byte header`,
    );
  }
  const numStreams = bytes[15];
  const toc = u32(bytes, 16);
  const sizes = blockSizes(h);
  // The writer leaves out empty blocks (SH at degree 0).
  const present = sizes.map((s, i) => ({ size: s, name: STREAM_NAMES[i] })).filter((s) => s.size > 0);
  if (numStreams !== present.length) {
    throw new RelightError(
      'format-malformed',
      `${NAME} header declares ${numStreams} streams; SH degree ` + `${h.shDegree} needs ${present.length}`,
    );
  }
  if (toc < V4_HEADER_BYTES) {
    throw new RelightError('format-malformed', `${NAME} table of contents at byte ${toc} overlaps the header`);
  }
  const dataStart = toc + 16 * numStreams;
  if (dataStart > bytes.length) {
    throw new RelightError(
      'format-truncated',
      `${NAME} file of ${count(bytes.length)} bytes ends inside its ` +
        `table of contents (bytes ${toc} to ${dataStart})`,
    );
  }
  const entries = present.map((s, i) => {
    const e = toc + 16 * i;
    if (u32(bytes, e + 4) !== 0 || u32(bytes, e + 12) !== 0) {
      throw new RelightError('format-malformed', `${NAME} ${s.name} stream has a size of 4 GB or more`);
    }
    const compressed = u32(bytes, e);
    const uncompressed = u32(bytes, e + 8);
    if (uncompressed !== s.size) {
      throw new RelightError(
        'format-malformed',
        `${NAME} table of contents gives the ${s.name} stream ` +
          `${count(uncompressed)} bytes, but the header's ${count(h.count)} splats need ${count(s.size)}`,
      );
    }
    return { ...s, compressed };
  });
  const total = entries.reduce((a, e) => a + e.compressed, 0);
  if (dataStart + total > bytes.length) {
    throw new RelightError(
      'format-truncated',
      `${NAME} streams need ${count(total)} bytes after byte ` +
        `${dataStart}, but the file ends ${count(bytes.length - dataStart)} bytes after it`,
    );
  }
  if (dataStart + total < bytes.length) {
    throw new RelightError(
      'format-malformed',
      `${NAME} file has ${count(bytes.length - dataStart - total)} ` + 'bytes after its last stream',
    );
  }
  let at = dataStart;
  const streams = entries.map((e) => {
    const compressed = bytes.subarray(at, at + e.compressed);
    at += e.compressed;
    const what = `${NAME} ${e.name} stream`;
    // Refuse a count the compressed bytes cannot hold before allocating for it.
    const most = zstdMaxDecompressedSizeOf(compressed, what);
    if (most < e.size) {
      const per = e.size / h.count;
      throw new RelightError(
        'format-truncated',
        `${NAME} header declares ${count(h.count)} splats, but its ` +
          `${sizeText(e.compressed)} ${e.name} stream decompresses to at most ${count(most)} bytes, room for ` +
          `${count(Math.floor(most / per))}`,
      );
    }
    const out = zstdDecompressBounded(compressed, e.size, what);
    if (out.length !== e.size) {
      throw new RelightError(
        'format-truncated',
        `${what} decompresses to ${count(out.length)} bytes; ` + `${count(h.count)} splats need ${count(e.size)}`,
      );
    }
    return out;
  });
  // Restore the empty SH block so the streams line up with the legacy layout.
  while (streams.length < sizes.length) streams.push(new Uint8Array(0));
  const upAxis = h.flags & FLAG_EXTENSIONS ? upAxisFromExtensions(bytes.subarray(V4_HEADER_BYTES, toc)) : null;
  return { header: h, streams, upAxis };
}

/** zstdMaxDecompressedSize with the stream named in its message. */
function zstdMaxDecompressedSizeOf(bytes: Uint8Array, what: string): number {
  try {
    return zstdMaxDecompressedSize(bytes);
  } catch (e) {
    if (e instanceof RelightError) throw new RelightError(e.code, e.message.replace(/^zstd stream/, what));
    throw e;
  }
}

function rawBlocks(bytes: Uint8Array, maxSplats: number): SpzBlocks {
  if (bytes.length === 0) throw new RelightError('format-truncated', `${NAME} file is empty`);
  if (bytes.length < 4 || u32(bytes, 0) !== MAGIC) {
    throw new RelightError('format-unknown', 'not an SPZ file: it starts with neither "NGSP" nor gzip\'s 1f 8b');
  }
  if (bytes.length < LEGACY_HEADER_BYTES) {
    throw new RelightError('format-truncated', `${NAME} file of ${bytes.length} bytes ends inside its header`);
  }
  const h = parseHeader(bytes, 'the file');
  checkCount(h, maxSplats);
  // Versions 2 and 3 are gzip-wrapped; a plaintext one is read as the inflated stream it would hold.
  return h.version >= 4 ? v4Blocks(bytes, h) : legacyBlocks(bytes, h, 'the file');
}

/** Decodes an SPZ file (any container above) into canonical rows; see canonical-row.ts. */
export const readSpz: SplatFormatReader = async (bytes, makeSink, options) => {
  const maxSplats = maxSplatsOf(options);
  throwIfAborted(options.signal);
  const { header: h, streams, upAxis } = isGzip(bytes) ? gzipBlocks(bytes, maxSplats) : rawBlocks(bytes, maxSplats);
  throwIfAborted(options.signal);
  const [positions, alphas, colors, scales, rotations, sh] = streams;

  const layout = canonicalRowLayout('3dgs', h.shDegree);
  const sink = makeSink(layout.map, h.count);
  const row = new Float64Array(layout.width);
  const positionScale = 2 ** -h.fractionalBits;
  const perChannel = layout.shRestPerChannel;
  const shPerSplat = 3 * perChannel;
  const rot = layout.rotation;
  const quat = new Float64Array(4); // x, y, z, w as SPZ orders them
  for (let i = 0; i < h.count; i++) {
    if ((i & 0xffff) === 0xffff) throwIfAborted(options.signal);
    for (let a = 0; a < 3; a++) {
      const p = 9 * i + 3 * a;
      // 24-bit two's complement: shift the sign bit into bit 31 and back.
      const fixed = ((positions[p] | (positions[p + 1] << 8) | (positions[p + 2] << 16)) << 8) >> 8;
      row[a] = fixed * positionScale;
      row[layout.dc + a] = (colors[3 * i + a] / 255 - 0.5) / COLOR_SCALE;
      row[layout.scale + a] = scales[3 * i + a] / 16 - 10;
    }
    row[layout.opacity] = logit(alphas[i] / 255);
    if (h.version === 2) {
      // x, y, z as bytes over [−1, 1], w ≥ 0 from the unit length.
      let sum = 0;
      for (let a = 0; a < 3; a++) {
        const v = rotations[3 * i + a] / 127.5 - 1;
        quat[a] = v;
        sum += v * v;
      }
      quat[3] = Math.sqrt(Math.max(0, 1 - sum));
    } else {
      // Smallest three: 2 bits name the largest component (stored positive, so implied), then each other
      // component from the last down as a sign bit and 9-bit magnitude over [0, 1/√2], lowest bits last.
      let packed = u32(rotations, 4 * i);
      const largest = packed >>> 30;
      let sum = 0;
      for (let c = 3; c >= 0; c--) {
        if (c === largest) continue;
        const magnitude = ((packed & 511) * Math.SQRT1_2) / 511;
        quat[c] = (packed >>> 9) & 1 ? -magnitude : magnitude;
        sum += magnitude * magnitude;
        packed >>>= 10;
      }
      quat[largest] = Math.sqrt(Math.max(0, 1 - sum));
    }
    row[rot] = quat[3];
    row[rot + 1] = quat[0];
    row[rot + 2] = quat[1];
    row[rot + 3] = quat[2];
    // File: coefficient-major, channel inner; row: channel-major (PLY's f_rest order).
    for (let k = 0; k < perChannel; k++) {
      for (let c = 0; c < 3; c++) {
        row[layout.shRest + c * perChannel + k] = (sh[shPerSplat * i + 3 * k + c] - 128) / 128;
      }
    }
    sink.add(row);
  }
  // Every splat dropped (non-finite, zero quaternions): an error, as for the other readers, never an empty scene.
  if (sink.size === 0) throw noUsableSplats(NAME, sink.dropped);
  return {
    format: 'spz',
    cloud: sink.build(),
    kind: '3dgs',
    declaredCount: h.count,
    shDegree: h.shDegree,
    upAxis,
    // The spec's frame is RUB, but writers do not all convert to it (splat-transform 3.10.2 stores a PLY's axes
    // as they are), so without a coordinate-system record the guess decides, leaning to +Y.
    upAxisLean: 'y',
  };
};
