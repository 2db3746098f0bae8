// Portable WebGPU test helpers, shared by the Dawn (Node) helpers in
// tests/gpu/dawn-device.ts and the in-browser test pages under
// tests/browser/pages/. Pure TypeScript + WebGPU API, no Node or DOM imports,
// so a Vite-served page can import it too.
//
// 1. What "Safari-like" means: src/gpu/safari-like.ts (the devices of benches and the CLI use it too).
export {
  SAFARI_MISSING_FEATURES,
  IMPLICIT_FEATURES,
  SPEC_DEFAULT_LIMITS,
  adapterInfoOf,
  formatAdapterInfo,
  safariLikeProblems,
  assertSafariLike,
  safariLikeDeviceDescriptor,
  type SpecLimitName,
  type AdapterInfo,
} from '../../src/gpu/safari-like.ts';

// ---------------------------------------------------------------------------
// 2. Error scopes, buffer readback and one-shot compute dispatches.

/**
 * Runs `fn` inside validation / out-of-memory / internal error scopes and
 * throws the first GPU error (with `what` in the message) instead of letting
 * it become an uncaptured error that only shows up as wrong numbers.
 */
export async function withErrorScopes<T>(device: GPUDevice, what: string, fn: () => T | Promise<T>): Promise<T> {
  device.pushErrorScope('internal');
  device.pushErrorScope('out-of-memory');
  device.pushErrorScope('validation');
  let result: T | undefined;
  let failure: { error: unknown } | null = null;
  try {
    result = await fn();
  } catch (error) {
    failure = { error };
  }
  // Popped innermost first: validation, out-of-memory, internal.
  const kinds = ['validation', 'out-of-memory', 'internal'] as const;
  const errors: (GPUError | null)[] = [];
  for (let i = 0; i < kinds.length; i++) errors.push(await device.popErrorScope());
  const i = errors.findIndex((e) => e !== null);
  if (i >= 0) {
    throw new Error(
      `GPU ${kinds[i]} error during ${what}: ${errors[i]!.message}`,
      failure ? { cause: failure.error } : undefined,
    );
  }
  if (failure) throw failure.error;
  return result as T;
}

/**
 * Copies `size` bytes of `buffer` (which needs COPY_SRC usage) starting at
 * `offset` into a fresh ArrayBuffer. Sizes/offsets must be multiples of 4.
 */
export async function readBuffer(device: GPUDevice, buffer: GPUBuffer, size: number, offset = 0): Promise<ArrayBuffer> {
  const staging = device.createBuffer({
    label: 'readBuffer staging',
    size,
    usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST,
  });
  try {
    await withErrorScopes(device, 'readBuffer copy', () => {
      const enc = device.createCommandEncoder({ label: 'readBuffer' });
      enc.copyBufferToBuffer(buffer, offset, staging, 0, size);
      device.queue.submit([enc.finish()]);
    });
    await staging.mapAsync(GPUMapMode.READ);
    return staging.getMappedRange().slice(0);
  } finally {
    staging.destroy();
  }
}

/** One @group(0) binding of a {@link runCompute} dispatch. */
export interface ComputeBinding {
  /** @binding(n) in @group(0). */
  binding: number;
  type: 'uniform' | 'read-only-storage' | 'storage';
  /** Initial contents, or a byte size for a zero-filled buffer. */
  data: ArrayBuffer | ArrayBufferView | number;
}

export type Workgroups = number | readonly [number, number?, number?];

/**
 * Compiles `code` (entry point `entryPoint`, default 'main'), binds one
 * buffer per entry of `bindings` in @group(0) (auto layout), dispatches
 * `workgroups` once and returns the final contents of every buffer, indexed
 * like `bindings`. Shader compilation errors and GPU validation errors throw.
 */
export async function runCompute(
  device: GPUDevice,
  code: string,
  bindings: readonly ComputeBinding[],
  workgroups: Workgroups,
  entryPoint = 'main',
): Promise<ArrayBuffer[]> {
  const module = device.createShaderModule({ label: 'runCompute', code });
  const info = await module.getCompilationInfo();
  const errs = info.messages.filter((m) => m.type === 'error');
  if (errs.length > 0) {
    throw new Error(
      `WGSL compilation failed:\n${errs.map((m) => `  ${m.lineNum}:${m.linePos} ${m.message}`).join('\n')}`,
    );
  }
  const usageOf: Record<ComputeBinding['type'], number> = {
    uniform: GPUBufferUsage.UNIFORM,
    'read-only-storage': GPUBufferUsage.STORAGE,
    storage: GPUBufferUsage.STORAGE,
  };
  const buffers: GPUBuffer[] = [];
  try {
    const sizes: number[] = [];
    await withErrorScopes(device, 'runCompute dispatch', () => {
      for (const b of bindings) {
        const bytes =
          typeof b.data === 'number'
            ? null
            : b.data instanceof ArrayBuffer
              ? new Uint8Array(b.data)
              : new Uint8Array(b.data.buffer, b.data.byteOffset, b.data.byteLength);
        const size = Math.max(16, Math.ceil((bytes ? bytes.byteLength : (b.data as number)) / 16) * 16);
        sizes.push(size);
        const buf = device.createBuffer({
          label: `runCompute binding ${b.binding}`,
          size,
          usage: usageOf[b.type] | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST,
        });
        buffers.push(buf);
        if (bytes) device.queue.writeBuffer(buf, 0, bytes, 0, bytes.byteLength);
      }
      const pipeline = device.createComputePipeline({
        label: 'runCompute',
        layout: 'auto',
        compute: { module, entryPoint },
      });
      const bindGroup = device.createBindGroup({
        label: 'runCompute',
        layout: pipeline.getBindGroupLayout(0),
        entries: bindings.map((b, i) => ({ binding: b.binding, resource: { buffer: buffers[i]! } })),
      });
      const [x, y = 1, z = 1] = typeof workgroups === 'number' ? [workgroups] : workgroups;
      const enc = device.createCommandEncoder({ label: 'runCompute' });
      const pass = enc.beginComputePass({ label: 'runCompute' });
      pass.setPipeline(pipeline);
      pass.setBindGroup(0, bindGroup);
      pass.dispatchWorkgroups(x, y, z);
      pass.end();
      device.queue.submit([enc.finish()]);
    });
    const out: ArrayBuffer[] = [];
    for (let i = 0; i < bindings.length; i++) {
      const b = bindings[i]!;
      const want = typeof b.data === 'number' ? b.data : b.data.byteLength;
      out.push((await readBuffer(device, buffers[i]!, sizes[i]!)).slice(0, want));
    }
    return out;
  } finally {
    for (const b of buffers) b.destroy();
  }
}

// ---------------------------------------------------------------------------
// 3. Reachability smoke kernel, shared by tests/gpu/dawn-reachable.test.ts and
// tests/browser/pages/webgpu-smoke.ts so both paths check the same numbers.
// It exercises a uniform, a read-only storage input, two read-write outputs,
// workgroup memory + barrier, a bounds check (tail stays zero) and several
// workgroups.

export const SMOKE_WORKGROUP_SIZE = 64;
export const SMOKE_WORKGROUPS = 4;
/** Elements in every buffer. */
export const SMOKE_LENGTH = SMOKE_WORKGROUP_SIZE * SMOKE_WORKGROUPS;
/** Elements the kernel writes; the rest must stay zero. */
export const SMOKE_COUNT = SMOKE_LENGTH - 6;
export const SMOKE_MUL = 3;
export const SMOKE_ADD = 7;

export const SMOKE_WGSL = /* wgsl */ `
struct Params { mul: u32, add: u32, count: u32, pad: u32 }
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> input: array<f32>;
@group(0) @binding(2) var<storage, read_write> outU: array<u32>;
@group(0) @binding(3) var<storage, read_write> outF: array<f32>;

var<workgroup> tile: array<u32, ${SMOKE_WORKGROUP_SIZE}>;

@compute @workgroup_size(${SMOKE_WORKGROUP_SIZE})
fn main(@builtin(global_invocation_id) gid: vec3u,
        @builtin(local_invocation_index) li: u32,
        @builtin(workgroup_id) wg: vec3u) {
  let i = gid.x;
  tile[li] = i;
  workgroupBarrier();
  if (i >= params.count) { return; }
  let mirrored = tile[${SMOKE_WORKGROUP_SIZE - 1}u - li];
  outU[i] = i * params.mul + params.add + (mirrored << 16u);
  outF[i] = input[i] * 0.5 + f32(wg.x);
}
`;

/** Uniform contents: mul, add, count, pad. */
export function smokeParams(): Uint32Array {
  return new Uint32Array([SMOKE_MUL, SMOKE_ADD, SMOKE_COUNT, 0]);
}

/** Input contents: i * 0.25 (exact in f32). */
export function smokeInput(): Float32Array {
  return Float32Array.from({ length: SMOKE_LENGTH }, (_, i) => i * 0.25);
}

export interface SmokeValues {
  u32: number[];
  f32: number[];
}

/** Runs the smoke kernel on `device` and returns what it wrote. */
export async function runSmokeKernel(device: GPUDevice): Promise<SmokeValues> {
  const [, , u, f] = await runCompute(
    device,
    SMOKE_WGSL,
    [
      { binding: 0, type: 'uniform', data: smokeParams() },
      { binding: 1, type: 'read-only-storage', data: smokeInput() },
      { binding: 2, type: 'storage', data: SMOKE_LENGTH * 4 },
      { binding: 3, type: 'storage', data: SMOKE_LENGTH * 4 },
    ],
    SMOKE_WORKGROUPS,
  );
  return { u32: [...new Uint32Array(u!)], f32: [...new Float32Array(f!)] };
}

/** The exact values the kernel must produce. */
export function smokeExpected(): SmokeValues {
  const u32: number[] = [];
  const f32: number[] = [];
  for (let i = 0; i < SMOKE_LENGTH; i++) {
    if (i >= SMOKE_COUNT) {
      u32.push(0);
      f32.push(0);
      continue;
    }
    const wg = Math.floor(i / SMOKE_WORKGROUP_SIZE);
    const li = i % SMOKE_WORKGROUP_SIZE;
    const mirrored = wg * SMOKE_WORKGROUP_SIZE + (SMOKE_WORKGROUP_SIZE - 1 - li);
    u32.push((i * SMOKE_MUL + SMOKE_ADD + mirrored * 65536) >>> 0);
    f32.push(i * 0.25 * 0.5 + wg);
  }
  return { u32, f32 };
}
