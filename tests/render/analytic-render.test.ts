// Analytic checks of the GPU reference mode, independent of the CPU renderer: the sky and the reflections use one
// environment matrix (a mirror sphere shows the sky along R), a black environment leaves (1 − refl)·base, and the
// renderer records nothing when no input changed.
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { RelitRenderer } from '../../src/render/relit-renderer.ts';
import type { RenderSettings } from '../../src/render/splat-renderer.ts';
import type { DebugView } from '../../src/render/shade-pass.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import { buildEnvironmentMaps, destroyEnvironmentMaps, type EnvironmentMaps } from '../../src/ibl/environment.ts';
import {
  environmentRotation,
  rotateDirection,
  type EnvironmentOrientation,
} from '../../src/ibl/environment-rotation.ts';
import { equirectPixelDirection } from '../../src/ibl/equirect.ts';
import { sampleEquirectBilinear } from '../../src/ibl/verification/prefilter-reference.ts';
import { srgbOetf } from '../../src/ibl/verification/cpu-reference.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import type { Vec3 } from '../../src/ibl/cube-faces.ts';
import { readRgba8Texture } from '../../src/gpu/read-rgba8-texture.ts';
import { renderReferenceCpu } from './cpu-reference/index.ts';
import { colmapCamera, pixelRayWorld } from './cpu-reference/camera-frame.ts';

const W = 96,
  H = 72;
let device: GPUDevice;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('analytic render'));
});
afterAll(() => device?.destroy());

/** A smooth sky: blue above, green below, a warm band towards +X; slow enough that a 0.08-rough lobe barely blurs it. */
function smoothSky(): HdrImage {
  const w = 128,
    h = 64;
  const data = new Float32Array(w * h * 3);
  for (let r = 0; r < h; r++)
    for (let c = 0; c < w; c++) {
      const d = equirectPixelDirection(r, c, w, h);
      const warm = Math.max(0, d[0]);
      data.set([0.15 + 0.5 * warm, 0.25 + 0.25 * Math.max(0, -d[1]), 0.2 + 0.6 * Math.max(0, d[1])], (r * w + c) * 3);
    }
  return { width: w, height: h, data };
}

const chrome = (): SplatCloud => parsePly(encodePly(SCENES.find((s) => s.name === 'chrome-sphere')!.build())).cloud;
const camera: PinholeCamera = {
  eye: [0.8, 0.6, 4.2],
  target: [0, 0, 0],
  up: [0, 1, 0],
  fovyDeg: 40,
  width: W,
  height: H,
};

interface Setup {
  renderer: RelitRenderer;
  splats: ReturnType<typeof uploadSortedScene>['splats'];
  maps: EnvironmentMaps;
  output: GPUTexture;
}

function setup(cloud: SplatCloud, image: HdrImage): Setup {
  const { splats } = uploadSortedScene(device, cloud, camera);
  const maps = buildEnvironmentMaps(device, image, 'reference', { sky: true });
  if (maps.mode !== 'reference') throw new Error('reference maps expected');
  const renderer = new RelitRenderer(device, splats, maps, 'rgba8unorm');
  const output = device.createTexture({
    size: [W, H],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  return { renderer, splats, maps, output };
}

function teardown(s: Setup): void {
  s.renderer.destroy();
  s.output.destroy();
  s.splats.destroy();
  destroyEnvironmentMaps(s.maps);
}

async function draw(
  s: Setup,
  orientation: EnvironmentOrientation,
  view: DebugView,
  background: RenderSettings['background'],
): Promise<Uint8Array> {
  const settings: RenderSettings = { view, background, depthFar: 10 };
  await withErrorScopes(device, `render ${view}`, () =>
    s.renderer.render({ camera, orientation, settings, orderVersion: 1, output: s.output }),
  );
  return readRgba8Texture(device, s.output);
}

/** What the sky shows along world direction d: clamp(sRGB(hdr(M·d)), 0.001, 0.999). */
function skyAlong(image: HdrImage, m: ReturnType<typeof environmentRotation>, d: Vec3): number[] {
  return sampleEquirectBilinear(image, rotateDirection(m, d)).map((x) => Math.min(0.999, Math.max(0.001, srgbOetf(x))));
}

describe('reference mode: analytic checks on the GPU', () => {
  it.each([
    [{ up: 'y', yaw: 0 }],
    [{ up: 'y', yaw: (40 * Math.PI) / 180 }],
    [{ up: 'z', yaw: (-70 * Math.PI) / 180 }],
  ] as const)(
    'shows the sky along the camera ray behind a chrome sphere and the same sky along R on it (%j)',
    async (orientation) => {
      const image = smoothSky();
      const s = setup(chrome(), image);
      try {
        const sky = await draw(s, orientation, 'shaded', 'environment');
        const envAtR = await draw(s, orientation, 'env', 'environment');
        const alpha = await draw(s, orientation, 'alpha', 'environment');
        // The CPU reference renderer gives each pixel's ray and R (it derives them itself from refgaussian.md).
        const cpu = renderReferenceCpu(chrome(), camera, {
          light: () => [0, 0, 0],
          lut: () => [0, 0],
          background: [0, 0, 0],
        });
        const m = environmentRotation(orientation);
        const frameOf = colmapCamera(camera);
        let skyErr = 0,
          reflErr = 0,
          skyN = 0,
          reflN = 0;
        for (let i = 0; i < W * H; i++) {
          const a = alpha[i * 4] / 255;
          if (a === 0) {
            // Background pixel: the sky along the camera ray through the pixel centre.
            const want = skyAlong(image, m, pixelRayWorld(frameOf, i % W, Math.floor(i / W), 0.5));
            for (let k = 0; k < 3; k++) skyErr = Math.max(skyErr, Math.abs(sky[i * 4 + k] / 255 - want[k]));
            skyN++;
          } else if (a > 0.98) {
            const want = skyAlong(image, m, [cpu.reflDir[i * 3], cpu.reflDir[i * 3 + 1], cpu.reflDir[i * 3 + 2]]);
            for (let k = 0; k < 3; k++) reflErr = Math.max(reflErr, Math.abs(envAtR[i * 4 + k] / 255 - want[k]));
            reflN++;
          }
        }
        console.log(
          `${JSON.stringify(orientation)}: sky max |Δ| ${skyErr.toFixed(4)} over ${skyN} px; reflection (light at R) vs sky along R max |Δ| ${reflErr.toFixed(4)} over ${reflN} px`,
        );
        expect(skyN).toBeGreaterThan(1000);
        expect(reflN).toBeGreaterThan(500);
        expect(skyErr).toBeLessThan(1.5 / 255); // 8-bit rounding + f16 storage of the equirect (measured 0.0021)
        // Level 0 of the reference environment is filtered at roughness 0.08 and stored at 128² (measured ≤ 0.005
        // on this smooth sky); a wrong matrix (yaw sign, Z-up swap, mirrored u) moves the warm band by up to 0.5.
        expect(reflErr).toBeLessThan(0.02);
      } finally {
        teardown(s);
      }
    },
    300_000,
  );

  it('gives (1 − refl)·base + bg·(1 − α) under a black environment, from its own debug views', async () => {
    const black: HdrImage = { width: 64, height: 32, data: new Float32Array(64 * 32 * 3) };
    const cloud = parsePly(encodePly(SCENES.find((s) => s.name === 'spheres')!.build())).cloud;
    const s = setup(cloud, black);
    try {
      const o = { up: 'y', yaw: 0 } as const;
      const shaded = await draw(s, o, 'shaded', [1, 1, 1]);
      const base = await draw(s, o, 'base', [1, 1, 1]);
      const refl = await draw(s, o, 'reflectance', [1, 1, 1]);
      const alpha = await draw(s, o, 'alpha', [1, 1, 1]);
      let worst = 0,
        covered = 0;
      for (let i = 0; i < W * H; i++) {
        const a = alpha[i * 4] / 255,
          r = refl[i * 4] / 255;
        if (a > 0.5) covered++;
        for (let k = 0; k < 3; k++) {
          // Black maps to sRGB 0.001 after the reference clamp: the specular term is at most 0.001·α·(A + B).
          const want = (1 - r) * (base[i * 4 + k] / 255) + (1 - a);
          worst = Math.max(worst, Math.abs(shaded[i * 4 + k] / 255 - Math.min(1, want)));
        }
      }
      console.log(
        `black environment: max |shaded − ((1 − refl)·base + bg(1 − α))| = ${worst.toFixed(4)} over ${W * H} px (${covered} covered)`,
      );
      expect(covered).toBeGreaterThan(200);
      expect(worst).toBeLessThan(4 / 255); // three 8-bit inputs rounded + the 0.001 floor of the encoding
    } finally {
      teardown(s);
    }
  }, 300_000);

  it('records nothing when camera, environment, settings, order and size are unchanged', async () => {
    const s = setup(chrome(), smoothSky());
    try {
      const inputs = {
        camera,
        orientation: { up: 'y', yaw: 0 } as const,
        settings: { view: 'shaded', background: [1, 1, 1], depthFar: 10 } as RenderSettings,
        orderVersion: 1,
        output: s.output,
      };
      expect(s.renderer.render(inputs)).toBe(true);
      expect(s.renderer.render(inputs)).toBe(false);
      expect(s.renderer.render({ ...inputs, orderVersion: 2 })).toBe(true);
      expect(s.renderer.render({ ...inputs, orderVersion: 2, camera: { ...camera, eye: [0.8, 0.6, 4.3] } })).toBe(true);
      expect(s.renderer.plan.order).toEqual(['gbuffer', 'shade']);
      // New objects with equal values are no change (callers rebuild their inputs every animation frame).
      expect(
        s.renderer.render({
          ...inputs,
          orderVersion: 2,
          camera: { ...camera, eye: [0.8, 0.6, 4.3] },
          settings: { ...inputs.settings },
          orientation: { up: 'y', yaw: 0 },
        }),
      ).toBe(false);
    } finally {
      teardown(s);
    }
  }, 60_000);

  it('re-runs only the shading pass when only the view, background, material override or environment rotation changed', async () => {
    const s = setup(chrome(), smoothSky());
    const fresh = setup(chrome(), smoothSky());
    try {
      const base = {
        camera,
        orientation: { up: 'y', yaw: 0 } as EnvironmentOrientation,
        settings: { view: 'shaded', background: [1, 1, 1], depthFar: 10 } as RenderSettings,
        orderVersion: 1,
        output: s.output,
      };
      expect(s.renderer.render(base)).toBe(true);
      expect(s.renderer.plan.passes).toEqual(['gbuffer', 'shade']);
      const changes: [string, Partial<typeof base>][] = [
        ['view', { settings: { ...base.settings, view: 'normal' } }],
        ['background', { settings: { ...base.settings, background: 'environment' } }],
        ['material override', { settings: { ...base.settings, materialOverride: { reflectance: 1, roughness: 0.1 } } }],
        ['environment rotation', { orientation: { up: 'y', yaw: 1.1 } }],
      ];
      for (const [what, change] of changes) {
        const inputs = { ...base, ...change };
        expect(s.renderer.render(inputs), what).toBe(true);
        expect(s.renderer.plan.passes, what).toEqual(['shade']);
        expect(s.renderer.plan.kept, what).toEqual(['gbuffer']);
        // The kept G-buffer gives the same image as a renderer that draws everything afresh.
        const kept = await readRgba8Texture(device, s.output);
        fresh.renderer.render({
          ...inputs,
          output: fresh.output,
          orderVersion: 100 + changes.findIndex((c) => c[0] === what),
        });
        expect(fresh.renderer.plan.passes).toContain('gbuffer');
        expect(kept, what).toEqual(await readRgba8Texture(device, fresh.output));
      }
      expect(s.renderer.render({ ...base, camera: { ...camera, fovyDeg: 41 } })).toBe(true);
      expect(s.renderer.plan.passes).toEqual(['gbuffer', 'shade']);
    } finally {
      teardown(s);
      teardown(fresh);
    }
  }, 120_000);
});
