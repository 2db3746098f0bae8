// Stress list of the renderer: stiff and extreme scenes must give no NaN/Inf anywhere a value can be seen.
//
// RGBA8 cannot hold a NaN, so each case is rendered three ways (tests/render/stress/stress-harness.ts): the four
// G-buffer targets read back and counted (the precise layout; the last block re-runs the stiffest cases on the
// compact one); the shading pass's colour before its final clamp, for the shaded image and the debug views 'normal',
// 'env', 'alpha' and 'depth', into rgba32float and counted; and renderStill for the same views, which must match
// the clamped float output to ±1 LSB. Alpha must stay in [0, 1].
// 64×64 images, 1–200 surfels per scene.
//
// Time: building a reference environment at the reference's 128² faces costs 4–6 s on SwiftShader, and renderStill
// builds one per call (5 views × 14 cases). So buildEnvironmentMaps is memoised for this file (vi.mock below): one
// build per HdrImage, at 64² faces (the same shaders and the same 4-level chain, 64 → 8), shared by renderStill and
// the harness, and renderStill's destroyEnvironmentMaps leaves those alone. And every new pipeline object costs
// 0.2–0.7 s of SwiftShader JIT while renderStill makes fresh ones per call, so the device everything renders on
// memoises identical shader modules and render pipelines (pipelineCachingDevice). Everything else renderStill does
// is real.
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { packQuaternion, quaternionNormal, unpackQuaternion } from '../../src/loader/splat-packing.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import type { Background, DebugView, ReferenceShadePass } from '../../src/render/shade-pass.ts';
import { GBUFFER_BASE_RANGE, type GBufferLayout } from '../../src/render/gbuffer-pass.ts';
import { buildEnvironmentMaps, type EnvironmentMapOptions, type EnvironmentMaps } from '../../src/ibl/environment.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { makeSurfelScene, quatFromNormal, type TestSurfel } from './cpu-reference/test-scene.ts';
import {
  coveredPixels,
  createUnclampedShadePass,
  gbufferAlpha,
  pipelineCachingDevice,
  problems,
  stressRender,
  type StressResult,
} from './stress/stress-harness.ts';
import {
  SUN_TEXEL,
  blackEnvironment,
  fibonacciSphere,
  loadRawSurfels,
  skyEnvironment,
  sunEnvironment,
  type RawSurfel,
} from './stress/stress-scenes.ts';
import { guessUpAxis } from '../../src/loader/up-axis.ts';
import { environmentRotation } from '../../src/ibl/environment-rotation.ts';

vi.mock('../../src/ibl/environment.ts', async (importOriginal) => {
  const actual = await importOriginal<typeof import('../../src/ibl/environment.ts')>();
  const memo = new WeakMap<GPUDevice, Map<HdrImage, EnvironmentMaps>>();
  const memoised = new WeakSet<EnvironmentMaps>();
  return {
    ...actual,
    buildEnvironmentMaps: (
      device: GPUDevice,
      image: HdrImage,
      mode: 'reference' | 'studio',
      options: EnvironmentMapOptions = {},
    ): EnvironmentMaps => {
      if (mode !== 'reference') return actual.buildEnvironmentMaps(device, image, mode, options);
      let perDevice = memo.get(device);
      if (!perDevice) memo.set(device, (perDevice = new Map()));
      let maps = perDevice.get(image);
      if (!maps) {
        // sky kept always, so one build serves every background.
        maps = actual.buildEnvironmentMaps(device, image, mode, {
          ...options,
          sky: true,
          keepCube: true,
          reference: { baseSize: 64 },
        });
        perDevice.set(image, maps);
        memoised.add(maps);
      }
      return maps;
    },
    destroyEnvironmentMaps: (maps: EnvironmentMaps): void => {
      if (!memoised.has(maps)) actual.destroyEnvironmentMaps(maps);
    },
  };
});

const SIZE = 64;
type EnvName = 'sky' | 'sun' | 'black';
/** The Dawn device behind a pipeline cache (stress-harness.ts: pipelineCachingDevice); everything renders on it. */
let device: GPUDevice;
let dawnDevice: GPUDevice | undefined;
let shade: ReferenceShadePass;
let shadeCompact: ReferenceShadePass;
const environments = new Map<EnvName, { image: HdrImage; maps: EnvironmentMaps }>();

beforeAll(async () => {
  ({ device: dawnDevice } = await createSafariLikeDevice('render stress'));
  device = pipelineCachingDevice(dawnDevice);
  shade = createUnclampedShadePass(dawnDevice);
  shadeCompact = createUnclampedShadePass(dawnDevice, 'compact');
  for (const [name, image] of [
    ['sky', skyEnvironment()],
    ['sun', sunEnvironment()],
    ['black', blackEnvironment()],
  ] as const) {
    // The memoised build (see vi.mock above): the very maps renderStill will get for this image.
    environments.set(name, { image, maps: buildEnvironmentMaps(device, image, 'reference') });
  }
  await device.queue.onSubmittedWorkDone();
}, 60_000);
afterAll(() => {
  shade?.destroy();
  shadeCompact?.destroy();
  dawnDevice?.destroy(); // frees the memoised environments too
});

function camera(
  eye: readonly number[],
  target: readonly number[],
  up: readonly number[] = [0, 1, 0],
  fovyDeg = 40,
): PinholeCamera {
  return {
    eye: eye as [number, number, number],
    target: target as [number, number, number],
    up: up as [number, number, number],
    fovyDeg,
    width: SIZE,
    height: SIZE,
  };
}

/** Renders a case, logs a one-line summary and returns the result with its problems (empty when sane). */
async function stress(
  name: string,
  cloud: SplatCloud,
  cam: PinholeCamera,
  env: EnvName = 'sky',
  background?: Background,
  views?: readonly DebugView[],
  layout: GBufferLayout = 'precise',
): Promise<{ r: StressResult; issues: string[] }> {
  const t0 = performance.now();
  const r = await stressRender({
    device,
    cloud,
    camera: cam,
    environment: environments.get(env)!,
    shade: layout === 'compact' ? shadeCompact : shade,
    background,
    views,
    layout,
  });
  const issues = problems(r);
  let maxAlpha = 0;
  for (let i = 0; i < r.gbuffer.base.length; i += 4) maxAlpha = Math.max(maxAlpha, gbufferAlpha(r, i));
  console.log(
    `${name} (${layout}): ${cloud.count} surfels, ${r.visible} visible, ${coveredPixels(r)}/${SIZE * SIZE} px covered, alpha ≤ ${maxAlpha}, ` +
      `${issues.length} problems, ${(performance.now() - t0).toFixed(0)} ms${issues.length ? `\n  ${issues.join('\n  ')}` : ''}`,
  );
  return { r, issues };
}

/** Fails with every problem spelt out (the list, one per line). */
function expectSane(issues: readonly string[]): void {
  expect(issues.join('\n'), 'problems (non-finite values, alpha outside [0, 1], renderStill ≠ float output)').toBe('');
}

/** Mean view depth over covered pixels: the G-buffer stores depth/depthFar, so surface.z / α · depthFar. */
function meanDepth(r: StressResult): number {
  let sum = 0,
    n = 0;
  for (let i = 0; i < r.gbuffer.surface.length; i += 4) {
    const alpha = r.gbuffer.base[i + 3];
    if (alpha > 0.1) {
      sum += (r.gbuffer.surface[i + 2] / alpha) * r.depthFar;
      n++;
    }
  }
  return n ? sum / n : NaN;
}

/** The unit normal the GPU decodes for a rotation (after the 10-bit smallest-three packing). */
function decodedNormal(q: readonly [number, number, number, number]): [number, number, number] {
  const l = Math.hypot(...q);
  const d = unpackQuaternion(packQuaternion(q[0] / l, q[1] / l, q[2] / l, q[3] / l));
  const n = quaternionNormal(...d);
  const nl = Math.hypot(...n);
  return [n[0] / nl, n[1] / nl, n[2] / nl];
}

const dot = (a: readonly number[], b: readonly number[]) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const sub = (a: readonly number[], b: readonly number[]) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const scale = (a: readonly number[], k: number) => [a[0] * k, a[1] * k, a[2] * k];
const unit = (a: readonly number[]) => scale(a, 1 / Math.hypot(a[0], a[1], a[2]));

/** Two activated scenes of the same kind and SH degree as one. */
function mergeClouds(a: SplatCloud, b: SplatCloud): SplatCloud {
  const cat = (x: Float32Array, y: Float32Array) => {
    const out = new Float32Array(x.length + y.length);
    out.set(x);
    out.set(y, x.length);
    return out;
  };
  const ma = a.material!,
    mb = b.material!;
  return {
    ...a,
    count: a.count + b.count,
    positions: cat(a.positions, b.positions),
    scales: cat(a.scales, b.scales),
    rotations: cat(a.rotations, b.rotations),
    opacities: cat(a.opacities, b.opacities),
    colors: cat(a.colors, b.colors),
    shRest: null,
    material: {
      reflectance: cat(ma.reflectance, mb.reflectance),
      roughness: cat(ma.roughness, mb.roughness),
      albedo: cat(ma.albedo, mb.albedo),
    },
  };
}

const MATERIAL = {
  reflectance: 0.5,
  roughness: 0.3,
  albedo: [0.8, 0.6, 0.4] as const,
  color: [0.6, 0.5, 0.4] as const,
};

/** A deterministic LCG in [0, 1). */
function random(seed: number): () => number {
  let s = seed >>> 0;
  return () => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32;
}

/** A sphere of `n` surfels of radius `radius` around `centre`, normals radial, σ `sigma`. */
function sphereSurfels(n: number, radius: number, sigma: number, centre: readonly number[] = [0, 0, 0]): TestSurfel[] {
  return fibonacciSphere(n).map((d) => ({
    position: [centre[0] + radius * d[0], centre[1] + radius * d[1], centre[2] + radius * d[2]],
    scale: [sigma, sigma],
    normal: d,
    opacity: 0.9,
    ...MATERIAL,
  }));
}

/** A mirror-like sphere of 200 surfels through a PLY, every surfel's roughness logit given by `roughLogit(i)`. */
function materialSphere(roughLogit: (i: number) => number): SplatCloud {
  const raw: RawSurfel[] = fibonacciSphere(200).map((d, i) => ({
    position: d,
    logScale: [Math.log(0.16), Math.log(0.16)],
    rotation: quatFromNormal(d) as [number, number, number, number],
    opacityLogit: 50,
    dc: [0.5, 0.2, -0.3],
    reflLogit: 50,
    roughLogit: roughLogit(i),
    albedoLogit: [50, 50, 50],
  }));
  return loadRawSurfels(raw);
}

/** 100 surfels of opacity logit ±50 in a grid, a stack of 12 opaque ones, and two with the file's ±Inf logits. */
function opacityLogitSurfels(): RawSurfel[] {
  const raw: RawSurfel[] = [];
  for (let i = 0; i < 100; i++) {
    raw.push({
      position: [(i % 10) / 4.5 - 1, Math.floor(i / 10) / 4.5 - 1, (i % 7) * 0.05],
      logScale: [Math.log(0.2), Math.log(0.15)],
      rotation: [1, 0, 0, 0],
      opacityLogit: i % 2 ? 50 : -50,
      reflLogit: 0,
      roughLogit: -1,
    });
  }
  // A stack of fully opaque surfels in front of each other, and the file's ±Inf logits.
  for (let k = 0; k < 12; k++)
    raw.push({
      position: [0.1, 0.1, 0.5 + k * 0.05],
      logScale: [Math.log(0.3), Math.log(0.3)],
      rotation: [1, 0, 0, 0],
      opacityLogit: 50,
      reflLogit: 50,
      roughLogit: 50,
    });
  raw.push({ position: [-0.5, 0.5, 0.6], logScale: [-1, -1], rotation: [1, 0, 0, 0], opacityLogit: Infinity });
  raw.push({ position: [0.5, -0.5, 0.6], logScale: [-1, -1], rotation: [1, 0, 0, 0], opacityLogit: -Infinity });
  return raw;
}

describe('render stress: stiff and extreme scenes give no NaN/Inf and alpha in [0, 1] (64×64)', () => {
  it('σ = 1e-6 surfels (isotropic dots and 1e-6 × 0.3 needles)', async () => {
    const rnd = random(1);
    const surfels: TestSurfel[] = [];
    for (let i = 0; i < 100; i++)
      surfels.push({
        position: [(i % 10) / 4.5 - 1, Math.floor(i / 10) / 4.5 - 1, 0],
        scale: [1e-6, 1e-6],
        opacity: 0.95,
        ...MATERIAL,
      });
    for (let i = 0; i < 20; i++) {
      surfels.push({
        position: [rnd() * 2 - 1, rnd() * 2 - 1, rnd() - 0.5],
        scale: [1e-6, 0.3],
        normal: [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5],
        opacity: 0.95,
        ...MATERIAL,
      });
    }
    const { r, issues } = await stress(
      'σ = 1e-6',
      makeSurfelScene(surfels, { kind: 'ref-gaussian' }),
      camera([0, 0, 4], [0, 0, 0]),
    );
    expectSane(issues);
    // σ = 1e-6 is an f16 subnormal in the record; each dot still leaves its low-pass blob (~4×4 px, 5 px apart).
    expect(coveredPixels(r)).toBeGreaterThan(1000);
  }, 30_000);

  it('σ = 1e3 surfels (a plane filling the view, one passing 0.1 from the eye, a 1e3 × 1e-6 needle)', async () => {
    const tilted = unit([0, 1, 0.2]) as [number, number, number];
    const surfels: TestSurfel[] = [
      // Facing the eye from 8.5 away: covers the whole view.
      { position: [0, 0, -6], scale: [1e3, 1e3], opacity: 0.6, ...MATERIAL },
      { position: [0.3, 0, -1], scale: [1e3, 1e3], normal: [0.2, 0.1, 1], opacity: 0.9, ...MATERIAL },
      // Its plane passes 0.1 from the eye: the projected 3σ "ellipse" is a hyperbola (compute_aabb's degenerate case).
      { position: [0, 0, 2], scale: [1e3, 1e3], normal: tilted, opacity: 0.9, ...MATERIAL },
      { position: [0, 0.5, 0], scale: [1e3, 1e-6], normal: [0, 0, 1], opacity: 0.9, ...MATERIAL },
    ];
    const { r, issues } = await stress(
      'σ = 1e3',
      makeSurfelScene(surfels, { kind: 'ref-gaussian' }),
      camera([0, 0, 2.5], [0, 0, 0]),
    );
    expectSane(issues);
    expect(coveredPixels(r)).toBe(SIZE * SIZE);
  }, 30_000);

  it('a cluster centred 1e5 from the origin, the camera 3 units from it', async () => {
    const c = [1e5, -1e5, 1e5];
    const rnd = random(2);
    const surfels: TestSurfel[] = Array.from({ length: 60 }, () => ({
      position: [c[0] + rnd() * 2 - 1, c[1] + rnd() * 2 - 1, c[2] + rnd() * 0.5],
      scale: [0.15, 0.1],
      normal: [rnd() - 0.5, rnd() - 0.5, 1],
      opacity: 0.9,
      ...MATERIAL,
    }));
    const { r, issues } = await stress(
      '1e5 from the origin',
      makeSurfelScene(surfels, { kind: 'ref-gaussian' }),
      camera([c[0], c[1], c[2] + 3], c),
    );
    expectSane(issues);
    expect(coveredPixels(r)).toBeGreaterThan(500);
    expect(meanDepth(r)).toBeGreaterThan(2);
    expect(meanDepth(r)).toBeLessThan(4);
  }, 30_000);

  // Found by this test: a raw view depth blended into the rgba16float `surface` target overflowed past 65504
  // (depth 1e5 · α 0.88: NaN on SwiftShader, +Inf elsewhere) and the depth view divided it by α. The G-buffer now
  // stores depth/depthFar.
  it('a cluster 1e5 from the origin seen from the origin: view depth 1.7e5, beyond the f16 G-buffer range', async () => {
    const c = [1e5, -1e5, 1e5];
    const surfels: TestSurfel[] = Array.from({ length: 9 }, (_, i) => ({
      position: [c[0] + ((i % 3) - 1) * 4e3, c[1] + (Math.floor(i / 3) - 1) * 4e3, c[2]],
      scale: [3e3, 3e3],
      normal: [-1, 1, -1],
      opacity: 0.9,
      ...MATERIAL,
    }));
    const { r, issues } = await stress(
      '1.7e5 away',
      makeSurfelScene(surfels, { kind: 'ref-gaussian' }),
      camera([0, 0, 0], c),
    );
    expectSane(issues);
    expect(coveredPixels(r)).toBeGreaterThan(100);
  }, 30_000);

  it('opacity logits ±50 (and ±Inf) through a PLY: opacities 0 and 1, mixed and stacked', async () => {
    const raw = opacityLogitSurfels();
    const cloud = loadRawSurfels(raw);
    expect(cloud.count).toBe(raw.length);
    expect(cloud.saturatedLogits).toBe(2);
    // sigmoid(−50) = 1.9e−22 (0 after the 16-bit packing), sigmoid(−∞) = 0, sigmoid(50) = sigmoid(∞) = 1.
    for (const o of cloud.opacities) expect(o === 1 || o < 2e-22, `opacity ${o}`).toBe(true);
    const { r, issues } = await stress('opacity logits ±50', cloud, camera([0.2, 0.3, 4], [0, 0, 0]));
    expectSane(issues);
    expect(r.gbufferStats.base.max[3]).toBeGreaterThan(0.99);
  }, 30_000);

  it('quaternions of length 1e30, 1e3, 1e-7 and 1e-14 through a PLY (and zero-length ones, dropped)', async () => {
    const rnd = random(3);
    const lengths = [1, 1e30, 1e3, 1e-7, 1e-14];
    const raw: RawSurfel[] = [];
    for (let i = 0; i < 40; i++) {
      const q = [rnd() * 2 - 1, rnd() * 2 - 1, rnd() * 2 - 1, rnd() * 2 - 1];
      const l = Math.hypot(...q);
      const k = lengths[i % lengths.length];
      raw.push({
        position: [(i % 8) / 3.5 - 1, Math.floor(i / 8) / 2 - 1, 0],
        logScale: [Math.log(0.25), Math.log(0.12)],
        rotation: q.map((v) => (v / l) * k) as [number, number, number, number],
        opacityLogit: 3,
        reflLogit: 0,
        roughLogit: -1,
        albedoLogit: [1, 0, -1],
      });
    }
    raw.push({ position: [0, 0, 0.3], logScale: [-2, -2], rotation: [0, 0, 0, 0], opacityLogit: 3 });
    raw.push({ position: [0, 0, 0.3], logScale: [-2, -2], rotation: [1e-16, 0, 1e-16, 0], opacityLogit: 3 });
    const cloud = loadRawSurfels(raw);
    expect(cloud.dropped.zeroQuaternion).toBe(2);
    expect(cloud.count).toBe(40);
    for (let i = 0; i < cloud.count; i++) {
      const q = cloud.rotations.subarray(4 * i, 4 * i + 4);
      expect(Math.hypot(...q)).toBeCloseTo(1, 6);
      const want = raw[i].rotation,
        wl = Math.hypot(...want);
      for (let k = 0; k < 4; k++) expect(q[k]).toBeCloseTo(want[k] / wl, 6);
    }
    const { issues } = await stress('unnormalised quaternions', cloud, camera([0.3, -0.2, 4], [0, 0, 0]));
    expectSane(issues);
  }, 30_000);

  it('the camera at the centroid of a sphere of 200 surfels (r = 1)', async () => {
    const cloud = makeSurfelScene(sphereSurfels(200, 1, 0.12), { kind: 'ref-gaussian' });
    const { r, issues } = await stress('inside r = 1', cloud, camera([0, 0, 0], [0, 0, -1], [0, 1, 0], 60));
    expectSane(issues);
    expect(coveredPixels(r)).toBeGreaterThan(SIZE * SIZE * 0.9);
  }, 30_000);

  it('the camera at the centroid of a small sphere (r = 0.3): surfels straddling the near and camera planes', async () => {
    const cloud = makeSurfelScene(sphereSurfels(200, 0.3, 0.1), { kind: 'ref-gaussian' });
    const { issues } = await stress('inside r = 0.3', cloud, camera([0, 0, 0], [0.3, -0.2, -1], [0, 1, 0], 90));
    expectSane(issues);
  }, 30_000);

  /**
   * Surfels spread over the view of an eye at (0, 0, 6) looking at the origin, each seen `deg` from edge-on: the
   * ray from the eye to its centre makes that angle with its plane, measured on the normal the GPU decodes (the
   * 10-bit quaternion packing moves normals by up to ~1e-3 rad, more than the smallest angles here).
   */
  function grazingScene(degrees: readonly number[]): { cloud: SplatCloud; eye: [number, number, number] } {
    const eye: [number, number, number] = [0, 0, 6];
    const surfels: TestSurfel[] = [];
    degrees.forEach((deg, k) => {
      for (const [side, guess] of [
        [1, [1, 0.15, 0]],
        [-1, [0.2, 1, 0.1]],
      ] as const) {
        // Aim at a spot of the view; the plane contains (almost) that ray.
        const spot = [((k % 4) - 1.5) * 0.6, (Math.floor(k / 4) - 0.5) * 0.8 + side * 0.2, 0];
        const g = unit(spot.map((v, i) => v - eye[i]));
        const m = unit(sub(guess, scale(g, dot(guess, g))));
        const q = quatFromNormal(m as [number, number, number]);
        const n = decodedNormal(q);
        const t = unit(sub(g, scale(n, dot(g, n))));
        const e = (side * deg * Math.PI) / 180;
        const d = [0, 1, 2].map((i) => t[i] * Math.cos(e) + n[i] * Math.sin(e));
        const length = Math.hypot(...spot.map((v, i) => v - eye[i]));
        surfels.push({
          position: [0, 1, 2].map((i) => eye[i] + length * d[i]) as [number, number, number],
          scale: [0.35, 0.25],
          rotation: q,
          opacity: 0.9,
          ...MATERIAL,
        });
      }
    });
    return { cloud: makeSurfelScene(surfels, { kind: 'ref-gaussian' }), eye };
  }

  it('grazing views: surfels ±1°, ±0.1°, ±0.01° and ±0.001° from edge-on', async () => {
    const { cloud, eye } = grazingScene([1, 0.1, 0.01, 0.001, 1, 0.1, 0.01, 0.001]);
    const { issues } = await stress('grazing', cloud, camera(eye, [0, 0, 0]));
    expectSane(issues);
  }, 30_000);

  it('grazing views: exactly edge-on (the eye in the plane of each decoded surfel)', async () => {
    const { cloud, eye } = grazingScene([0, 0, 0, 0, 0, 0, 0, 0]);
    // And axis-aligned planes containing the eye: surfels on the z axis with normals x, ±y.
    const axisAligned = makeSurfelScene(
      [
        { position: [0, 0, 0], scale: [0.8, 0.5], normal: [1, 0, 0], opacity: 0.9, ...MATERIAL },
        { position: [0, 0, -1], scale: [0.8, 0.5], normal: [0, 1, 0], opacity: 0.9, ...MATERIAL },
        { position: [0, 0, -2], scale: [0.8, 0.5], normal: [0, -1, 0], opacity: 0.9, ...MATERIAL },
      ],
      { kind: 'ref-gaussian' },
    );
    const merged = mergeClouds(cloud, axisAligned);
    const { issues } = await stress('edge-on', merged, camera(eye, [0, 0, 0]));
    expectSane(issues);
  }, 30_000);

  for (const rough of [0, 1] as const) {
    it(`roughness ${rough} everywhere (logit ${rough ? '+' : '−'}50, reflectance 1, albedo 1)`, async () => {
      const cloud = materialSphere(() => (rough ? 50 : -50));
      // sigmoid(±50): exactly 1, or 1.9e−22 (exactly 0 after the 16-bit packing).
      for (const v of cloud.material!.roughness) expect(Math.abs(v - rough)).toBeLessThan(2e-22);
      expect(new Set(cloud.material!.reflectance)).toEqual(new Set([1]));
      const { r, issues } = await stress(`roughness ${rough}`, cloud, camera([0.5, 0.8, 3.5], [0, 0, 0]));
      expectSane(issues);
      expect(coveredPixels(r)).toBeGreaterThan(1000);
    }, 30_000);
  }

  it('an environment with a single-texel 1e6 sun (roughness 0 and 1 mixed)', async () => {
    const env = environments.get('sun')!;
    if (env.maps.mode !== 'reference' || !env.maps.environment.texture)
      throw new Error('reference maps with their cube expected');
    const cube = env.maps.environment.texture;
    let bad = 0;
    for (const l of env.maps.environment.levels) {
      const texels = await readHalfTextureLevel(device, cube, 4, l.level);
      for (const v of texels) if (!Number.isFinite(v)) bad++;
    }
    expect(bad, 'non-finite logits in the environment cube').toBe(0);
    const cloud = materialSphere((i) => (i % 2 ? 50 : -50));
    const { r, issues } = await stress('1e6 sun', cloud, camera([0.5, 0.8, 3.5], [0, 0, 0]), 'sun');
    expectSane(issues);
    // The sky as the background, the camera looking straight at the sun past the sphere's edge.
    const m = environmentRotation({ up: guessUpAxis(cloud).axis, yaw: 0 });
    const u = (SUN_TEXEL[0] + 0.5) / 64,
      v = (SUN_TEXEL[1] + 0.5) / 32; // equirect.wgsl: θ = πv, φ = π(2u − 1)
    const dEnv = [
      Math.sin(Math.PI * v) * Math.sin(Math.PI * (2 * u - 1)),
      Math.cos(Math.PI * v),
      -Math.sin(Math.PI * v) * Math.cos(Math.PI * (2 * u - 1)),
    ];
    const sun = [0, 1, 2].map((c) => dot(dEnv, [m[3 * c], m[3 * c + 1], m[3 * c + 2]])); // Mᵀ·d: world direction
    const side = unit([sun[1], -sun[0], 0]);
    const eye = [0, 1, 2].map((i) => -3.5 * sun[i] + 1.2 * side[i]);
    const sky = await stress(
      '1e6 sun, sky background',
      cloud,
      camera(
        eye,
        eye.map((e, i) => e + sun[i]),
      ),
      'sun',
      'environment',
      ['shaded'],
    );
    expectSane(sky.issues);
    const centre = 4 * (32 * SIZE + 32);
    expect(
      sky.r.unclamped.get('shaded')![centre],
      'the sun, as the background: clamp(sRGB(65504)) = 0.999',
    ).toBeGreaterThan(0.99);
    // The light is a sigmoid of logits: strictly inside (0, 1) however bright the sun.
    const env_ = r.unclamped.get('env')!;
    let lo = Infinity,
      hi = -Infinity;
    for (let i = 0; i < env_.length; i++)
      if (i % 4 !== 3) {
        lo = Math.min(lo, env_[i]);
        hi = Math.max(hi, env_[i]);
      }
    expect(lo).toBeGreaterThan(0);
    expect(hi).toBeLessThan(1);
  }, 30_000);

  it('an all-black environment (roughness 0 and 1 mixed)', async () => {
    const cloud = materialSphere((i) => (i % 2 ? 50 : -50));
    const { issues } = await stress('black environment', cloud, camera([0.5, 0.8, 3.5], [0, 0, 0]), 'black');
    expectSane(issues);
  }, 30_000);
});

// The compact G-buffer (all four targets 10-bit unorm, gbuffer-layout-compact.wgsl) on the stiffest of the cases
// above: its channels cannot hold a NaN or overflow, so what is checked is the sums against α, the decoded shading
// staying finite, renderStill with { gbuffer: 'compact' } matching it, and the base colour's documented clamp.
describe('render stress with the compact G-buffer (64×64)', () => {
  it('opacity logits ±50 and ±Inf, stacked', async () => {
    const { r, issues } = await stress(
      'opacity logits ±50',
      loadRawSurfels(opacityLogitSurfels()),
      camera([0.2, 0.3, 4], [0, 0, 0]),
      'sky',
      undefined,
      undefined,
      'compact',
    );
    expectSane(issues);
    let maxAlpha = 0;
    for (let i = 0; i < r.gbuffer.base.length; i += 4) maxAlpha = Math.max(maxAlpha, gbufferAlpha(r, i));
    expect(maxAlpha).toBeGreaterThan(0.99);
  }, 30_000);

  it('the camera at the centroid of a sphere of 200 surfels (r = 1)', async () => {
    const { r, issues } = await stress(
      'inside r = 1',
      makeSurfelScene(sphereSurfels(200, 1, 0.12), { kind: 'ref-gaussian' }),
      camera([0, 0, 0], [0, 0, -1], [0, 1, 0], 60),
      'sky',
      undefined,
      undefined,
      'compact',
    );
    expectSane(issues);
    expect(coveredPixels(r)).toBeGreaterThan(SIZE * SIZE * 0.9);
  }, 30_000);

  it('a mirror sphere (roughness 0, reflectance 1) under the single-texel 1e6 sun', async () => {
    const { issues } = await stress(
      '1e6 sun',
      materialSphere(() => -50),
      camera([0.5, 0.8, 3.5], [0, 0, 0]),
      'sun',
      undefined,
      undefined,
      'compact',
    );
    expectSane(issues);
  }, 30_000);

  it(`base colours past GBUFFER_BASE_RANGE (${GBUFFER_BASE_RANGE}) clamp to it, stacked or not; a base below it is stored as it is`, async () => {
    // f_dc = 17.7: base = 0.5 + C0·17.7 = 5.5; twelve opaque layers of it, and one layer of base 1.5 beside them.
    const raw: RawSurfel[] = [];
    for (let k = 0; k < 12; k++)
      raw.push({
        position: [-0.4, 0, 0.5 + k * 0.05],
        logScale: [Math.log(0.3), Math.log(0.3)],
        rotation: [1, 0, 0, 0],
        opacityLogit: 50,
        dc: [17.7, 17.7, 17.7],
        reflLogit: -50,
        roughLogit: 0,
      });
    raw.push({
      position: [0.6, 0, 0.5],
      logScale: [Math.log(0.2), Math.log(0.2)],
      rotation: [1, 0, 0, 0],
      opacityLogit: 50,
      dc: [3.55, 3.55, 3.55],
      reflLogit: -50,
      roughLogit: 0,
    });
    const cam = camera([0, 0, 4], [0, 0, 0]);
    const views: DebugView[] = ['shaded', 'base', 'normal', 'alpha'];
    const { r, issues } = await stress(
      'base past the range',
      loadRawSurfels(raw),
      cam,
      'sky',
      undefined,
      views,
      'compact',
    );
    expectSane(issues);
    const base = r.unclamped.get('base')!;
    const at = (x: number, y: number) => base[4 * (y * SIZE + x)];
    let hi = 0;
    for (let i = 0; i < base.length; i += 4) hi = Math.max(hi, base[i]);
    // Saturated at the range (within a 10-bit step), never past it; the bright stack's centre reads the range.
    expect(hi).toBeLessThanOrEqual(GBUFFER_BASE_RANGE + 1e-6);
    expect(hi).toBeGreaterThan(GBUFFER_BASE_RANGE - (2 * GBUFFER_BASE_RANGE) / 1023);
    // The dimmer splat (base 1.5 · α 0.99) is below the range: stored, not clamped.
    const dim = at(Math.floor(32 + (0.6 / 3.5) * (32 / Math.tan(Math.PI / 9))), 32); // x = 0.6 at 3.5 in front of the eye
    expect(dim).toBeGreaterThan(1.3);
    expect(dim).toBeLessThan(1.55);
  }, 30_000);
});
