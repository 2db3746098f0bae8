/**
 * Bytes appended chunk by chunk into one array that doubles as it fills, so a header or line that arrives in many
 * small chunks (a server trickling bytes) costs linear time and memory, not a full copy per chunk.
 */
export class GrowableBytes {
  private buffer = new Uint8Array(0);
  private size = 0;

  get length(): number {
    return this.size;
  }

  append(chunk: Uint8Array): void {
    const end = this.size + chunk.length;
    if (end > this.buffer.length) {
      const grown = new Uint8Array(Math.max(end, this.buffer.length * 2, 256));
      grown.set(this.buffer.subarray(0, this.size));
      this.buffer = grown;
    }
    this.buffer.set(chunk, this.size);
    this.size = end;
  }

  /** The bytes so far (a view: valid until the next append). */
  view(): Uint8Array {
    return this.buffer.subarray(0, this.size);
  }

  clear(): void {
    this.buffer = new Uint8Array(0);
    this.size = 0;
  }
}

/**
 * Where the last line of `bytes` starts, looking for a line end only at or after `from` (the bytes new since the
 * last look; `previous` is the answer then), so a long line arriving in small chunks is not re-scanned.
 */
export function lastLineStart(bytes: Uint8Array, from: number, previous: number): number {
  const nl = bytes.subarray(from).lastIndexOf(0x0a);
  return nl < 0 ? previous : from + nl + 1;
}
