import { constants, deflateRawSync } from 'node:zlib';
import { concatChunks } from '../../src/util/bytes.ts';
import { gzipSync } from 'fflate';

/**
 * A test-only SPZ encoder (versions 2, 3 and 4), written from the format description in nianticlabs/spz
 * (README "File Format"; quantisation as src/cc/load-spz.cc packs it), so tests can build edge-case and hostile
 * files: any SH degree, v2's 3-byte rotations, headers and tables of contents that lie, extension records.
 * Version 4's streams are zstd frames of raw (stored) blocks: valid zstd that needs no compressor.
 */

/** Splats in PLY's pre-activation convention (canonical-row.ts): what the reader should give back. */
export interface SpzSplats {
  readonly count: number;
  readonly shDegree: number;
  /** xyz per splat. */
  readonly positions: ArrayLike<number>;
  /** f_dc_0..2 per splat. */
  readonly dc: ArrayLike<number>;
  /** Logit per splat. */
  readonly opacities: ArrayLike<number>;
  /** Natural-log scales, 3 per splat. */
  readonly scales: ArrayLike<number>;
  /** w, x, y, z per splat (any length). */
  readonly rotations: ArrayLike<number>;
  /** f_rest channel-major per splat (3·K values, K = (degree + 1)² − 1), PLY's order. */
  readonly shRest?: ArrayLike<number>;
}

export interface SpzExtensionRecord {
  readonly type: number;
  readonly payload: Uint8Array;
}

export interface SpzWriteOptions {
  /** 2, 3 or 4 (the default, as the reference writer). */
  readonly version?: number;
  readonly fractionalBits?: number;
  readonly antialiased?: boolean;
  /** Bits kept of each SH byte for band 1 and for bands 2+ (reference defaults 5 and 4). */
  readonly sh1Bits?: number;
  readonly shRestBits?: number;
  readonly extensions?: readonly SpzExtensionRecord[];
  /** Versions 2 and 3: false writes the plaintext stream (no gzip), which the reference would not. */
  readonly gzip?: boolean;
  /** Header fields written as given after encoding (hostile files); `count` does not change the blocks. */
  readonly header?: {
    readonly magic?: number;
    readonly version?: number;
    readonly count?: number;
    readonly shDegree?: number;
    readonly fractionalBits?: number;
    readonly flags?: number;
    /** Version 4 only. */
    readonly numStreams?: number;
    readonly tocOffset?: number;
  };
  /** Version 4: per stream (in file order), TOC values written instead of the true ones. */
  readonly toc?: readonly ({ readonly compressed?: number; readonly uncompressed?: number } | undefined)[];
  /** Version 4: per stream, zstd bytes to store instead of the encoded block (TOC follows unless overridden). */
  readonly streams?: readonly (Uint8Array | undefined)[];
  /** Bytes appended: after the blocks inside the gzip stream (v2/v3), or after the last stream (v4). */
  readonly trailing?: Uint8Array;
}

const SH_COEFFS = [0, 3, 8, 15, 24];
const COLOR_SCALE = 0.15;

const toByte = (x: number): number => Math.min(255, Math.max(0, Math.round(x)));
const sigmoid = (x: number): number => 1 / (1 + Math.exp(-x));

/** The six attribute blocks (positions, alphas, colours, scales, rotations, SH) the reference packs. */
export function encodeSpzBlocks(s: SpzSplats, options: SpzWriteOptions = {}): Uint8Array[] {
  const version = options.version ?? 4;
  const fractionalBits = options.fractionalBits ?? 12;
  const n = s.count;
  const k = SH_COEFFS[s.shDegree];
  const positions = new Uint8Array(9 * n);
  const alphas = new Uint8Array(n);
  const colors = new Uint8Array(3 * n);
  const scales = new Uint8Array(3 * n);
  const rotations = new Uint8Array((version === 2 ? 3 : 4) * n);
  const sh = new Uint8Array(3 * k * n);
  const unit = 2 ** fractionalBits;
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) {
      const fixed = Math.round(s.positions[3 * i + a] * unit);
      positions[9 * i + 3 * a] = fixed & 0xff;
      positions[9 * i + 3 * a + 1] = (fixed >> 8) & 0xff;
      positions[9 * i + 3 * a + 2] = (fixed >> 16) & 0xff;
      colors[3 * i + a] = toByte(s.dc[3 * i + a] * COLOR_SCALE * 255 + 127.5);
      scales[3 * i + a] = toByte((s.scales[3 * i + a] + 10) * 16);
    }
    alphas[i] = toByte(sigmoid(s.opacities[i]) * 255);
    // SPZ orders the quaternion x, y, z, w.
    const w = s.rotations[4 * i];
    const q = [s.rotations[4 * i + 1], s.rotations[4 * i + 2], s.rotations[4 * i + 3], w];
    const len = Math.hypot(...q);
    for (let c = 0; c < 4; c++) q[c] /= len;
    if (version === 2) {
      const sign = q[3] < 0 ? -1 : 1;
      for (let c = 0; c < 3; c++) rotations[3 * i + c] = toByte((sign * q[c] + 1) * 127.5);
    } else {
      let largest = 0;
      for (let c = 1; c < 4; c++) if (Math.abs(q[c]) > Math.abs(q[largest])) largest = c;
      const negate = q[largest] < 0 ? 1 : 0;
      let packed = largest;
      for (let c = 0; c < 4; c++) {
        if (c === largest) continue;
        const sign = (q[c] < 0 ? 1 : 0) ^ negate;
        const magnitude = Math.floor(511 * (Math.abs(q[c]) / Math.SQRT1_2) + 0.5);
        packed = ((packed << 10) | (sign << 9) | magnitude) >>> 0;
      }
      new DataView(rotations.buffer).setUint32(4 * i, packed, true);
    }
    for (let j = 0; j < k; j++) {
      const bits = j < 3 ? (options.sh1Bits ?? 5) : (options.shRestBits ?? 4);
      const bucket = 1 << (8 - bits);
      for (let c = 0; c < 3; c++) {
        const q8 = Math.round((s.shRest?.[3 * k * i + c * k + j] ?? 0) * 128) + 128;
        sh[3 * k * i + 3 * j + c] = Math.min(255, Math.max(0, Math.floor((q8 + bucket / 2) / bucket) * bucket));
      }
    }
  }
  return [positions, alphas, colors, scales, rotations, sh];
}

function extensionBytes(records: readonly SpzExtensionRecord[]): Uint8Array {
  return concatChunks(
    records.flatMap((r) => {
      const head = new Uint8Array(8);
      new DataView(head.buffer).setUint32(0, r.type, true);
      new DataView(head.buffer).setUint32(4, r.payload.length, true);
      return [head, r.payload];
    }),
  );
}

/** One zstd frame (RFC 8878) of raw blocks holding `data`; `contentSize` false leaves the size undeclared. */
export function zstdRawFrame(data: Uint8Array, contentSize: number | false = data.length): Uint8Array {
  const parts: Uint8Array[] = [];
  if (contentSize === false) {
    parts.push(Uint8Array.of(0x28, 0xb5, 0x2f, 0xfd, 0x00, 7 << 3)); // window descriptor: 128 kB
  } else {
    const head = new Uint8Array(9);
    head.set([0x28, 0xb5, 0x2f, 0xfd, 0xa0]); // single segment, 4-byte content size
    new DataView(head.buffer).setUint32(5, contentSize, true);
    parts.push(head);
  }
  const block = 128 * 1024;
  for (let at = 0; at === 0 || at < data.length; at += block) {
    const size = Math.min(block, data.length - at);
    const last = at + block >= data.length ? 1 : 0;
    const header = last | (size << 3); // block type 0: raw
    parts.push(Uint8Array.of(header & 0xff, (header >> 8) & 0xff, header >> 16), data.subarray(at, at + size));
  }
  return concatChunks(parts);
}

/**
 * A zstd frame of `blocks` RLE blocks of 128 kB each (4 bytes apiece): a bomb. `contentSize` false leaves the
 * size undeclared; `windowLog` sets the window descriptor's exponent (10 + e) when it is undeclared.
 */
export function zstdRleBomb(blocks: number, contentSize: number | false = false, windowLog = 17): Uint8Array {
  const head =
    contentSize === false
      ? Uint8Array.of(0x28, 0xb5, 0x2f, 0xfd, 0x00, (windowLog - 10) << 3)
      : (() => {
          const h = new Uint8Array(13);
          h.set([0x28, 0xb5, 0x2f, 0xfd, 0xe0]); // single segment, 8-byte content size
          new DataView(h.buffer).setBigUint64(5, BigInt(contentSize), true);
          return h;
        })();
  const body = new Uint8Array(4 * blocks);
  for (let b = 0; b < blocks; b++) {
    const header = (b === blocks - 1 ? 1 : 0) | (1 << 1) | ((128 * 1024) << 3);
    body.set([header & 0xff, (header >> 8) & 0xff, header >> 16, 0x2a], 4 * b);
  }
  return concatChunks([head, body]);
}

/**
 * A gzip member whose content is `prefix` then `zeros` zero bytes, built without holding the content: one
 * full-flushed deflate segment of 1 MiB of zeros (independent of what precedes it) repeated, then a final
 * empty block. The trailer's ISIZE is `declaredSize` (default: the true size mod 2³²) and its CRC is 0.
 */
export function gzipBomb(prefix: Uint8Array, zeros: number, declaredSize?: number): Uint8Array {
  const mib = 1024 * 1024;
  const flush = { finishFlush: constants.Z_FULL_FLUSH, level: 9 };
  const first = deflateRawSync(concatChunks([prefix, new Uint8Array(Math.min(zeros, mib))]), flush);
  const segment = deflateRawSync(new Uint8Array(mib), flush);
  const repeats = Math.max(0, Math.ceil(zeros / mib) - 1);
  const trailer = new Uint8Array(8);
  new DataView(trailer.buffer).setUint32(4, declaredSize ?? (prefix.length + mib * (repeats + 1)) % 2 ** 32, true);
  const parts = [Uint8Array.of(0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3), first];
  for (let i = 0; i < repeats; i++) parts.push(segment);
  parts.push(Uint8Array.of(0x03, 0x00), trailer); // a final, empty fixed-Huffman block
  return concatChunks(parts);
}

/** An SPZ file of `splats`, as the options say. */
export function writeSpz(splats: SpzSplats, options: SpzWriteOptions = {}): Uint8Array {
  const version = options.version ?? 4;
  const blocks = encodeSpzBlocks(splats, options);
  const h = options.header ?? {};
  const extensions = extensionBytes(options.extensions ?? []);
  const flags = h.flags ?? (options.antialiased ? 1 : 0) | (extensions.length > 0 ? 2 : 0);
  const fixed = (size: number): Uint8Array => {
    const b = new Uint8Array(size);
    const v = new DataView(b.buffer);
    v.setUint32(0, h.magic ?? 0x5053474e, true);
    v.setUint32(4, h.version ?? version, true);
    v.setUint32(8, h.count ?? splats.count, true);
    b[12] = h.shDegree ?? splats.shDegree;
    b[13] = h.fractionalBits ?? options.fractionalBits ?? 12;
    b[14] = flags;
    return b;
  };
  if (version < 4) {
    const stream = concatChunks([fixed(16), ...blocks, extensions, options.trailing ?? new Uint8Array(0)]);
    return options.gzip === false ? stream : gzipSync(stream);
  }
  const kept = blocks.map((b, i) => ({ b, i })).filter(({ b }) => b.length > 0);
  const frames = kept.map(({ b, i }) => options.streams?.[i] ?? zstdRawFrame(b));
  const tocOffset = h.tocOffset ?? 32 + extensions.length;
  const header = fixed(32);
  const view = new DataView(header.buffer);
  header[15] = h.numStreams ?? kept.length;
  view.setUint32(16, tocOffset, true);
  const toc = new Uint8Array(16 * kept.length);
  const tocView = new DataView(toc.buffer);
  kept.forEach(({ b, i }, j) => {
    tocView.setBigUint64(16 * j, BigInt(options.toc?.[i]?.compressed ?? frames[j].length), true);
    tocView.setBigUint64(16 * j + 8, BigInt(options.toc?.[i]?.uncompressed ?? b.length), true);
  });
  return concatChunks([header, extensions, toc, ...frames, options.trailing ?? new Uint8Array(0)]);
}

/** `count` splats from a seeded generator, covering each attribute's quantised range. */
export function randomSplats(count: number, shDegree: number, seed = 1): SpzSplats {
  let state = seed >>> 0;
  const random = (): number => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const between = (lo: number, hi: number): number => lo + (hi - lo) * random();
  const k = SH_COEFFS[shDegree];
  const fill = (n: number, f: () => number): Float64Array => Float64Array.from({ length: n }, f);
  return {
    count,
    shDegree,
    positions: fill(3 * count, () => between(-100, 100)),
    dc: fill(3 * count, () => between(-3, 3)),
    opacities: fill(count, () => between(-6, 6)),
    scales: fill(3 * count, () => between(-9, 5)),
    rotations: fill(4 * count, () => between(-1, 1)),
    shRest: fill(3 * k * count, () => between(-0.9, 0.9)),
  };
}
