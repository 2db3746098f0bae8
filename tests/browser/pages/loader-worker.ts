// Page script for tests/browser/loader-worker.test.ts: drives the real loader module worker, the sort
// scheduler, the GPU upload and the point preview in Chromium, and exposes window.loaderWorkerTest for
// page.evaluate. Every function returns plain JSON-able data; failures come back as values, never as
// uncaught errors, so the test can also assert that the page logged no error.

import { mat4 } from 'gl-matrix';
import { isRelightError } from '../../../src/errors.ts';
import {
  SplatLoader,
  startLoaderWorker,
  type LoadProgress,
  type LoadResult,
} from '../../../src/loader/splat-loader.ts';
import { SortScheduler, type DrawOrder } from '../../../src/loader/sort-scheduler.ts';
import type { LoadSource } from '../../../src/loader/messages.ts';
import { viewDepth, type SortPrecision } from '../../../src/loader/depth-sort.ts';
import { POSITION_BITS, RECORD_WORDS, WORD } from '../../../src/format/splat-layout.ts';
import { SplatBuffers } from '../../../src/render/splat-buffers.ts';
import { PointPreviewPass } from '../../support/point-preview-pass.ts';

export interface LoadReport {
  progress: LoadProgress[];
  kind: string;
  count: number;
  shDegree: number;
  upAxis: string;
  recordsByteLength: number;
  /** A transferred ArrayBuffer, not a SharedArrayBuffer. */
  recordsIsArrayBuffer: boolean;
  shRestByteLength: number | null;
  sourceBytes: number;
  timings: LoadResult['timings'];
  bounds: { min: number[]; max: number[] };
  ms: number;
}

export interface SortReport {
  precision: SortPrecision;
  visible: number;
  count: number;
  /** Every index in [0, count) exactly once. */
  isPermutation: boolean;
  /** Adjacent pairs drawn near-before-far by more than the position quantisation allows. */
  inversions: number;
  /** Adjacent pairs with strictly increasing depth at all (only quantisation-sized ones are allowed). */
  rawIncreases: number;
  firstDepth: number;
  lastDepth: number;
  sortMs: number;
  /** Which code sorted in the worker (a direct SplatLoader.sort for the same view). */
  implementation: string;
  /** The GPU order buffer read back equals the sorted indices. */
  gpuOrderMatches: boolean;
  gpuOrderMismatches: number;
  gpuErrors: string[];
}

export interface ErrorReport {
  isRelightError: boolean;
  name: string;
  code: string | null;
  message: string;
}

export interface LoaderWorkerTestApi {
  load(url: string): Promise<LoadReport>;
  sortAndUpload(precision: SortPrecision): Promise<SortReport>;
  /** Starts two loads back to back; reports how each ended. */
  abortRace(url: string): Promise<{ first: ErrorReport | 'resolved'; second: ErrorReport | { count: number } }>;
  loadError(source: { url: string } | { text: string }): Promise<ErrorReport | null>;
  /** Loads through startLoaderWorker({ workerUrl }) with a fresh worker. */
  workerUrlLoad(
    workerUrl: string,
    sceneUrl: string,
  ): Promise<{ count: number; blobBootstrap: boolean; workerOrigin: string } | ErrorReport>;
  isolation(): { crossOriginIsolated: boolean; sharedArrayBufferDefined: boolean; origin: string };
  renderPreview(): Promise<{ width: number; height: number; visible: number; gpuErrors: string[] }>;
}

declare global {
  interface Window {
    loaderWorkerTest?: LoaderWorkerTestApi;
  }
}

const abs = (url: string): string => new URL(url, location.href).href;

function errorReport(e: unknown): ErrorReport {
  return {
    isRelightError: isRelightError(e),
    name: e instanceof Error ? e.name : typeof e,
    code: isRelightError(e) ? e.code : null,
    message: e instanceof Error ? e.message : String(e),
  };
}

// One worker for most of the page's life, as an app would have.
const loader = new SplatLoader(startLoaderWorker());
let current: LoadResult | null = null;
let buffers: SplatBuffers | null = null;
let gpu: { device: GPUDevice; errors: string[] } | null = null;

async function getDevice(): Promise<{ device: GPUDevice; errors: string[] }> {
  if (gpu) return gpu;
  if (!navigator.gpu) throw new Error('navigator.gpu is missing');
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new Error('no WebGPU adapter');
  // Safari-like: no optional features, default limits.
  const device = await adapter.requestDevice({ label: 'loader-worker test', requiredFeatures: [], requiredLimits: {} });
  const errors: string[] = [];
  device.addEventListener('uncapturederror', (ev) => {
    const message = (ev as GPUUncapturedErrorEvent).error.message;
    errors.push(message);
    console.error(`uncaptured WebGPU error: ${message}`);
  });
  gpu = { device, errors };
  return gpu;
}

/** The fixed test camera: looking at the bounds centre from outside, Z up. */
function testCamera(result: LoadResult, aspect: number): { view: Float32Array; viewProj: Float32Array } {
  const { min, max } = result.scene.bounds;
  const center = [0, 1, 2].map((a) => (min[a]! + max[a]!) / 2) as [number, number, number];
  const radius = Math.hypot(max[0]! - min[0]!, max[1]! - min[1]!, max[2]! - min[2]!) / 2;
  const eye: [number, number, number] = [center[0] + 1.6 * radius, center[1] - 1.9 * radius, center[2] + 1.1 * radius];
  const up: [number, number, number] = result.scene.upAxis === 'z' ? [0, 0, 1] : [0, 1, 0];
  const view = mat4.lookAt(mat4.create(), eye, center, up) as Float32Array;
  const proj = mat4.perspectiveZO(
    mat4.create(),
    (40 * Math.PI) / 180,
    aspect,
    0.01 * radius,
    20 * radius,
  ) as Float32Array;
  const viewProj = mat4.multiply(mat4.create(), proj, view) as Float32Array;
  return { view, viewProj };
}

/** Splat centres as the GPU decodes them (quantised), from the packed records. */
function decodePositions(result: LoadResult): Float64Array {
  const { scene } = result;
  const stride = RECORD_WORDS[scene.kind];
  const w = new Uint32Array(scene.records);
  const out = new Float64Array(scene.count * 3);
  const { min, extent } = scene.quantization;
  const qMax = POSITION_BITS.map((b) => 2 ** b - 1);
  for (let i = 0; i < scene.count; i++) {
    const lo = w[i * stride + WORD.positionLo]!;
    const hi = w[i * stride + WORD.positionHi]!;
    const q = [lo & 0x1fffff, (lo >>> 21) | ((hi & 0x3ff) << 11), hi >>> 10];
    for (let a = 0; a < 3; a++) out[i * 3 + a] = min[a]! + (q[a]! / qMax[a]!) * extent[a]!;
  }
  return out;
}

/** Copies the order buffer (STORAGE | COPY_DST, not COPY_SRC) out through a compute pass and reads it back. */
async function readOrderBuffer(device: GPUDevice, order: GPUBuffer, count: number): Promise<Uint32Array> {
  const module = device.createShaderModule({
    label: 'order readback',
    code: /* wgsl */ `
      @group(0) @binding(0) var<storage, read> src: array<u32>;
      @group(0) @binding(1) var<storage, read_write> dst: array<u32>;
      @compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {
        if (id.x < arrayLength(&dst)) { dst[id.x] = src[id.x]; }
      }`,
  });
  const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: 'main' } });
  const size = count * 4;
  const copy = device.createBuffer({ size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
  const read = device.createBuffer({ size, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const bindGroup = device.createBindGroup({
    layout: pipeline.getBindGroupLayout(0),
    entries: [
      { binding: 0, resource: { buffer: order } },
      { binding: 1, resource: { buffer: copy } },
    ],
  });
  const encoder = device.createCommandEncoder();
  const pass = encoder.beginComputePass();
  pass.setPipeline(pipeline);
  pass.setBindGroup(0, bindGroup);
  pass.dispatchWorkgroups(Math.ceil(count / 64));
  pass.end();
  encoder.copyBufferToBuffer(copy, 0, read, 0, size);
  device.queue.submit([encoder.finish()]);
  await read.mapAsync(GPUMapMode.READ);
  const out = new Uint32Array(read.getMappedRange().slice(0));
  read.unmap();
  copy.destroy();
  read.destroy();
  return out;
}

const api: LoaderWorkerTestApi = {
  async load(url) {
    const progress: LoadProgress[] = [];
    const t0 = performance.now();
    const result = await loader.load({ url: abs(url) }, { onProgress: (p) => progress.push({ ...p }) });
    const ms = performance.now() - t0;
    buffers?.destroy();
    buffers = null;
    current = result;
    const { scene } = result;
    return {
      progress,
      kind: scene.kind,
      count: scene.count,
      shDegree: scene.shDegree,
      upAxis: scene.upAxis,
      recordsByteLength: scene.records.byteLength,
      recordsIsArrayBuffer: Object.prototype.toString.call(scene.records) === '[object ArrayBuffer]',
      shRestByteLength: scene.shRest?.byteLength ?? null,
      sourceBytes: scene.sourceBytes,
      timings: result.timings,
      bounds: { min: [...scene.bounds.min], max: [...scene.bounds.max] },
      ms,
    };
  },

  async sortAndUpload(precision) {
    const result = current;
    if (!result) throw new Error('load a scene first');
    const { scene } = result;
    const { view } = testCamera(result, 1);
    const t0 = performance.now();
    const order = await new Promise<DrawOrder>((resolve) => {
      const scheduler = new SortScheduler(loader, result.sceneId, scene.count, {
        precision,
        near: 0,
        onOrder: resolve,
      });
      if (!scheduler.update(view)) throw new Error('SortScheduler.update started no sort');
    });
    const sortMs = performance.now() - t0;
    const indices = order.indices.slice(0, order.visible);
    const { implementation } = await loader.sort(result.sceneId, view, precision, 0, new Uint32Array(scene.count));

    const seen = new Uint8Array(scene.count);
    let isPermutation = indices.length === scene.count;
    for (const i of indices) {
      if (i >= scene.count || seen[i]) isPermutation = false;
      else seen[i] = 1;
    }
    // Depths of the quantised centres; the worker sorted the float centres, which differ by at most half
    // a quantisation step per axis, so only increases beyond twice that bound count as wrong.
    const pos = decodePositions(result);
    const { extent } = scene.quantization;
    const bound = [0, 1, 2].reduce(
      (s, a) => s + Math.abs(view[2 + 4 * a]!) * (extent[a]! / (2 ** POSITION_BITS[a]! - 1)) * 0.5,
      0,
    );
    // Plus float32 rounding of the worker's depths.
    const tolerance = (d: number): number => 2 * bound + 2e-7 * Math.max(1, Math.abs(d));
    let inversions = 0;
    let rawIncreases = 0;
    const depthOf = (i: number): number => viewDepth(view, pos[i * 3]!, pos[i * 3 + 1]!, pos[i * 3 + 2]!);
    let previous = depthOf(indices[0]!);
    let fastTolerance = 0;
    if (precision !== 'precise') {
      // 16-bit (fast) or 21-bit (balanced) keys over (at most) the depth range of the scene's bounding sphere, whose
      // diameter is at most the bounding box diagonal: splats closer than one key step may come in either order.
      const { min, max } = scene.bounds;
      fastTolerance =
        Math.hypot(max[0] - min[0], max[1] - min[1], max[2] - min[2]) / (precision === 'fast' ? 65535 : 2 ** 21 - 1);
    }
    for (let k = 1; k < indices.length; k++) {
      const d = depthOf(indices[k]!);
      if (d > previous) rawIncreases++;
      if (d > previous + tolerance(d) + fastTolerance) inversions++;
      previous = d;
    }

    const { device, errors } = await getDevice();
    buffers?.destroy();
    buffers = new SplatBuffers(device, scene);
    buffers.setOrder(indices, indices.length);
    const gpuOrder = await readOrderBuffer(device, buffers.order, scene.count);
    let gpuOrderMismatches = 0;
    for (let k = 0; k < indices.length; k++) if (gpuOrder[k] !== indices[k]) gpuOrderMismatches++;
    return {
      precision,
      visible: order.visible,
      count: scene.count,
      isPermutation,
      inversions,
      rawIncreases,
      firstDepth: depthOf(indices[0]!),
      lastDepth: depthOf(indices[indices.length - 1]!),
      sortMs,
      implementation,
      gpuOrderMatches: gpuOrderMismatches === 0 && gpuOrder.length >= indices.length,
      gpuOrderMismatches,
      gpuErrors: [...errors],
    };
  },

  async abortRace(url) {
    const first = loader.load({ url: abs(url) }).then(
      () => 'resolved' as const,
      (e: unknown) => errorReport(e),
    );
    const second = loader.load({ url: abs(url) }).then(
      (r) => {
        current = r;
        return { count: r.scene.count };
      },
      (e: unknown) => errorReport(e),
    );
    return { first: await first, second: await second };
  },

  async loadError(source) {
    const loadSource: LoadSource =
      'url' in source
        ? { url: abs(source.url) }
        : { bytes: new TextEncoder().encode(source.text).buffer as ArrayBuffer };
    try {
      await loader.load(loadSource);
      return null;
    } catch (e) {
      return errorReport(e);
    }
  },

  async workerUrlLoad(workerUrl, sceneUrl) {
    // Watch for the blob bootstrap that startLoaderWorker uses for a worker on another origin.
    const created: string[] = [];
    const original = URL.createObjectURL;
    URL.createObjectURL = (obj: Blob | MediaSource): string => {
      if (obj instanceof Blob) created.push(obj.type);
      return original.call(URL, obj);
    };
    let worker: Worker;
    try {
      worker = startLoaderWorker({ workerUrl });
    } finally {
      URL.createObjectURL = original;
    }
    const own = new SplatLoader(worker);
    try {
      const result = await own.load({ url: abs(sceneUrl) });
      return {
        count: result.scene.count,
        blobBootstrap: created.includes('text/javascript'),
        workerOrigin: new URL(workerUrl).origin,
      };
    } catch (e) {
      return errorReport(e);
    } finally {
      own.dispose();
    }
  },

  isolation() {
    return {
      crossOriginIsolated: globalThis.crossOriginIsolated === true,
      sharedArrayBufferDefined:
        typeof (globalThis as { SharedArrayBuffer?: unknown }).SharedArrayBuffer !== 'undefined',
      origin: location.origin,
    };
  },

  async renderPreview() {
    const result = current;
    if (!result || !buffers) throw new Error('load, sort and upload a scene first');
    const { device, errors } = await getDevice();
    const canvas = document.querySelector<HTMLCanvasElement>('#preview')!;
    const context = canvas.getContext('webgpu');
    if (!context) throw new Error('no webgpu canvas context');
    const format = navigator.gpu.getPreferredCanvasFormat();
    context.configure({ device, format, alphaMode: 'opaque' });
    const pass = await PointPreviewPass.create(device, format, buffers, { pointSize: 2.5 });
    const { viewProj } = testCamera(result, canvas.width / canvas.height);
    const encoder = device.createCommandEncoder();
    pass.encode(encoder, context.getCurrentTexture().createView(), viewProj, {
      width: canvas.width,
      height: canvas.height,
    });
    device.queue.submit([encoder.finish()]);
    await device.queue.onSubmittedWorkDone();
    pass.destroy();
    return { width: canvas.width, height: canvas.height, visible: buffers.visibleCount, gpuErrors: [...errors] };
  },
};

window.loaderWorkerTest = api;
