// Peak of the JS heap plus external memory (every ArrayBuffer's backing store and WebAssembly memory, which Node
// counts as external) above a baseline, sampled at every large allocation: the loader's peak is reached when a
// large array is made, and a timer alone would never run inside its synchronous stages. Installed before the code it
// watches is imported, so module-level aliases (`const u8 = Uint8Array`) capture the wrapped constructors too.

/** Allocations at least this large are sampled (smaller ones are caught by the next sample or the timer). */
const LARGE_BYTES = 64 * 1024;

const TYPED_ARRAYS = [
  'Int8Array',
  'Uint8Array',
  'Uint8ClampedArray',
  'Int16Array',
  'Uint16Array',
  'Int32Array',
  'Uint32Array',
  'Float32Array',
  'Float64Array',
  'BigInt64Array',
  'BigUint64Array',
] as const;

/** Heap in use plus external memory now (bytes). */
export function usedBytes(): number {
  const m = process.memoryUsage();
  return m.heapUsed + m.external;
}

export class AllocationPeak {
  private peak = 0;
  private baseline = 0;
  private timer: ReturnType<typeof setInterval> | null = null;
  private running = false;
  /** Large allocations seen since the baseline. */
  allocations = 0;
  /** With `trace`: the stack of the allocation that set the peak, and every large allocation's size and total. */
  peakSite = '';
  readonly log: string[] = [];
  private readonly trace: boolean;
  private readonly collect: (() => void) | null;

  /**
   * `collect` (the `gc` of `node --expose-gc`) runs before each sample: the peak is then what the code keeps
   * reachable at its worst, whatever the collector's timing (the live peak). Without it, garbage not yet collected
   * counts too, as it does on a page.
   */
  constructor(options: { trace?: boolean; collect?: () => void } = {}) {
    this.trace = options.trace ?? false;
    this.collect = options.collect ?? null;
  }

  /** Wraps the typed-array and ArrayBuffer constructors, the copying typed-array methods and WebAssembly growth. */
  install(): void {
    const self = this;
    const global = globalThis as unknown as Record<string, unknown>;
    const sampleIfLarge = (bytes: number) => {
      if (bytes >= LARGE_BYTES) {
        self.allocations++;
        const before = self.peak;
        self.sample();
        if (self.trace) {
          const site = (new Error().stack ?? '')
            .split('\n')
            .slice(2, 7)
            .map((l) => l.trim())
            .join(' < ');
          self.log.push(
            `${(bytes / 1e6).toFixed(2)} MB, in use ${((usedBytes() - self.baseline) / 1e6).toFixed(2)} MB: ${site}`,
          );
          if (self.peak > before) self.peakSite = site;
        }
      }
    };
    for (const name of TYPED_ARRAYS) {
      const ctor = global[name] as new (...args: unknown[]) => ArrayBufferView;
      // Only a length or an array-like makes new storage; a buffer argument is a view of existing storage.
      global[name] = new Proxy(ctor, {
        construct(target, args, newTarget) {
          const made = Reflect.construct(target, args, newTarget) as ArrayBufferView;
          const first = args[0];
          if (!(first instanceof ArrayBuffer) && !(first instanceof SharedArrayBuffer)) sampleIfLarge(made.byteLength);
          return made;
        },
      });
    }
    global.ArrayBuffer = new Proxy(ArrayBuffer, {
      construct(target, args, newTarget) {
        const made = Reflect.construct(target, args, newTarget) as ArrayBuffer;
        sampleIfLarge(made.byteLength);
        return made;
      },
    });
    const typedProto = Object.getPrototypeOf(Uint8Array.prototype) as Record<string, unknown>;
    for (const method of ['slice', 'map', 'filter']) {
      const original = typedProto[method] as (this: ArrayBufferView, ...args: unknown[]) => ArrayBufferView;
      typedProto[method] = function (this: ArrayBufferView, ...args: unknown[]) {
        const made = original.apply(this, args);
        sampleIfLarge(made.byteLength);
        return made;
      };
    }
    const bufferSlice = ArrayBuffer.prototype.slice;
    ArrayBuffer.prototype.slice = function (this: ArrayBuffer, ...args: [number?, number?]) {
      const made = bufferSlice.apply(this, args);
      sampleIfLarge(made.byteLength);
      return made;
    };
    const grow = WebAssembly.Memory.prototype.grow;
    WebAssembly.Memory.prototype.grow = function (this: WebAssembly.Memory, delta: number) {
      const previous = grow.call(this, delta);
      sampleIfLarge(delta * 65536);
      return previous;
    };
  }

  /** Starts counting from what is in use now (call after a forced collection); samples every millisecond too. */
  start(): void {
    this.baseline = usedBytes();
    this.peak = this.baseline;
    this.allocations = 0;
    this.log.length = 0;
    this.peakSite = '';
    this.running = true;
    this.timer = setInterval(() => this.sample(), 1);
  }

  sample(): void {
    if (this.running && this.collect) this.collect();
    const used = usedBytes();
    if (used > this.peak) this.peak = used;
  }

  /** Stops the timer; returns the peak above the baseline (bytes). */
  stop(): number {
    this.sample();
    this.running = false;
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
    return this.peak - this.baseline;
  }

  /** What is in use now above the baseline (bytes): after a collection, what the load kept. */
  aboveBaseline(): number {
    return usedBytes() - this.baseline;
  }
}
