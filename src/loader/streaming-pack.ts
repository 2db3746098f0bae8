import { SplatCloudBuilder, type DroppedCounts, type SplatCloud, type SplatSink } from './splat-cloud.ts';
import type { SplatFieldMap } from './splat-kind.ts';
import type { PackedSplats } from './packed-splats.ts';
import { RECORD_WORDS, shRestPerChannel, shWords } from '../format/splat-layout.ts';
import {
  checkPackOptions,
  identity,
  packedScene,
  packPositions,
  packRecordBodies,
  packShRows,
  quantizationBox,
  usedShDegree,
  type PackOptions,
} from './splat-packing.ts';
import { guessLuminance, type UpAxisInput } from './up-axis.ts';
import { sceneFitProblem, shDegreeThatFits } from '../format/gpu-fit.ts';
import { RelightError } from '../errors.ts';

/**
 * Rows activated into float arrays before they are packed: about 0.3 MB with SH3 whatever the scene's size (16384
 * rows held 3.9 MB, 10 B/splat of a 90k-splat capture's load peak; bench/README.md, loader-memory).
 */
export const STREAMING_PACK_ROWS = 1024;

export interface StreamPacked {
  /** The scene as packSplats(parsePly(file)) would give it, in file order. */
  readonly packed: PackedSplats;
  /**
   * The float values the up-axis guess reads (the centres are the packed scene's own `centers` stream); null when
   * the sink was told the format names its up axis (StreamingPackOptions.upAxisInput).
   */
  readonly upAxisInput: UpAxisInput | null;
}

export interface StreamingPackOptions extends PackOptions {
  /**
   * Keep the float opacities and colour luminances the up-axis guess reads (default true). False for a format that
   * names its up axis (glTF): 12 B/splat less at the load's peak.
   */
  readonly upAxisInput?: boolean;
}

/**
 * A parser sink that packs as the file streams in: each block of STREAMING_PACK_ROWS rows is activated into float
 * arrays (SplatCloudBuilder, reused) and packed at once into the growing GPU records and SH stream, so the float
 * arrays of the whole scene (236 B/splat with SH3) never exist. Kept whole: the float centres (the sort's input and
 * the quantisation box, known only at the end), opacities and colour luminances (the up-axis guess). The positions' words are
 * written once the box is known; SH bands that turn out all zero are dropped by compacting the stream in place.
 * Bit for bit what packSplats gives for the same file (tests/loader/streaming-pack.test.ts).
 */
export class StreamingPackSink implements SplatSink<StreamPacked> {
  readonly propertyOrder: readonly number[];
  private readonly block: SplatCloudBuilder;
  private readonly kind: SplatCloud['kind'];
  private readonly fileDegree: number;
  private readonly maxShDegree: number | undefined;
  /** The largest buffer one GPU stream may fill (PackOptions.maxStreamBytes), or undefined for no bound. */
  private readonly maxStreamBytes: number | undefined;
  /** SH degree stored while streaming: the file's, or less when the options ask for less. */
  private readonly storedDegree: number;
  private readonly stride: number;
  private readonly keepsUpAxisInput: boolean;
  private capacity: number;
  private packedRows = 0;
  private highestUsedDegree = 0;
  private positions: Float32Array;
  private opacities: Float32Array;
  /** guessLuminance of each splat's colour: what the guess reads of it, exactly, in 8 B rather than the colour's 12. */
  private luminance: Float64Array;
  private records: Uint32Array;
  private sh: Uint32Array | null;

  constructor(map: SplatFieldMap, exactCapacity: number | null, options: StreamingPackOptions = {}) {
    checkPackOptions(options);
    this.block = new SplatCloudBuilder(map, STREAMING_PACK_ROWS);
    this.propertyOrder = this.block.propertyOrder;
    this.kind = map.kind;
    this.fileDegree = map.shDegree;
    this.maxShDegree = options.maxShDegree;
    this.maxStreamBytes = options.maxStreamBytes;
    const wanted = Math.max(0, Math.min(options.maxShDegree ?? map.shDegree, map.shDegree));
    // A declared count is checked before any row is read: a scene the device cannot hold is refused at its header.
    if (exactCapacity !== null) this.checkRecordsFit(exactCapacity);
    this.storedDegree = exactCapacity !== null ? this.fittingDegree(exactCapacity, wanted) : wanted;
    this.stride = RECORD_WORDS[map.kind];
    this.capacity = exactCapacity ?? STREAMING_PACK_ROWS;
    this.keepsUpAxisInput = options.upAxisInput ?? true;
    const kept = this.keepsUpAxisInput ? this.capacity : 0;
    this.positions = new Float32Array(this.capacity * 3);
    this.opacities = new Float32Array(kept);
    this.luminance = new Float64Array(kept);
    this.records = new Uint32Array(this.capacity * this.stride);
    this.sh = this.storedDegree > 0 ? new Uint32Array(this.capacity * shWords(this.storedDegree)) : null;
  }

  get size(): number {
    return this.packedRows + this.block.size;
  }

  get dropped(): DroppedCounts {
    return this.block.dropped;
  }

  add(v: Float64Array): void {
    this.block.add(v);
    if (this.block.size === STREAMING_PACK_ROWS) this.packBlock();
  }

  addActivated(v: Float64Array, rest: Float32Array, at: number): void {
    this.block.addActivated(v, rest, at);
    if (this.block.size === STREAMING_PACK_ROWS) this.packBlock();
  }

  build(): StreamPacked {
    const last = this.packBlock();
    const n = this.packedRows;
    this.checkRecordsFit(n);
    const used = Math.min(this.fileDegree, this.highestUsedDegree);
    const degree = this.fittingDegree(n, Math.min(this.maxShDegree ?? this.fileDegree, used, this.storedDegree));
    const sh = degree > 0 && this.sh ? this.compactSh(degree, n) : null;
    const packed = this.scene(
      last,
      this.positions.subarray(0, n * 3),
      this.records.subarray(0, n * this.stride),
      degree,
      sh,
    );
    return {
      packed: degree < used ? { ...packed, fileShDegree: used } : packed,
      upAxisInput: this.upAxisInputSoFar(),
    };
  }

  /** The highest SH degree ≤ `wanted` whose stream of `count` splats fits maxStreamBytes. */
  private fittingDegree(count: number, wanted: number): number {
    return this.maxStreamBytes === undefined ? wanted : shDegreeThatFits(count, wanted, this.maxStreamBytes);
  }

  /** Refuses ('scene-too-large') `count` splats whose records or draw order cannot fit one GPU buffer. */
  private checkRecordsFit(count: number): void {
    if (this.maxStreamBytes === undefined) return;
    const bytes = this.maxStreamBytes;
    const problem = sceneFitProblem(this.kind, count, 0, { maxBufferSize: bytes, maxStorageBufferBindingSize: bytes });
    if (problem) throw new RelightError('scene-too-large', problem);
  }

  /**
   * The rows so far as a complete scene of their own (copies: positions packed in the box of these rows, SH at the
   * stored degree), for drawing while the rest streams in; null before the first kept row. Packs the current block
   * early, which changes nothing in the final scene (rows pack independently of their block).
   */
  snapshot(): PackedSplats | null {
    const last = this.packBlock();
    const n = this.packedRows;
    if (n === 0) return null;
    // Only while the count was unknown can the rows so far outgrow a buffer: that preview keeps its SH bands only
    // where they fit, or is skipped where its records do not.
    if (this.maxStreamBytes !== undefined && n * this.stride * 4 > this.maxStreamBytes) return null;
    const degree = this.sh && this.fittingDegree(n, this.storedDegree) === this.storedDegree ? this.storedDegree : 0;
    const sh = degree > 0 && this.sh ? this.sh.slice(0, n * shWords(degree)) : null;
    return this.scene(last, this.positions.slice(0, n * 3), this.records.slice(0, n * this.stride), degree, sh);
  }

  /** A packed scene of the first rows: their positions' words written in the box of those rows. */
  private scene(
    last: SplatCloud,
    positions: Float32Array,
    records: Uint32Array,
    degree: number,
    sh: Uint32Array | null,
  ): PackedSplats {
    const n = positions.length / 3;
    const box = quantizationBox(positions, n);
    packPositions(positions, n, records, this.stride, box);
    const streams: PackedSplats['streams'] = {
      records: { data: records, stride: this.stride },
      centers: { data: positions, stride: 3 },
      sourceIndex: { data: identity(n), stride: 1 },
    };
    if (sh) streams.shRest = { data: sh, stride: shWords(degree) };
    return packedScene(last, n, degree, box, streams);
  }

  /** The float values the up-axis guess reads, for the rows so far (views, not copies); null if not kept. */
  upAxisInputSoFar(): StreamPacked['upAxisInput'] {
    const n = this.packedRows;
    if (!this.keepsUpAxisInput) return null;
    return {
      kind: this.kind,
      count: n,
      positions: this.positions.subarray(0, n * 3),
      opacities: this.opacities.subarray(0, n),
      luminance: this.luminance.subarray(0, n),
    };
  }

  /** Packs the rows collected so far and empties the block; returns the block's cloud (its counts are running totals). */
  private packBlock(): SplatCloud {
    const rows = this.block.build();
    const m = rows.count;
    if (m > 0) {
      if (this.packedRows + m > this.capacity) this.grow(this.packedRows + m);
      const first = this.packedRows;
      this.positions.set(rows.positions, first * 3);
      if (this.keepsUpAxisInput) {
        this.opacities.set(rows.opacities, first);
        const c = rows.colors,
          lum = this.luminance;
        for (let i = 0; i < m; i++) lum[first + i] = guessLuminance(c[i * 3], c[i * 3 + 1], c[i * 3 + 2]);
      }
      packRecordBodies(rows, this.records, first);
      if (this.sh && rows.shRest) packShRows(rows, this.storedDegree, this.sh, first);
      this.highestUsedDegree = Math.max(this.highestUsedDegree, usedShDegree(rows));
      this.packedRows += m;
    }
    this.block.reset();
    return rows;
  }

  /** Storage grows only as data arrives (the file size was unknown): doubling, like SplatCloudBuilder. */
  private grow(needed: number): void {
    let cap = this.capacity;
    while (cap < needed) cap *= 2;
    const grow = <T extends Float32Array | Float64Array | Uint32Array>(a: T, per: number): T => {
      const b = new (a.constructor as new (n: number) => T)(cap * per);
      b.set(a);
      return b;
    };
    this.positions = grow(this.positions, 3);
    if (this.keepsUpAxisInput) {
      this.opacities = grow(this.opacities, 1);
      this.luminance = grow(this.luminance, 1);
    }
    this.records = grow(this.records, this.stride);
    if (this.sh) this.sh = grow(this.sh, shWords(this.storedDegree));
    this.capacity = cap;
  }

  /**
   * The SH stream at `degree` ≤ the stored degree: the stored one itself, or its lower bands moved down in place
   * (each splat's kept halves come first in its row, and rows only get shorter, so a forward copy never overwrites
   * what it has yet to read), the padding half of an odd count zeroed as packSplats leaves it.
   */
  private compactSh(degree: number, n: number): Uint32Array {
    const from = shWords(this.storedDegree),
      to = shWords(degree);
    const sh = this.sh!;
    if (to === from) return sh.subarray(0, n * to);
    const halves = new Uint16Array(sh.buffer, sh.byteOffset, sh.length * 2);
    const keep = 3 * shRestPerChannel(degree);
    for (let i = 0; i < n; i++) {
      const src = i * from * 2,
        dst = i * to * 2;
      for (let j = 0; j < keep; j++) halves[dst + j] = halves[src + j];
      if (keep < to * 2) halves[dst + keep] = 0;
    }
    return sh.subarray(0, n * to);
  }
}

/** The factory PlyStreamParser takes (`new PlyStreamParser(options, streamingPackSink(packOptions))`). */
export function streamingPackSink(options: StreamingPackOptions = {}) {
  return (map: SplatFieldMap, exactCapacity: number | null): StreamingPackSink =>
    new StreamingPackSink(map, exactCapacity, options);
}
