// The `studio` shading pass (src/render/studio-shade-pass.ts, shaders/render/shade-studio.wgsl) driven directly on
// hand-made 4×2 G-buffers, under a constant studio environment (every level and direction = the constant, so
// light_lin is known) and a ramp BRDF LUT (A = NdotV, B = roughness/4 at texel centres, so the LUT coordinates are
// checked too). Pixels are compared with the closed form evaluated in float64 with the CPU twins of
// src/render/tonemap.ts: exposure, intensity, every tone map, solid and transparent backgrounds, a black
// environment, every debug view, and α = 0 pixels (finite everywhere, read back from an rgba16float target).
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { fromHalf, toHalf } from '../../src/util/half.ts';
import { buildStudioEnvironment, type StudioEnvironment } from '../../src/ibl/studio-env.ts';
import { createEquirectTexture } from '../../src/ibl/equirect-texture.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { environmentRotation } from '../../src/ibl/environment-rotation.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { cameraMatrices, type PinholeCamera } from '../../src/render/camera.ts';
import { DEBUG_VIEWS, type DebugView } from '../../src/render/shade-pass.ts';
import { StudioShadePass, type StudioShadeFrame } from '../../src/render/studio-shade-pass.ts';
import { GBUFFER_FORMATS } from '../../src/render/gbuffer-pass.ts';
import { TONE_MAP_CURVES, displayFromLinear, srgbToLinear, type Rgb, type ToneMap } from '../../src/render/tonemap.ts';

type V3 = [number, number, number];
const W = 4,
  H = 2;
const LUT_SIZE = 256;
/** The ramp LUT: B = LUT_B_SCALE · roughness. */
const LUT_B_SCALE = 0.25;
/** The constant environment (exact in f16). */
const LIGHT: V3 = [0.625, 0.875, 1.5];
const TOL = 1.5 / 255;

const camera: PinholeCamera = {
  eye: [0.3, 0.2, 3],
  target: [0, 0, 0],
  up: [0, 1, 0],
  fovyDeg: 60,
  width: W,
  height: H,
};
const matrices = cameraMatrices(camera, 0.01, 100);
const FAR = 5;

/** A pixel's material before premultiplication; `normal` may be non-unit, `nov` is its w_o · normal. */
interface PixelMaterial {
  alpha: number;
  base: V3;
  albedo: V3;
  refl: number;
  rough: number;
  depth: number;
  /** w_o · n for the (straight) normal n = scale·(cos θ·w_o + sin θ·t), t ⟂ w_o. */
  cosTheta: number;
  normalScale: number;
}

const PIXELS: PixelMaterial[] = [
  // Facing the camera (NdotV ≈ 1 → A clamps to the last texel centre).
  {
    alpha: 1,
    base: [0.8, 0.5, 0.2],
    albedo: [0.9, 0.7, 0.3],
    refl: 0.4,
    rough: 0.3,
    depth: 2.5,
    cosTheta: 1,
    normalScale: 1,
  },
  // A mirror: refl 1, rough ≈ 0, tilted and non-unit.
  {
    alpha: 1,
    base: [0.2, 0.25, 0.3],
    albedo: [1, 1, 1],
    refl: 1,
    rough: 0.02,
    depth: 3,
    cosTheta: 0.6,
    normalScale: 0.9,
  },
  // Half coverage.
  {
    alpha: 0.5,
    base: [0.6, 0.4, 0.9],
    albedo: [0.5, 0.5, 0.5],
    refl: 0.6,
    rough: 0.5,
    depth: 2.8,
    cosTheta: 0.8,
    normalScale: 1,
  },
  // Empty.
  { alpha: 0, base: [0, 0, 0], albedo: [0, 0, 0], refl: 0, rough: 0, depth: 0, cosTheta: 1, normalScale: 0 },
  // SH base above 1 (highlight compression).
  {
    alpha: 1,
    base: [1.4, 1.2, 0.9],
    albedo: [0.2, 0.3, 0.9],
    refl: 0.1,
    rough: 0.9,
    depth: 4,
    cosTheta: 0.3,
    normalScale: 1,
  },
  // Back-facing normal at an edge: NdotV < 0 → A clamps to the first texel centre.
  {
    alpha: 0.25,
    base: [0.3, 0.6, 0.2],
    albedo: [0.8, 0.2, 0.1],
    refl: 0.8,
    rough: 0.15,
    depth: 3.5,
    cosTheta: -0.4,
    normalScale: 1,
  },
  // Dark base in the EOTF's linear segment and the tone maps' toe.
  {
    alpha: 0.9,
    base: [0.02, 0.03, 0.01],
    albedo: [0.03, 0.02, 0.04],
    refl: 0.2,
    rough: 0.7,
    depth: 1.5,
    cosTheta: 0.95,
    normalScale: 1.1,
  },
  // Plain dielectric grey.
  {
    alpha: 1,
    base: [0.5, 0.5, 0.5],
    albedo: [0.5, 0.5, 0.5],
    refl: 0,
    rough: 1,
    depth: 4.9,
    cosTheta: 0.5,
    normalScale: 1,
  },
];

const h = (x: number) => fromHalf(toHalf(x));
const dot = (a: readonly number[], b: readonly number[]) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm = (a: readonly number[]): V3 => {
  const l = Math.hypot(a[0], a[1], a[2]);
  return [a[0] / l, a[1] / l, a[2] / l];
};
const cross = (a: readonly number[], b: readonly number[]): V3 => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];

/** The shader's camera ray through the centre of pixel (col, row), from the same view matrix. */
function pixelRay(col: number, row: number): V3 {
  const v = matrices.view,
    f = matrices.focal;
  const c = [(col + 0.5 - W / 2) / f, -(row + 0.5 - H / 2) / f, -1];
  const cx = [v[0], v[4], v[8]],
    cy = [v[1], v[5], v[9]],
    cz = [v[2], v[6], v[10]];
  return norm([0, 1, 2].map((k) => c[0] * cx[k] + c[1] * cy[k] + c[2] * cz[k]));
}

/**
 * What the G-buffer holds at a pixel, as the four targets store it (gbuffer-pass.ts): base and normal in f16,
 * albedo and surface in 10-bit unorm. The .a of the unorm targets is not read by the pass (written as 1).
 */
interface Stored {
  base: number[];
  normal: number[];
  albedo: number[];
  surface: number[];
}
const q10 = (x: number) => Math.round(Math.min(1, Math.max(0, x)) * 1023) / 1023;

function stored(i: number): Stored {
  const p = PIXELS[i];
  const wo = pixelRay(i % W, Math.floor(i / W)).map((x) => -x);
  const t = norm(cross(wo, [0.3, 1, 0.1]));
  const sin = Math.sqrt(Math.max(0, 1 - p.cosTheta ** 2));
  const n = [0, 1, 2].map((k) => p.normalScale * (p.cosTheta * wo[k] + sin * t[k]));
  const a = p.alpha;
  return {
    base: [...p.base.map((x) => a * x), a].map(h),
    normal: [...n.map((x) => a * x), a].map(h),
    albedo: [...p.albedo.map((x) => q10(a * x)), 1],
    surface: [q10(a * p.refl), q10(a * p.rough), q10((a * p.depth) / FAR), 1], // the G-buffer stores depth/far
  };
}
const STORED = PIXELS.map((_, i) => stored(i));

function clamp01(x: number) {
  return Math.min(1, Math.max(0, x));
}

/** The ramp LUT read with the linear, clamp-to-edge sampler: value (i + ½)/256 at texel i is exact in between. */
const lutA = (nov: number) => Math.min((LUT_SIZE - 0.5) / LUT_SIZE, Math.max(0.5 / LUT_SIZE, clamp01(nov)));
const lutB = (rough: number) =>
  LUT_B_SCALE * Math.min((LUT_SIZE - 0.5) / LUT_SIZE, Math.max(0.5 / LUT_SIZE, clamp01(rough)));

interface Geometry {
  alpha: number;
  n: V3;
  nov: number;
  refl: number;
  rough: number;
}

/** With a material override, every splat had (refl, rough): the sums are value·α. */
interface Override {
  reflectance: number;
  roughness: number;
}

function geometry(i: number, override?: Override): Geometry {
  const s = STORED[i];
  const alpha = s.base[3];
  const inv = 1 / Math.max(alpha, 1e-6);
  const wo = pixelRay(i % W, Math.floor(i / W)).map((x) => -x);
  const n: V3 = [s.normal[0] * inv, s.normal[1] * inv, s.normal[2] * inv];
  const [refl, rough] = override
    ? [override.reflectance * alpha, override.roughness * alpha]
    : [s.surface[0], s.surface[1]];
  return { alpha, n, nov: dot(wo, n), refl, rough };
}

/** α·EOTF(x/α): the pass's linearisation of a premultiplied sRGB-domain sum. */
function linearPremultiplied(x: readonly number[], alpha: number): V3 {
  const inv = 1 / Math.max(alpha, 1e-6);
  return [0, 1, 2].map((k) => alpha * srgbToLinear(Math.max(0, x[k]) * inv)) as V3;
}

/** The linear shaded colour c (before background and exposure), closed form of shade-studio.wgsl. */
function shadedLinear(i: number, light: Rgb, intensity: number, override?: Override): V3 {
  const s = STORED[i];
  const g = geometry(i, override);
  const base = linearPremultiplied(s.base, g.alpha);
  const albedo = linearPremultiplied(s.albedo, g.alpha);
  const A = lutA(g.nov),
    B = lutB(g.rough);
  return [0, 1, 2].map(
    (k) =>
      (1 - g.refl) * base[k] + intensity * light[k] * g.alpha * ((0.04 * (1 - g.refl) + albedo[k] * g.refl) * A + B),
  ) as V3;
}

interface Look {
  exposureEv: number;
  intensity: number;
  toneMap: ToneMap;
  /** Display sRGB, or null for transparent. */
  background: Rgb | null;
}

/** Expected rgba in [0, 1] of the shaded view. */
function expectedShaded(i: number, look: Look, light: Rgb): number[] {
  const c = shadedLinear(i, light, look.intensity);
  const alpha = STORED[i].base[3];
  const inv = 1 / Math.max(alpha, 1e-6);
  const object = displayFromLinear([c[0] * inv, c[1] * inv, c[2] * inv], look.exposureEv, look.toneMap).map(
    (x) => x * alpha,
  );
  // A solid background is composited in display space, after the tone map: it shows exactly as given.
  if (look.background) return [...object.map((x, k) => x + look.background![k] * (1 - alpha)), 1];
  return [...object, alpha];
}

/** Expected rgba in [0, 1] of a debug view. */
function expectedView(i: number, view: DebugView, look: Look, light: Rgb): number[] {
  if (view === 'shaded') return expectedShaded(i, look, light);
  const s = STORED[i];
  const g = geometry(i);
  const inv = 1 / Math.max(g.alpha, 1e-6);
  let rgb: number[];
  switch (view) {
    case 'base':
      rgb = s.base.slice(0, 3);
      break;
    case 'normal':
      rgb = g.n.map((x) => x * 0.5 + 0.5);
      break;
    case 'roughness':
      rgb = [g.rough, g.rough, g.rough];
      break;
    case 'reflectance':
      rgb = [g.refl, g.refl, g.refl];
      break;
    case 'albedo':
      rgb = s.albedo.slice(0, 3);
      break;
    case 'env':
      rgb = displayFromLinear(light.map((x) => x * look.intensity) as V3, look.exposureEv, look.toneMap);
      break;
    case 'alpha':
      rgb = [g.alpha, g.alpha, g.alpha];
      break;
    case 'depth':
      rgb = Array(3).fill(s.surface[2] * inv);
      break;
  }
  return [...rgb.map(clamp01), look.background ? 1 : g.alpha];
}

let device: GPUDevice;
let constantEnv: StudioEnvironment;
let blackEnv: StudioEnvironment;
let lut: GPUTexture;
let gbuffer: GPUTexture[];
let emptyGbuffer: GPUTexture[];
let pass8: StudioShadePass;
let pass16: StudioShadePass;
let target8: GPUTexture;
let target16: GPUTexture;
const timings: string[] = [];

function constantImage(rgb: Rgb): HdrImage {
  const width = 16,
    height = 8;
  const data = new Float32Array(width * height * 3);
  for (let i = 0; i < width * height; i++) data.set(rgb, i * 3);
  return { width, height, data };
}

function gbufferTextures(pixels: Stored[], label: string): GPUTexture[] {
  return (['base', 'normal', 'albedo', 'surface'] as const).map((name) => {
    const format = GBUFFER_FORMATS[name];
    const texture = device.createTexture({
      label: `studio-shade.${label}.${name}`,
      size: [W, H],
      format,
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    if (format === 'rgba16float') {
      const halves = new Uint16Array(W * H * 4);
      pixels.forEach((p, i) =>
        p[name].forEach((x, k) => {
          halves[i * 4 + k] = toHalf(x);
        }),
      );
      device.queue.writeTexture({ texture }, halves, { bytesPerRow: W * 8 }, [W, H]);
    } else {
      const words = new Uint32Array(W * H);
      pixels.forEach((p, i) => {
        const [r, g, b] = p[name].map((x) => Math.round(x * 1023));
        words[i] = (r | (g << 10) | (b << 20) | (3 << 30)) >>> 0;
      });
      device.queue.writeTexture({ texture }, words, { bytesPerRow: W * 4 }, [W, H]);
    }
    return texture;
  });
}

function rampLut(): GPUTexture {
  const texture = device.createTexture({
    label: 'studio-shade.lut',
    size: [LUT_SIZE, LUT_SIZE],
    format: 'rg16float',
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
  });
  const halves = new Uint16Array(LUT_SIZE * LUT_SIZE * 2);
  for (let row = 0; row < LUT_SIZE; row++) {
    for (let col = 0; col < LUT_SIZE; col++) {
      halves[(row * LUT_SIZE + col) * 2] = toHalf((col + 0.5) / LUT_SIZE);
      halves[(row * LUT_SIZE + col) * 2 + 1] = toHalf((LUT_B_SCALE * (row + 0.5)) / LUT_SIZE);
    }
  }
  device.queue.writeTexture({ texture }, halves, { bytesPerRow: LUT_SIZE * 4 }, [LUT_SIZE, LUT_SIZE]);
  return texture;
}

function frameOf(look: Look): StudioShadeFrame {
  return {
    view: matrices.view,
    cameraPosition: camera.eye as V3,
    focal: matrices.focal,
    width: W,
    height: H,
    environmentRotation: environmentRotation({ up: 'z', yaw: 0.7 }),
    background: look.background as V3 | null,
    exposureEv: look.exposureEv,
    intensity: look.intensity,
    toneMap: look.toneMap,
  };
}

/** Renders one view and returns rgba per pixel in [0, 1] (8-bit target, or the rgba16float one with `float`). */
async function render(
  env: StudioEnvironment,
  look: Look,
  view: DebugView,
  options: { float?: boolean; gbuffer?: GPUTexture[] } = {},
): Promise<number[][]> {
  const pass = options.float ? pass16 : pass8;
  const target = options.float ? target16 : target8;
  const g = options.gbuffer ?? gbuffer;
  await withErrorScopes(device, `studio shade ${view}`, () => {
    const encoder = device.createCommandEncoder({ label: 'studio-shade.test' });
    pass.encode(
      encoder,
      target.createView(),
      { gbuffer: g.map((t) => t.createView()), environment: env, brdfLut: lut },
      frameOf(look),
      view,
    );
    device.queue.submit([encoder.finish()]);
  });
  if (options.float) {
    const v = await readHalfTextureLevel(device, target, 4, 0);
    return Array.from({ length: W * H }, (_, i) => Array.from(v.subarray(i * 4, i * 4 + 4)));
  }
  const bytes = await readRgba8Texture(device, target);
  return Array.from({ length: W * H }, (_, i) => Array.from(bytes.subarray(i * 4, i * 4 + 4), (b) => b / 255));
}

function compare(got: number[][], want: (i: number) => number[], tol: number, what: string): number {
  let worst = 0;
  for (let i = 0; i < W * H; i++) {
    const w = want(i);
    for (let k = 0; k < 4; k++) {
      const err = Math.abs(got[i][k] - w[k]);
      if (!(err <= tol))
        throw new Error(
          `${what}: pixel ${i} channel ${k}: got ${got[i][k].toFixed(5)}, want ${w[k].toFixed(5)} (|Δ| ${(err * 255).toFixed(2)}/255)`,
        );
      worst = Math.max(worst, err);
    }
  }
  return worst;
}

beforeAll(async () => {
  const t0 = performance.now();
  ({ device } = await createSafariLikeDevice('studio-shade'));
  constantEnv = await withErrorScopes(device, 'constant env', () =>
    buildStudioEnvironment(device, constantImage(LIGHT), { baseSize: 16, samples: 16 }),
  );
  blackEnv = await withErrorScopes(device, 'black env', () =>
    buildStudioEnvironment(device, constantImage([0, 0, 0]), { baseSize: 16, samples: 16 }),
  );
  lut = rampLut();
  gbuffer = gbufferTextures(STORED, 'main');
  const empty: Stored = { base: [0, 0, 0, 0], normal: [0, 0, 0, 0], albedo: [0, 0, 0, 1], surface: [0, 0, 0, 1] };
  emptyGbuffer = gbufferTextures(Array(W * H).fill(empty), 'empty');
  pass8 = new StudioShadePass(device, 'rgba8unorm');
  pass16 = new StudioShadePass(device, 'rgba16float');
  const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC;
  target8 = device.createTexture({ label: 'studio-shade.target8', size: [W, H], format: 'rgba8unorm', usage });
  target16 = device.createTexture({ label: 'studio-shade.target16', size: [W, H], format: 'rgba16float', usage });
  await device.queue.onSubmittedWorkDone();
  timings.push(`setup (device, 2 environments 16², LUT) ${(performance.now() - t0).toFixed(0)} ms`);
}, 60_000);

afterAll(() => {
  if (timings.length) console.log(`studio-shade: ${timings.join('; ')}`);
  pass8?.destroy();
  pass16?.destroy();
  constantEnv?.destroy();
  blackEnv?.destroy();
  device?.destroy();
});

describe('the test fixtures', () => {
  it('the constant environment holds the constant at every level (so light_lin = LIGHT), the black one zero', async () => {
    expect(constantEnv.scale).toBe(1);
    for (const l of constantEnv.levels) {
      const v = await readHalfTextureLevel(device, constantEnv.levelTextures[l.level], 4, 0);
      for (let i = 0; i < v.length; i += 4) for (let k = 0; k < 3; k++) expect(v[i + k]).toBe(LIGHT[k]);
    }
    const black = await readHalfTextureLevel(device, blackEnv.levelTextures[blackEnv.levels.length - 1], 4, 0);
    for (let i = 0; i < black.length; i += 4) expect([black[i], black[i + 1], black[i + 2]]).toEqual([0, 0, 0]);
    // The pixels cover the cases they are meant to: NdotV above 1 (clamped), in (0, 1), below 0; α 0, ½, 1.
    const novs = PIXELS.map((_, i) => geometry(i).nov);
    expect(Math.max(...novs)).toBeGreaterThan(0.99);
    expect(Math.min(...novs)).toBeLessThan(0);
  });
});

const LOOKS: Record<string, Look> = {
  'neutral, EV 0, intensity 1, white background': {
    exposureEv: 0,
    intensity: 1,
    toneMap: 'neutral',
    background: [1, 1, 1],
  },
  'ACES, EV +1.5, intensity 0.6, blue background': {
    exposureEv: 1.5,
    intensity: 0.6,
    toneMap: 'aces',
    background: [0.2, 0.4, 0.8],
  },
  'neutral, EV −1, intensity 2, transparent': { exposureEv: -1, intensity: 2, toneMap: 'neutral', background: null },
  'ACES, EV 0, intensity 1, transparent': { exposureEv: 0, intensity: 1, toneMap: 'aces', background: null },
  'neutral, EV +2, intensity 0.3, black background': {
    exposureEv: 2,
    intensity: 0.3,
    toneMap: 'neutral',
    background: [0, 0, 0],
  },
  'AgX, EV +1, intensity 1, grey background': {
    exposureEv: 1,
    intensity: 1,
    toneMap: 'agx',
    background: [0.5, 0.5, 0.5],
  },
  'Reinhard, EV +0.5, intensity 1, transparent': {
    exposureEv: 0.5,
    intensity: 1,
    toneMap: 'reinhard',
    background: null,
  },
  'linear (clamp), EV +1, intensity 1, white background': {
    exposureEv: 1,
    intensity: 1,
    toneMap: 'linear',
    background: [1, 1, 1],
  },
  'commerce (PBR Neutral by its model-viewer alias), EV +1, transparent': {
    exposureEv: 1,
    intensity: 1,
    toneMap: 'commerce',
    background: null,
  },
};

describe('StudioShadePass, constant environment: the closed form per pixel', () => {
  for (const [name, look] of Object.entries(LOOKS)) {
    it(name, async () => {
      const t0 = performance.now();
      const got = await render(constantEnv, look, 'shaded');
      const worst = compare(got, (i) => expectedShaded(i, look, LIGHT), TOL, name);
      timings.push(`${name}: ${(performance.now() - t0).toFixed(0)} ms, worst ${(worst * 255).toFixed(2)}/255`);
    });
  }

  it('matches the closed form to 1e-3 before 8-bit quantisation (rgba16float target)', async () => {
    for (const look of [
      LOOKS['neutral, EV 0, intensity 1, white background'],
      LOOKS['ACES, EV 0, intensity 1, transparent'],
    ]) {
      const got = await render(constantEnv, look, 'shaded', { float: true });
      compare(got, (i) => expectedShaded(i, look, LIGHT), 1e-3, `float ${look.toneMap}`);
    }
  });

  it('exposure and intensity act where they should: +1 EV equals doubling the light on a black background only for α = 1, refl = 1', async () => {
    // At the mirror pixel (α = 1, refl = 1) c = I·L·(albedo·A + B): 2^EV·c depends on 2^EV·I only.
    const a = await render(
      constantEnv,
      { exposureEv: 1, intensity: 0.5, toneMap: 'neutral', background: [0, 0, 0] },
      'shaded',
    );
    const b = await render(
      constantEnv,
      { exposureEv: 0, intensity: 1, toneMap: 'neutral', background: [0, 0, 0] },
      'shaded',
    );
    expect(a[1]).toEqual(b[1]);
    // The other pixels carry (1 − refl)·base, which the intensity does not scale.
    expect(a[0]).not.toEqual(b[0]);
  });
});

describe('StudioShadePass, black environment', () => {
  const looks: Look[] = [
    { exposureEv: 0.5, intensity: 1, toneMap: 'neutral', background: [0.5, 0.5, 0.5] },
    { exposureEv: 0, intensity: 3, toneMap: 'aces', background: null },
  ];
  for (const look of looks) {
    it(`gives α·tonemap((1 − refl)·base_lin/α) + bg·(1 − α) (${look.toneMap}, ${look.background ? 'grey background' : 'transparent'})`, async () => {
      const got = await render(blackEnv, look, 'shaded');
      compare(
        got,
        (i) => {
          const s = STORED[i],
            alpha = s.base[3],
            refl = s.surface[0];
          const base = linearPremultiplied(s.base, alpha).map((x) => (1 - refl) * x);
          const inv = 1 / Math.max(alpha, 1e-6);
          const object = displayFromLinear(base.map((x) => x * inv) as V3, look.exposureEv, look.toneMap).map(
            (x) => x * alpha,
          );
          if (look.background) return [...object.map((x, k) => x + look.background![k] * (1 - alpha)), 1];
          return [...object, alpha];
        },
        TOL,
        'black environment',
      );
    });
  }
});

describe('StudioShadePass debug views', () => {
  for (const look of [
    LOOKS['ACES, EV +1.5, intensity 0.6, blue background'],
    LOOKS['neutral, EV −1, intensity 2, transparent'],
  ]) {
    it(`every view (${look.toneMap}, ${look.background ? 'solid' : 'transparent'})`, async () => {
      const t0 = performance.now();
      for (const view of DEBUG_VIEWS) {
        const got = await render(constantEnv, look, view);
        compare(got, (i) => expectedView(i, view, look, LIGHT), TOL, view);
      }
      timings.push(`9 views (${look.toneMap}) ${(performance.now() - t0).toFixed(0)} ms`);
    });
  }
});

describe('StudioShadePass on α = 0', () => {
  it('writes finite values for every view and tone map, solid and transparent (rgba16float target)', async () => {
    const t0 = performance.now();
    for (const gb of [emptyGbuffer, gbuffer]) {
      for (const view of DEBUG_VIEWS) {
        const toneMaps: readonly ToneMap[] = view === 'shaded' || view === 'env' ? TONE_MAP_CURVES : ['neutral'];
        for (const toneMap of toneMaps) {
          for (const background of [[1, 1, 1], null] as (Rgb | null)[]) {
            const look: Look = { exposureEv: 0, intensity: 1, toneMap, background };
            const got = await render(constantEnv, look, view, { float: true, gbuffer: gb });
            for (const px of got)
              for (const x of px)
                expect(Number.isFinite(x), `${view} ${toneMap} ${background ? 'solid' : 'transparent'}`).toBe(true);
            if (gb === emptyGbuffer && view === 'shaded') {
              // Nothing covered: exactly the background (or nothing).
              const want = background ? [...background, 1] : [0, 0, 0, 0];
              for (const px of got) px.forEach((x, k) => expect(x).toBeCloseTo(want[k], 3));
            }
          }
        }
      }
    }
    timings.push(`α = 0 sweep ${(performance.now() - t0).toFixed(0)} ms`);
  });
});

describe('StudioShadePass: material override and the sky', () => {
  const OVERRIDE: Override = { reflectance: 0.7, roughness: 0.25 };
  const encodeWith = async (
    env: StudioEnvironment,
    frame: StudioShadeFrame,
    view: DebugView,
    sky?: GPUTexture,
  ): Promise<number[][]> => {
    await withErrorScopes(device, `studio ${view}`, () => {
      const encoder = device.createCommandEncoder();
      pass8.encode(
        encoder,
        target8.createView(),
        {
          gbuffer: gbuffer.map((t) => t.createView()),
          environment: env,
          brdfLut: lut,
          ...(sky ? { sky: sky.createView() } : {}),
        },
        frame,
        view,
      );
      device.queue.submit([encoder.finish()]);
    });
    const bytes = await readRgba8Texture(device, target8);
    return Array.from({ length: W * H }, (_, i) => Array.from(bytes.subarray(i * 4, i * 4 + 4), (b) => b / 255));
  };

  it('"use trained material" off shades every pixel with reflectance·α and roughness·α (views follow)', async () => {
    const look = LOOKS['neutral, EV 0, intensity 1, white background'];
    const frame = { ...frameOf(look), materialOverride: OVERRIDE };
    const got = await encodeWith(constantEnv, frame, 'shaded');
    compare(
      got,
      (i) => {
        const c = shadedLinear(i, LIGHT, look.intensity, OVERRIDE);
        const alpha = STORED[i].base[3];
        const inv = 1 / Math.max(alpha, 1e-6);
        return [
          ...displayFromLinear(c.map((x) => x * inv) as V3, look.exposureEv, look.toneMap).map(
            (x) => x * alpha + (1 - alpha),
          ),
          1,
        ];
      },
      TOL,
      'override shaded',
    );
    const rough = await encodeWith(constantEnv, frame, 'roughness');
    const refl = await encodeWith(constantEnv, frame, 'reflectance');
    for (let i = 0; i < W * H; i++) {
      const a = STORED[i].base[3];
      expect(rough[i][0]).toBeCloseTo(OVERRIDE.roughness * a, 2);
      expect(refl[i][0]).toBeCloseTo(OVERRIDE.reflectance * a, 2);
    }
    // The trained material differs at these pixels: the override is not a no-op.
    const trained = await encodeWith(constantEnv, frameOf(look), 'shaded');
    expect(trained.some((px, i) => Math.abs(px[0] - got[i][0]) > 4 / 255)).toBe(true);
    await expect(
      encodeWith(constantEnv, { ...frame, materialOverride: { reflectance: 1.5, roughness: 0 } }, 'shaded'),
    ).rejects.toThrow(RangeError);
  });

  it('the sky background is the environment in linear HDR × intensity, exposed and tone-mapped with the object, its scale undone', async () => {
    // 40000 exceeds f16's comfortable range: the maps are stored × 2^-1 and the shader must undo it for sky and light.
    const bright: V3 = [40000, 24000, 12000];
    const env = buildStudioEnvironment(device, constantImage(bright), { baseSize: 16, samples: 16 });
    const sky = createEquirectTexture(device, constantImage(bright), env.scale);
    try {
      expect(env.scale).toBeLessThan(1);
      const look: Look = { exposureEv: -16, intensity: 0.8, toneMap: 'aces', background: null };
      const got = await encodeWith(env, { ...frameOf(look), background: 'environment' }, 'shaded', sky);
      compare(
        got,
        (i) => {
          const c = shadedLinear(i, bright, look.intensity);
          const alpha = STORED[i].base[3];
          return [
            ...displayFromLinear(
              [0, 1, 2].map((k) => c[k] + look.intensity * bright[k] * (1 - alpha)) as V3,
              look.exposureEv,
              look.toneMap,
            ),
            1,
          ];
        },
        TOL,
        'sky',
      );
      expect(() =>
        pass8.encode(
          device.createCommandEncoder(),
          target8.createView(),
          { gbuffer: gbuffer.map((t) => t.createView()), environment: env, brdfLut: lut },
          { ...frameOf(look), background: 'environment' },
          'shaded',
        ),
      ).toThrow(/sky/);
    } finally {
      env.destroy();
      sky.destroy();
    }
  });
});

describe('StudioShadePass input checks', () => {
  it('rejects a wrong G-buffer count, an unknown tone map and a non-finite exposure', () => {
    const encoder = device.createCommandEncoder();
    const inputs = { gbuffer: gbuffer.map((t) => t.createView()), environment: constantEnv, brdfLut: lut };
    const look = frameOf(LOOKS['neutral, EV 0, intensity 1, white background']);
    const target = target8.createView();
    expect(() => pass8.encode(encoder, target, { ...inputs, gbuffer: inputs.gbuffer.slice(0, 3) }, look)).toThrow(
      /4 G-buffer views/,
    );
    expect(() => pass8.encode(encoder, target, inputs, { ...look, toneMap: 'filmic' as ToneMap })).toThrow(
      /unknown tone map/,
    );
    expect(() => pass8.encode(encoder, target, inputs, { ...look, exposureEv: NaN })).toThrow(/finite/);
    encoder.finish();
  });
});
