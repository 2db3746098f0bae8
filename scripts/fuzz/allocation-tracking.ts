/**
 * Counts the bytes of every ArrayBuffer and typed array allocated while a decode runs, and of WebAssembly memory
 * grown, by replacing the global constructors with subclasses that count (the readers and their libraries look
 * the globals up when they allocate; libraries that keep a reference, such as fflate's `u8`, are imported after
 * this runs). Views of an existing buffer (subarray, new Uint8Array(buffer, offset)) allocate nothing and count
 * nothing. The sum is an upper bound on the decode's peak typed-array memory; one allocation past
 * HARD_ALLOCATION_BYTES is refused, so that a hostile size cannot take the machine's memory before the fuzzer
 * reports it.
 */

export const HARD_ALLOCATION_BYTES = 1.5 * 2 ** 30;

/** Thrown in place of an allocation over HARD_ALLOCATION_BYTES; the fuzzer reports it as a memory failure. */
export class AllocationRefused extends Error {
  constructor(readonly bytes: number) {
    super(`fuzz allocation tracking: refused one allocation of ${bytes} bytes`);
    this.name = 'AllocationRefused';
  }
}

let active = false;
let allocated = 0;
let largest = 0;

function count(bytes: number): void {
  if (!active || !(bytes > 0)) return;
  if (bytes > HARD_ALLOCATION_BYTES) throw new AllocationRefused(bytes);
  allocated += bytes;
  if (bytes > largest) largest = bytes;
}

/** Bytes a typed-array constructor call will allocate: none for a view of an existing buffer. */
function typedArrayBytes(args: unknown[], bytesPerElement: number): number {
  const first = args[0];
  if (typeof first === 'number') return first * bytesPerElement;
  if (first instanceof ArrayBuffer || (typeof SharedArrayBuffer === 'function' && first instanceof SharedArrayBuffer))
    return 0;
  if (first !== null && typeof first === 'object' && 'length' in first)
    return Number((first as { length: number }).length) * bytesPerElement;
  return 0; // an iterable: counted after it is built
}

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

let installed = false;

export function installAllocationTracking(): void {
  if (installed) return;
  installed = true;
  const g = globalThis as unknown as Record<string, unknown>;
  const OriginalArrayBuffer = ArrayBuffer;
  for (const name of TYPED_ARRAYS) {
    const Base = g[name] as { new (...args: unknown[]): ArrayBufferView; BYTES_PER_ELEMENT: number };
    const Tracked = class extends Base {
      constructor(...args: unknown[]) {
        const before = typedArrayBytes(args, Base.BYTES_PER_ELEMENT);
        count(before);
        super(...args);
        if (before === 0 && !(args[0] instanceof OriginalArrayBuffer)) count(this.byteLength);
      }
      // Arrays the engine makes (TextEncoder, Buffer, structuredClone) are still "a Uint8Array".
      static override [Symbol.hasInstance](value: unknown): boolean {
        return value instanceof Base;
      }
    };
    Object.defineProperty(Tracked, 'name', { value: name });
    g[name] = Tracked;
  }
  const TrackedBuffer = class extends OriginalArrayBuffer {
    constructor(...args: [number, ...unknown[]]) {
      count(args[0]);
      // The options argument (resizable buffers) passes through as given.
      super(...(args as [number]));
    }
    static override [Symbol.hasInstance](value: unknown): boolean {
      return value instanceof OriginalArrayBuffer;
    }
  };
  Object.defineProperty(TrackedBuffer, 'name', { value: 'ArrayBuffer' });
  g.ArrayBuffer = TrackedBuffer;
  // WebAssembly decoders (libwebp, meshoptimizer) grow their memory through this method (Emscripten's resize
  // calls it from JS), so their pages count as the readers' own arrays do.
  const grow = WebAssembly.Memory.prototype.grow;
  WebAssembly.Memory.prototype.grow = function (this: WebAssembly.Memory, delta: number): number {
    count(delta * 65536);
    return grow.call(this, delta);
  };
}

/** Starts counting from zero. */
export function startCounting(): void {
  active = true;
  allocated = 0;
  largest = 0;
}

/** Stops counting; returns what was allocated since startCounting. */
export function stopCounting(): { allocated: number; largest: number } {
  active = false;
  return { allocated, largest };
}
