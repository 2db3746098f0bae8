/**
 * Stable LSD radix sort of indices by unsigned integer keys: a comparison-free O(n) sort whose cost is
 * a few streaming passes over the keys. All buffers are owned by the sorter and reused between calls.
 */
export class RadixSorter {
  private keysB: Uint32Array;
  private indicesA: Uint32Array;
  private indicesB: Uint32Array;
  private histogram: Uint32Array;

  constructor(capacity: number) {
    this.keysB = new Uint32Array(capacity);
    this.indicesA = new Uint32Array(capacity);
    this.indicesB = new Uint32Array(capacity);
    this.histogram = new Uint32Array(0);
  }

  /**
   * Sorts `keys[0..n)` ascending (the keys array is used as scratch and overwritten) and returns the
   * permutation as a view into the sorter's own buffer, valid until the next call.
   * `keyBits` is how many low bits of the keys are significant.
   */
  sort(keys: Uint32Array, n: number, keyBits: number): Uint32Array {
    if (n > this.indicesA.length) {
      this.keysB = new Uint32Array(n);
      this.indicesA = new Uint32Array(n);
      this.indicesB = new Uint32Array(n);
    }
    // Digits of up to 11 bits keep each pass's histogram (≤ 8 KiB) in L1; ≤ 16-bit keys take one pass.
    const passes = keyBits <= 16 ? 1 : Math.ceil(keyBits / 11);
    const digitBits = Math.ceil(keyBits / passes);
    const buckets = 1 << digitBits;
    const mask = buckets - 1;
    if (this.histogram.length < buckets * passes) this.histogram = new Uint32Array(buckets * passes);
    const hist = this.histogram;
    hist.fill(0, 0, buckets * passes);
    // One read of the keys builds every pass's histogram.
    for (let i = 0; i < n; i++) {
      const k = keys[i];
      for (let p = 0; p < passes; p++) hist[p * buckets + ((k >>> (p * digitBits)) & mask)]++;
    }
    for (let p = 0; p < passes; p++) exclusivePrefixSum(hist, p * buckets, (p + 1) * buckets);
    let kIn = keys,
      kOut = this.keysB;
    let iIn = this.indicesA,
      iOut = this.indicesB;
    for (let p = 0; p < passes; p++) {
      const shift = p * digitBits;
      const o = p * buckets;
      const last = p === passes - 1;
      if (p === 0) {
        for (let i = 0; i < n; i++) {
          const k = kIn[i];
          const dst = hist[o + ((k >>> shift) & mask)]++;
          iOut[dst] = i;
          if (!last) kOut[dst] = k;
        }
      } else {
        for (let i = 0; i < n; i++) {
          const k = kIn[i];
          const dst = hist[o + ((k >>> shift) & mask)]++;
          iOut[dst] = iIn[i];
          if (!last) kOut[dst] = k;
        }
      }
      const tk = kIn;
      kIn = kOut;
      kOut = tk;
      const ti = iIn;
      iIn = iOut;
      iOut = ti;
    }
    return iIn.subarray(0, n);
  }
}

/** Counts in h[start..end) become each bucket's first position: the exclusive prefix sums, in place. */
export function exclusivePrefixSum(h: Uint32Array, start = 0, end = h.length): void {
  let sum = 0;
  for (let b = start; b < end; b++) {
    const c = h[b];
    h[b] = sum;
    sum += c;
  }
}
