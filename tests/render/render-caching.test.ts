// What a frame creates on the device: a frame whose camera alone changed makes no texture, bind group or buffer;
// a resize makes the G-buffer targets and the bind group that reads them again, a new environment or sky only the
// bind group that binds it. And what decides that a frame changed (LastFrame) compares by value.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { SCENES, encodePly } from '../../scripts/generate-scenes.ts';
import { parsePly } from '../../src/loader/ply-parser.ts';
import { uploadSortedScene } from '../../src/render/scene-upload.ts';
import { RelitRenderer } from '../../src/render/relit-renderer.ts';
import { ColorRenderer } from '../../src/render/color-renderer.ts';
import { FrameChange, LastFrame } from '../../src/render/frame-changes.ts';
import { buildEnvironmentMaps, destroyEnvironmentMaps, type EnvironmentMaps } from '../../src/ibl/environment.ts';
import { createEquirectTexture } from '../../src/ibl/equirect-texture.ts';
import type { HdrImage } from '../../src/ibl/rgbe/rgbe-image.ts';
import type { PinholeCamera } from '../../src/render/camera.ts';
import type { RenderInputs, RenderSettings, SplatRenderer } from '../../src/render/splat-renderer.ts';

// ---- LastFrame: value comparison, no device ---------------------------------------------------------------------

const fakeOutput = (): GPUTexture => ({ width: 8, height: 6 }) as GPUTexture;
const cam: PinholeCamera = { eye: [0, 0, 3], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 45, width: 8, height: 6 };
const look: RenderInputs = {
  camera: cam,
  orientation: { up: 'y', yaw: 0 },
  settings: { view: 'shaded', background: [1, 1, 1], depthFar: 10 },
  orderVersion: 1,
  output: fakeOutput(),
};

describe('LastFrame', () => {
  it('reports every change before the first frame, none for equal values in new objects, and each input in its own bit', () => {
    const last = new LastFrame();
    expect(last.changes(look)).toBe(
      FrameChange.camera | FrameChange.geometry | FrameChange.orientation | FrameChange.shading,
    );
    last.remember(look);
    const copy: RenderInputs = {
      ...look,
      camera: { ...cam, eye: [0, 0, 3] },
      settings: { ...look.settings, background: [1, 1, 1], materialOverride: null },
      orientation: { up: 'y', yaw: 0 },
    };
    expect(last.changes(copy)).toBe(0);
    const cases: [string, Partial<RenderInputs>, number][] = [
      ['eye', { camera: { ...cam, eye: [0, 0, 3.1] } }, FrameChange.camera],
      ['fovy', { camera: { ...cam, fovyDeg: 46 } }, FrameChange.camera],
      ['size', { camera: { ...cam, width: 9 } }, FrameChange.camera],
      ['order', { orderVersion: 2 }, FrameChange.geometry],
      ['depth scale', { settings: { ...look.settings, depthFar: 11 } }, FrameChange.geometry],
      ['yaw', { orientation: { up: 'y', yaw: 0.5 } }, FrameChange.orientation],
      ['up axis', { orientation: { up: '-y', yaw: 0 } }, FrameChange.orientation],
      ['view', { settings: { ...look.settings, view: 'normal' } }, FrameChange.shading],
      ['background colour', { settings: { ...look.settings, background: [1, 1, 0.5] } }, FrameChange.shading],
      ['background kind', { settings: { ...look.settings, background: 'environment' } }, FrameChange.shading],
      ['transparent', { settings: { ...look.settings, background: null } }, FrameChange.shading],
      ['exposure', { settings: { ...look.settings, exposureEv: 0 } }, FrameChange.shading],
      [
        'material override',
        { settings: { ...look.settings, materialOverride: { reflectance: 0.5, roughness: 0.5 } } },
        FrameChange.shading,
      ],
      ['output', { output: fakeOutput() }, FrameChange.shading],
    ];
    for (const [what, change, bit] of cases) expect(last.changes({ ...look, ...change }), what).toBe(bit);
    const overridden: RenderInputs = {
      ...look,
      settings: { ...look.settings, materialOverride: { reflectance: 0.5, roughness: 0.5 } },
    };
    last.remember(overridden);
    expect(
      last.changes({
        ...overridden,
        settings: { ...overridden.settings, materialOverride: { reflectance: 0.5, roughness: 0.5 } },
      }),
    ).toBe(0);
    expect(
      last.changes({
        ...overridden,
        settings: { ...overridden.settings, materialOverride: { reflectance: 0.5, roughness: 0.25 } },
      }),
    ).toBe(FrameChange.shading);
  });
});

// ---- a Dawn device whose resource creation is counted -------------------------------------------------------------

interface Created {
  textures: string[];
  bindGroups: string[];
  buffers: string[];
}

let device: GPUDevice;
const created: Created = { textures: [], bindGroups: [], buffers: [] };
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('render caching'));
  const createTexture = device.createTexture.bind(device);
  const createBindGroup = device.createBindGroup.bind(device);
  const createBuffer = device.createBuffer.bind(device);
  device.createTexture = (d) => (created.textures.push(d.label ?? ''), createTexture(d));
  device.createBindGroup = (d) => (created.bindGroups.push(d.label ?? ''), createBindGroup(d));
  device.createBuffer = (d) => (created.buffers.push(d.label ?? ''), createBuffer(d));
});
afterAll(() => device?.destroy());

/** What `fn` creates on the device (labels). */
async function createdBy(fn: () => void): Promise<Created> {
  const start = {
    textures: created.textures.length,
    bindGroups: created.bindGroups.length,
    buffers: created.buffers.length,
  };
  await withErrorScopes(device, 'frame', fn);
  return {
    textures: created.textures.slice(start.textures),
    bindGroups: created.bindGroups.slice(start.bindGroups),
    buffers: created.buffers.slice(start.buffers),
  };
}

const NOTHING: Created = { textures: [], bindGroups: [], buffers: [] };

function sky(level: number): HdrImage {
  return { width: 64, height: 32, data: new Float32Array(64 * 32 * 3).fill(level) };
}

const W = 48,
  H = 36;
const camera: PinholeCamera = {
  eye: [0.8, 0.6, 4.2],
  target: [0, 0, 0],
  up: [0, 1, 0],
  fovyDeg: 40,
  width: W,
  height: H,
};
const settings: RenderSettings = { view: 'shaded', background: [1, 1, 1], depthFar: 10 };

function outputTexture(width: number, height: number): GPUTexture {
  return device.createTexture({
    label: 'test.output',
    size: [width, height],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT,
  });
}

/** Renders `frames` in turn; the first one warms up (pipelines, targets), then each later one's creations are returned. */
async function framesOf(renderer: SplatRenderer, frames: readonly (() => RenderInputs)[]): Promise<Created[]> {
  const out: Created[] = [];
  for (const frame of frames) out.push(await createdBy(() => expect(renderer.render(frame())).toBe(true)));
  return out;
}

describe('a relit renderer creates only what changed', () => {
  const chrome = () => parsePly(encodePly(SCENES.find((s) => s.name === 'chrome-sphere')!.build())).cloud;

  for (const mode of ['reference', 'studio'] as const) {
    it(`${mode}: camera and shading changes create nothing; a resize makes the targets and one bind group; a new environment one bind group`, async () => {
      const { splats } = uploadSortedScene(device, chrome(), camera);
      const build = (level: number): EnvironmentMaps =>
        buildEnvironmentMaps(device, sky(level), mode, { sky: true, studio: { baseSize: 16 } });
      const maps = build(0.5),
        other = build(0.8);
      await device.queue.onSubmittedWorkDone();
      const renderer = new RelitRenderer(device, splats, maps, 'rgba8unorm');
      let output = outputTexture(W, H);
      const inputs = (change: Partial<RenderInputs> = {}): RenderInputs => ({
        camera,
        orientation: { up: 'y', yaw: 0 },
        settings,
        orderVersion: 1,
        output,
        ...change,
      });
      try {
        const [first, moved, movedBack, darker, turned, reordered] = await framesOf(renderer, [
          () => inputs(),
          () => inputs({ camera: { ...camera, eye: [0.9, 0.6, 4.2] } }),
          () => inputs(),
          () => inputs({ settings: { ...settings, background: [0, 0, 0] } }),
          () => inputs({ orientation: { up: 'y', yaw: 1 } }),
          () => inputs({ orderVersion: 2 }),
        ]);
        expect(first.textures).toEqual([
          'RelitRenderer.gbuffer.base',
          'RelitRenderer.gbuffer.normal',
          'RelitRenderer.gbuffer.albedo',
          'RelitRenderer.gbuffer.surface',
        ]);
        expect(first.bindGroups).toHaveLength(1);
        for (const [what, c] of Object.entries({ moved, movedBack, darker, turned, reordered }))
          expect(c, what).toEqual(NOTHING);
        expect(renderer.plan.passes).toEqual(['gbuffer', 'shade']);

        // Another debug view is another pipeline: its bind group is made once, then both are kept.
        const views = await framesOf(renderer, [
          () => inputs({ settings: { ...settings, view: 'normal' } }),
          () => inputs(),
          () => inputs({ settings: { ...settings, view: 'normal' } }),
        ]);
        expect(views.map((c) => c.bindGroups.length)).toEqual([1, 0, 0]);
        expect(views.flatMap((c) => [...c.textures, ...c.buffers])).toEqual([]);

        // Resized: new G-buffer targets, and the shading bind group that reads them.
        output.destroy();
        output = outputTexture(W + 8, H);
        const bigger = { ...camera, width: W + 8 };
        const [resized, resizedMoved] = await framesOf(renderer, [
          () => inputs({ camera: bigger }),
          () => inputs({ camera: { ...bigger, fovyDeg: 41 } }),
        ]);
        expect(resized.textures).toEqual(first.textures);
        expect(resized.bindGroups).toEqual(first.bindGroups);
        expect(resized.buffers).toEqual([]);
        expect(resizedMoved).toEqual(NOTHING);

        // A new environment: the shading pass alone re-runs, with one new bind group; the G-buffer is kept.
        renderer.setEnvironment(other);
        const [switched, switchedAgain] = await framesOf(renderer, [
          () => inputs({ camera: { ...bigger, fovyDeg: 41 } }),
          () => inputs({ camera: bigger }),
        ]);
        expect(renderer.plan.passes).toEqual(['gbuffer', 'shade']);
        expect(switched).toEqual({ ...NOTHING, bindGroups: first.bindGroups });
        expect(switchedAgain).toEqual(NOTHING);
        renderer.setEnvironment(maps);
        expect(renderer.render(inputs({ camera: bigger }))).toBe(true);
        expect(renderer.plan.passes).toEqual(['shade']);
      } finally {
        await device.queue.onSubmittedWorkDone();
        renderer.destroy();
        output.destroy();
        splats.destroy();
        destroyEnvironmentMaps(maps);
        destroyEnvironmentMaps(other);
      }
    }, 120_000);
  }
});

describe('a colour renderer creates only what changed', () => {
  it('camera changes create nothing; a new sky makes one bind group, a resize the colour target and one bind group', async () => {
    const spheres = parsePly(encodePly(SCENES.find((s) => s.name === 'spheres')!.build())).cloud;
    const { splats } = uploadSortedScene(device, { ...spheres, kind: '2dgs', material: null }, camera);
    const skies = [createEquirectTexture(device, sky(0.3)), createEquirectTexture(device, sky(0.6))];
    const renderer = new ColorRenderer(device, splats, 'rgba8unorm', { sky: skies[0] });
    let output = outputTexture(W, H);
    const onSky = { ...settings, background: 'environment' as const };
    const inputs = (change: Partial<RenderInputs> = {}): RenderInputs => ({
      camera,
      orientation: { up: 'y', yaw: 0 },
      settings: onSky,
      orderVersion: 1,
      output,
      ...change,
    });
    try {
      const [first, moved, turned] = await framesOf(renderer, [
        () => inputs(),
        () => inputs({ camera: { ...camera, eye: [0.9, 0.6, 4.2] } }),
        () => inputs({ orientation: { up: 'y', yaw: 1 } }),
      ]);
      expect(first.textures).toEqual(['ColorRenderer.gbuffer.base']);
      expect(first.bindGroups).toHaveLength(1);
      expect([moved, turned]).toEqual([NOTHING, NOTHING]);

      renderer.setSky(skies[1]);
      const [newSky, same] = await framesOf(renderer, [() => inputs(), () => inputs({ orderVersion: 2 })]);
      expect(newSky).toEqual({ ...NOTHING, bindGroups: first.bindGroups });
      expect(same).toEqual(NOTHING);

      output.destroy();
      output = outputTexture(W, H + 4);
      const [resized] = await framesOf(renderer, [() => inputs({ camera: { ...camera, height: H + 4 } })]);
      expect(resized).toEqual({ ...NOTHING, textures: first.textures, bindGroups: first.bindGroups });
    } finally {
      await device.queue.onSubmittedWorkDone();
      renderer.destroy();
      output.destroy();
      splats.destroy();
      skies.forEach((t) => t.destroy());
    }
  }, 120_000);
});
