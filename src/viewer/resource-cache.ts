/**
 * A bounded least-recently-used cache of GPU resources with reference counts, shared by every viewer of a device
 * (a product grid showing one HDRI builds it once). Entries in use are never evicted; once more than `capacity`
 * entries exist, or (with a byte budget) the built ones hold more than `maxBytes`, the least recently used
 * unreferenced ones are destroyed. Builds may be asynchronous: concurrent requests for one key share the build; a
 * failed build is not cached.
 */
export interface CacheHandle<T> {
  readonly key: string;
  readonly value: T;
  /** Gives the reference back (idempotent); the entry may then be evicted. */
  release(): void;
}

/** A bound on the bytes the cache's built entries hold, and how to tell an entry's bytes. */
export interface CacheByteBudget<T> {
  readonly maxBytes: number;
  readonly sizeOf: (value: T) => number;
}

interface Entry<T> {
  readonly key: string;
  value: T | null;
  /** The value's bytes once built (0 while building). */
  bytes: number;
  pending: Promise<T> | null;
  refs: number;
  lastUse: number;
}

export class ResourceCache<T> {
  private readonly entries = new Map<string, Entry<T>>();
  private clock = 0;
  private builtBytes = 0;

  constructor(
    readonly capacity: number,
    private readonly destroyValue: (value: T) => void,
    private readonly budget: CacheByteBudget<T> | null = null,
  ) {
    if (!(Number.isInteger(capacity) && capacity >= 1))
      throw new RangeError(`ResourceCache: capacity must be a positive integer, got ${capacity}`);
    if (budget && !(budget.maxBytes > 0))
      throw new RangeError(`ResourceCache: maxBytes must be positive, got ${budget.maxBytes}`);
  }

  /**
   * Bytes the built entries hold (0 without a byte budget). At most `maxBytes` once nothing is being acquired,
   * unless the entries in use alone hold more: those are never evicted.
   */
  get bytes(): number {
    return this.builtBytes;
  }

  /** Entries that exist now (built or building), most recently used first; for tests and stats. */
  get keys(): string[] {
    return [...this.entries.values()].sort((a, b) => b.lastUse - a.lastUse).map((e) => e.key);
  }

  /** Whether `key` is built (a get() would resolve without building). */
  has(key: string): boolean {
    return this.entries.get(key)?.value != null;
  }

  /** A reference to the value of `key`, built by `build` unless cached or being built. */
  async acquire(key: string, build: () => T | Promise<T>): Promise<CacheHandle<T>> {
    let entry = this.entries.get(key);
    if (!entry) {
      entry = { key, value: null, bytes: 0, pending: null, refs: 0, lastUse: 0 };
      this.entries.set(key, entry);
      const e = entry;
      e.pending = Promise.resolve()
        .then(build)
        .then(
          (value) => {
            e.value = value;
            e.pending = null;
            e.bytes = this.budget ? this.budget.sizeOf(value) : 0;
            this.builtBytes += e.bytes;
            return value;
          },
          (error: unknown) => {
            if (this.entries.get(key) === e) this.entries.delete(key);
            throw error;
          },
        );
    }
    entry.refs++;
    entry.lastUse = ++this.clock;
    let value: T;
    try {
      value = entry.value ?? (await entry.pending!);
    } catch (error) {
      entry.refs--;
      throw error;
    }
    this.evict();
    let released = false;
    const e = entry;
    return {
      key,
      value,
      release: () => {
        if (released) return;
        released = true;
        e.refs--;
        e.lastUse = ++this.clock;
        this.evict();
      },
    };
  }

  /**
   * Destroys `key`'s entry now if it is built and nobody holds it (a preview once its final build is on screen);
   * returns whether it did. An entry in use or still building stays.
   */
  discard(key: string): boolean {
    const e = this.entries.get(key);
    if (!e || e.refs > 0 || e.value === null) return false;
    this.remove(e);
    return true;
  }

  /** Destroys every unreferenced entry (e.g. before the device goes). */
  clear(): void {
    for (const e of [...this.entries.values()]) {
      if (e.refs === 0 && e.value !== null) this.remove(e);
    }
  }

  private overBudget(): boolean {
    return this.entries.size > this.capacity || (!!this.budget && this.builtBytes > this.budget.maxBytes);
  }

  private evict(): void {
    if (!this.overBudget()) return;
    const idle = [...this.entries.values()]
      .filter((e) => e.refs === 0 && e.value !== null)
      .sort((a, b) => a.lastUse - b.lastUse);
    for (const e of idle) {
      if (!this.overBudget()) break;
      this.remove(e);
    }
  }

  private remove(e: Entry<T>): void {
    this.entries.delete(e.key);
    this.builtBytes -= e.bytes;
    this.destroyValue(e.value!);
  }
}
