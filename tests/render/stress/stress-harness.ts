// Harness of tests/render/render-stress.test.ts: renders one stiff scene the way renderStill does, but with the
// G-buffer passes driven directly so that every float the pipeline produces can be read back and counted:
//
//   1. the four G-buffer targets of the layout (f16 and 10-bit unorm; GBufferPass into textures of our own, with COPY_SRC: the render
//      graph's transients have no COPY_SRC and RelitRenderer keeps its graph private);
//   2. the shading pass's colour BEFORE its final clamp, for each debug view, into an rgba32float target
//      (ReferenceShadePass with shade-reference.wgsl's final `clamp(color, 0, 1)` removed: WGSL's clamp/min/max of
//      a NaN may return either operand, so after the clamp a NaN is indistinguishable from 0 or 1);
//   3. renderStill itself (RGBA8) for each view, which must agree with the clamped float output to ±1 LSB: the
//      8-bit image the CLI writes is the one the counts above describe.
//
// Everything runs inside withErrorScopes, so a validation error fails the case.
import type { SplatCloud } from '../../../src/loader/splat-cloud.ts';
import { packSplats } from '../../../src/loader/splat-packing.ts';
import { DepthSorter } from '../../../src/loader/depth-sort.ts';
import { guessUpAxis } from '../../../src/loader/up-axis.ts';
import { SplatBuffers } from '../../../src/render/splat-buffers.ts';
import {
  GBUFFER_HAS_DEPTH,
  GBUFFER_LAYOUT_FORMATS,
  GBufferPass,
  MATERIAL_TARGETS,
  SURFEL_NEAR,
  type GBufferLayout,
  type GBufferTarget,
} from '../../../src/render/gbuffer-pass.ts';
import { ReferenceShadePass, type Background, type DebugView } from '../../../src/render/shade-pass.ts';
import { cameraMatrices, type PinholeCamera } from '../../../src/render/camera.ts';
import { renderStill } from '../../../src/render/render-scene.ts';
import { environmentRotation } from '../../../src/ibl/environment-rotation.ts';
import type { EnvironmentMaps } from '../../../src/ibl/environment.ts';
import type { HdrImage } from '../../../src/ibl/rgbe/rgbe-image.ts';
import { readHalfTextureLevel, readRgb10a2Texture } from '../../../src/gpu/read-half-texture.ts';
import { withErrorScopes } from '../../gpu/webgpu-common.ts';

/** The views the stress test looks at: the shaded image and the debug views that carry the risky arithmetic. */
export const STRESS_VIEWS: readonly DebugView[] = ['shaded', 'normal', 'env', 'alpha', 'depth'];

/** renderStill's clip planes for the depth sort (src/render/render-scene.ts). */
const SORT_NEAR = 0.01,
  SORT_FAR = 1e4;

/** Where non-finite values were found: a count and the first few (x, y, channel, value). */
export interface BadValues {
  count: number;
  first: string[];
}

export interface TargetStats extends BadValues {
  /** min / max of each channel over finite values. */
  min: number[];
  max: number[];
}

export interface StressResult {
  readonly layout: GBufferLayout;
  readonly width: number;
  readonly height: number;
  readonly visible: number;
  /** The depthFar the G-buffer stored depth against (surface.z / α = view depth / depthFar). */
  readonly depthFar: number;
  readonly gbuffer: Record<GBufferTarget, Float32Array>;
  readonly gbufferStats: Record<GBufferTarget, TargetStats>;
  /** Unclamped shading output (rgba) per view. */
  readonly unclamped: Map<DebugView, Float32Array>;
  readonly unclampedBad: Map<DebugView, BadValues>;
  /** renderStill's RGBA8 per view. */
  readonly still: Map<DebugView, Uint8Array>;
  /** Channels where renderStill differs from round(clamp(unclamped) · 255) by more than 1, per view. */
  readonly stillMismatch: Map<DebugView, BadValues>;
}

function scan(data: Float32Array, width: number, channels: number): TargetStats {
  const stats: TargetStats = {
    count: 0,
    first: [],
    min: Array(channels).fill(Infinity),
    max: Array(channels).fill(-Infinity),
  };
  for (let i = 0; i < data.length; i++) {
    const v = data[i],
      c = i % channels;
    if (!Number.isFinite(v)) {
      stats.count++;
      const t = (i - c) / channels;
      if (stats.first.length < 4) stats.first.push(`(${t % width}, ${Math.floor(t / width)}).${'rgba'[c]} = ${v}`);
      continue;
    }
    if (v < stats.min[c]) stats.min[c] = v;
    if (v > stats.max[c]) stats.max[c] = v;
  }
  return stats;
}

/** Reads an rgba32float texture back (256-byte row padding). */
async function readFloat32Texture(device: GPUDevice, texture: GPUTexture): Promise<Float32Array> {
  const { width, height } = texture;
  const bytesPerRow = Math.ceil((width * 16) / 256) * 256;
  const staging = device.createBuffer({
    label: 'stress.readFloat32.staging',
    size: bytesPerRow * height,
    usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
  });
  try {
    const encoder = device.createCommandEncoder({ label: 'stress.readFloat32' });
    encoder.copyTextureToBuffer({ texture }, { buffer: staging, bytesPerRow }, [width, height]);
    device.queue.submit([encoder.finish()]);
    await staging.mapAsync(GPUMapMode.READ);
    const raw = new Float32Array(staging.getMappedRange().slice(0));
    const out = new Float32Array(width * height * 4);
    for (let row = 0; row < height; row++)
      out.set(raw.subarray((row * bytesPerRow) / 4, (row * bytesPerRow) / 4 + width * 4), row * width * 4);
    return out;
  } finally {
    staging.destroy();
  }
}

const CLAMP_EXPRESSION = 'clamp(color, vec3f(0.0), vec3f(1.0))';

/**
 * A ReferenceShadePass whose shaders return `color` unclamped; everything else (uniform packing, bindings, the
 * background variants, the pipelines) is the real pass. There is no public way to ask for this, so the pass gets a
 * device whose createShaderModule removes the final clamp from each module it makes, and throws if a module has no
 * such clamp (shade-reference.wgsl changed: update CLAMP_EXPRESSION).
 */
export function createUnclampedShadePass(device: GPUDevice, layout: GBufferLayout = 'precise'): ReferenceShadePass {
  const createShaderModule = (descriptor: GPUShaderModuleDescriptor): GPUShaderModule => {
    const parts = descriptor.code.split(CLAMP_EXPRESSION);
    if (parts.length !== 2)
      throw new Error(
        `stress harness: shader module '${descriptor.label}' has ${parts.length - 1} × "${CLAMP_EXPRESSION}", expected 1`,
      );
    return device.createShaderModule({
      ...descriptor,
      label: `${descriptor.label}.unclamped`,
      code: parts.join('color'),
    });
  };
  const patched = new Proxy(device, {
    get(target, prop) {
      if (prop === 'createShaderModule') return createShaderModule;
      const value: unknown = Reflect.get(target, prop, target);
      return typeof value === 'function' ? (value as (...args: unknown[]) => unknown).bind(target) : value;
    },
  });
  return new ReferenceShadePass(patched, 'rgba32float', layout);
}

/**
 * `device` with createShaderModule and createRenderPipeline memoised by descriptor (modules by code; pipelines by
 * their descriptor, with the GPU objects in it by identity). On SwiftShader every new pipeline object costs
 * 0.2–0.7 s of JIT, and renderStill makes a fresh renderer, hence fresh pipelines, per call: with 5 views × 14 cases
 * that alone would be ~40 s. WebGPU modules and pipelines are immutable, so sharing identical ones changes nothing
 * else; every other call goes to the device unchanged.
 */
export function pipelineCachingDevice(device: GPUDevice): GPUDevice {
  const modules = new Map<string, GPUShaderModule>();
  const pipelines = new Map<string, GPURenderPipeline>();
  const ids = new WeakMap<object, number>();
  let next = 0;
  const key = (descriptor: GPURenderPipelineDescriptor): string =>
    JSON.stringify(descriptor, (_k, v: unknown) => {
      if (v === null || typeof v !== 'object' || Array.isArray(v) || Object.getPrototypeOf(v) === Object.prototype)
        return v;
      let id = ids.get(v);
      if (id === undefined) ids.set(v, (id = ++next));
      return `#object${id}`;
    });
  return new Proxy(device, {
    get(target, prop) {
      if (prop === 'createShaderModule') {
        return (d: GPUShaderModuleDescriptor): GPUShaderModule => {
          let m = modules.get(d.code);
          if (!m) modules.set(d.code, (m = target.createShaderModule(d)));
          return m;
        };
      }
      if (prop === 'createRenderPipeline') {
        return (d: GPURenderPipelineDescriptor): GPURenderPipeline => {
          const k = key(d);
          let p = pipelines.get(k);
          if (!p) pipelines.set(k, (p = target.createRenderPipeline(d)));
          return p;
        };
      }
      const value: unknown = Reflect.get(target, prop, target);
      return typeof value === 'function' ? (value as (...args: unknown[]) => unknown).bind(target) : value;
    },
  });
}

export interface StressInputs {
  readonly device: GPUDevice;
  readonly cloud: SplatCloud;
  readonly camera: PinholeCamera;
  /** The image renderStill gets, and the maps built from it once (buildEnvironmentMaps(device, image, 'reference')). */
  readonly environment: { readonly image: HdrImage; readonly maps: EnvironmentMaps };
  readonly shade: ReferenceShadePass;
  readonly views?: readonly DebugView[];
  /** renderStill's background option (default white); 'environment' needs maps built with { sky: true }. */
  readonly background?: Background;
  /** The G-buffer layout (default precise); `shade` must decode the same one. A layout without depth skips that view. */
  readonly layout?: GBufferLayout;
}

export async function stressRender(inputs: StressInputs): Promise<StressResult> {
  const { device, cloud, camera, environment, shade } = inputs;
  const layout = inputs.layout ?? 'precise';
  const views = (inputs.views ?? STRESS_VIEWS).filter((v) => v !== 'depth' || GBUFFER_HAS_DEPTH[layout]);
  const formats = GBUFFER_LAYOUT_FORMATS[layout];
  const maps = environment.maps;
  if (maps.mode !== 'reference') throw new Error('stress harness: reference maps expected');
  const { width, height } = camera;
  // renderStill's own set-up, step by step.
  const upAxis = guessUpAxis(cloud).axis;
  const packed = packSplats(cloud);
  const extent = Math.max(...[0, 1, 2].map((a) => packed.quantization.extent[a]));
  const distance = Math.hypot(
    ...[0, 1, 2].map((a) => camera.eye[a] - (packed.quantization.min[a] + packed.quantization.extent[a] / 2)),
  );
  const far = distance + extent;
  const background: Background = inputs.background === undefined ? [1, 1, 1] : inputs.background;
  if (background === 'environment' && !maps.sky)
    throw new Error('stress harness: the environment background needs maps built with { sky: true }');
  const order = new Uint32Array(packed.count);
  const m = cameraMatrices(camera, SORT_NEAR, SORT_FAR);
  const { visible } = new DepthSorter(packed.streams.centers.data).sort(m.view, 'precise', order, SURFEL_NEAR);

  const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_SRC;
  const targets = MATERIAL_TARGETS.map((t) =>
    device.createTexture({ label: `stress.gbuffer.${t}`, size: [width, height], format: formats[t], usage }),
  );
  const output = device.createTexture({
    label: 'stress.unclamped',
    size: [width, height],
    format: 'rgba32float',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  const splats = new SplatBuffers(device, {
    kind: packed.kind,
    count: packed.count,
    shDegree: packed.shDegree,
    quantization: packed.quantization,
    records: packed.streams.records.data,
    shRest: packed.streams.shRest?.data ?? null,
  });
  const gbuffer = {} as Record<GBufferTarget, Float32Array>;
  const gbufferStats = {} as Record<GBufferTarget, TargetStats>;
  const unclamped = new Map<DebugView, Float32Array>();
  const unclampedBad = new Map<DebugView, BadValues>();
  let pass: GBufferPass | null = null;
  try {
    splats.setOrder(order, visible);
    const gbufferViews = targets.map((t) => t.createView());
    await withErrorScopes(device, 'stress G-buffer pass', () => {
      pass = new GBufferPass(device, splats, layout);
      const encoder = device.createCommandEncoder({ label: 'stress.gbuffer' });
      pass.encode(encoder, gbufferViews, {
        viewProjection: m.viewProjection,
        view: m.view,
        cameraPosition: camera.eye,
        width,
        height,
        depthFar: far,
        focal: m.focal,
      });
      device.queue.submit([encoder.finish()]);
    });
    for (const [i, t] of MATERIAL_TARGETS.entries()) {
      gbuffer[t] =
        formats[t] === 'rgb10a2unorm'
          ? await readRgb10a2Texture(device, targets[i])
          : await readHalfTextureLevel(device, targets[i], 4);
      gbufferStats[t] = scan(gbuffer[t], width, 4);
    }
    const rotation = environmentRotation({ up: upAxis, yaw: 0 });
    for (const view of views) {
      await withErrorScopes(device, `stress shade pass (${view})`, () => {
        const encoder = device.createCommandEncoder({ label: `stress.shade.${view}` });
        shade.encode(
          encoder,
          output.createView(),
          {
            gbuffer: gbufferViews,
            environment: maps.environment.atlas.view,
            brdfLut: maps.brdfLut,
            ...(maps.sky ? { sky: maps.sky.createView() } : {}),
          },
          {
            view: m.view,
            cameraPosition: camera.eye,
            focal: m.focal,
            width,
            height,
            environmentRotation: rotation,
            background,
          },
          view,
        );
        device.queue.submit([encoder.finish()]);
      });
      const data = await readFloat32Texture(device, output);
      unclamped.set(view, data);
      const { count, first } = scan(data, width, 4);
      unclampedBad.set(view, { count, first });
    }
  } finally {
    (pass as GBufferPass | null)?.destroy();
    splats.destroy();
    output.destroy();
    for (const t of targets) t.destroy();
  }

  const still = new Map<DebugView, Uint8Array>();
  const stillMismatch = new Map<DebugView, BadValues>();
  for (const view of views) {
    const r = await withErrorScopes(device, `renderStill (${view})`, () =>
      renderStill(device, cloud, environment.image, { camera, mode: 'reference', view, background, gbuffer: layout }),
    );
    if (r.visibleSplats !== visible)
      throw new Error(`stress harness: renderStill saw ${r.visibleSplats} visible splats, the harness ${visible}`);
    still.set(view, r.rgba);
    const f = unclamped.get(view)!;
    const bad: BadValues = { count: 0, first: [] };
    for (let i = 0; i < r.rgba.length; i++) {
      const x = f[i];
      const want = Number.isFinite(x) ? Math.round(Math.min(1, Math.max(0, x)) * 255) : NaN;
      if (!(Math.abs(r.rgba[i] - want) <= 1)) {
        bad.count++;
        const t = i >> 2;
        if (bad.first.length < 4)
          bad.first.push(`(${t % width}, ${Math.floor(t / width)}).${'rgba'[i & 3]}: still ${r.rgba[i]}, float ${x}`);
      }
    }
    stillMismatch.set(view, bad);
  }
  return {
    layout,
    width,
    height,
    visible,
    depthFar: far,
    gbuffer,
    gbufferStats,
    unclamped,
    unclampedBad,
    still,
    stillMismatch,
  };
}

/** The G-buffer's α at texel offset i (a multiple of 4): the precise layout keeps it in base.a, the compact one in surface.b. */
export function gbufferAlpha(r: StressResult, i: number): number {
  return r.layout === 'compact' ? r.gbuffer.surface[i + 2] : r.gbuffer.base[i + 3];
}

/** Pixels whose G-buffer alpha is above `threshold` (something was drawn there). */
export function coveredPixels(r: StressResult, threshold = 1 / 255): number {
  let n = 0;
  for (let i = 0; i < r.gbuffer.base.length; i += 4) if (gbufferAlpha(r, i) > threshold) n++;
  return n;
}

function preciseProblems(r: StressResult): string[] {
  const out: string[] = [];
  const base = r.gbufferStats.base;
  if (base.min[3] < 0 || base.max[3] > 1)
    out.push(`G-buffer base: alpha in [${base.min[3]}, ${base.max[3]}], outside [0, 1]`);
  // The f16 targets blend the same α with the same factors as base: their .a must agree (to f16 rounding). The
  // unorm ones (albedo, surface) store no usable α; each of their channels is a weighted sum of values in [0, 1]
  // with weights summing to α, so lies in [0, α] up to the 10-bit rounding of each blend step.
  let alphaSpread = 0,
    overAlpha = 0;
  for (let i = 0; i < r.gbuffer.base.length; i += 4) {
    for (const t of MATERIAL_TARGETS) {
      if (GBUFFER_LAYOUT_FORMATS.precise[t] !== 'rgb10a2unorm') {
        alphaSpread = Math.max(alphaSpread, Math.abs(r.gbuffer[t][i + 3] - r.gbuffer.base[i + 3]));
        continue;
      }
      for (let c = 0; c < 3; c++) {
        // Depth / far saturates at 1 where a hit lies past `far` (gbuffer-pass.ts): only its sign is checked.
        const over = t === 'surface' && c === 2 ? 0 : r.gbuffer[t][i + c] - r.gbuffer.base[i + 3];
        overAlpha = Math.max(overAlpha, over, -r.gbuffer[t][i + c]);
      }
    }
  }
  if (!(alphaSpread <= 1e-3)) out.push(`G-buffer: the f16 targets' alpha differ by up to ${alphaSpread}`);
  if (!(overAlpha <= 0.01)) out.push(`G-buffer: a material sum lies outside [0, α] by up to ${overAlpha}`);
  return out;
}

/**
 * The compact layout (shaders/render/gbuffer-layout-compact.wgsl): every channel is 10-bit unorm, so in [0, 1]
 * by construction; what can go wrong is the sums against α (surface.b): albedo, reflectance and roughness are sums
 * of values in [0, 1] with weights summing to α, and the normal target holds Σw·(n + 1)/2, also in [0, α], up to the
 * 10-bit rounding of each blend step. The base target saturates at GBUFFER_BASE_RANGE by design: not checked.
 */
function compactProblems(r: StressResult): string[] {
  let overAlpha = 0;
  for (let i = 0; i < r.gbuffer.base.length; i += 4) {
    const alpha = gbufferAlpha(r, i);
    for (const [t, channels] of [
      ['normal', 3],
      ['albedo', 3],
      ['surface', 2],
    ] as const) {
      for (let c = 0; c < channels; c++)
        overAlpha = Math.max(overAlpha, r.gbuffer[t][i + c] - alpha, -r.gbuffer[t][i + c]);
    }
  }
  return overAlpha <= 0.01 ? [] : [`G-buffer (compact): a sum lies outside [0, α] by up to ${overAlpha}`];
}

/**
 * Every problem of a result as a line of text (empty when sane): non-finite G-buffer values, G-buffer alpha
 * outside [0, 1], differing between the f16 targets, or unorm material sums outside [0, α], non-finite unclamped shading output per view, the
 * alpha view outside [0, 1], and renderStill disagreeing with the float output.
 */
export function problems(r: StressResult): string[] {
  const out: string[] = [];
  for (const t of MATERIAL_TARGETS) {
    const s = r.gbufferStats[t];
    if (s.count > 0) out.push(`G-buffer ${t}: ${s.count} non-finite values, e.g. ${s.first.join('; ')}`);
  }
  if (r.layout === 'compact') out.push(...compactProblems(r));
  else out.push(...preciseProblems(r));
  for (const [view, bad] of r.unclampedBad)
    if (bad.count > 0)
      out.push(`shade '${view}' (unclamped): ${bad.count} non-finite values, e.g. ${bad.first.join('; ')}`);
  const alpha = r.unclamped.get('alpha');
  if (alpha) {
    const s = scan(alpha, r.width, 4);
    if (s.min[0] < 0 || s.max[0] > 1) out.push(`shade 'alpha': values in [${s.min[0]}, ${s.max[0]}], outside [0, 1]`);
  }
  for (const [view, bad] of r.stillMismatch)
    if (bad.count > 0)
      out.push(
        `renderStill '${view}' differs from the float output in ${bad.count} channels, e.g. ${bad.first.join('; ')}`,
      );
  return out;
}
