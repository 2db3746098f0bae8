// What a studio schedule's lookup costs the shading pass: StudioShadePass (shaders/render/shade-studio.wgsl) timed on a
// full-frame G-buffer (every pixel covered, normals of a sphere seen from the front, so the reflections sweep the
// whole environment as on a product) with the material override at a few roughness values: near the mirror the
// equirect mirror and the mirror-tail mix read other texels than the cube's level 0 (bench/README.md, lookup).
import { timeStages, type TimedStage } from '../src/gpu/stage-timer.ts';
import { StudioShadePass } from '../src/render/studio-shade-pass.ts';
import { GBUFFER_FORMATS } from '../src/render/gbuffer-pass.ts';
import { cameraMatrices } from '../src/render/camera.ts';
import { environmentRotation } from '../src/ibl/environment-rotation.ts';
import { brdfLutFor } from '../src/ibl/brdf-lut.ts';
import type { StudioEnvironment } from '../src/ibl/studio-env.ts';
import { toHalf } from '../src/util/half.ts';

export interface ShadeTiming {
  readonly roughness: number;
  /** Median GPU ms of the pass (timestamp queries where the adapter has them). */
  readonly ms: number;
}

/** rgba16float / rgb10a2unorm texels of a covered frame: base 0.5 grey, the sphere's normals, albedo 0.5. */
function gbufferTextures(device: GPUDevice, width: number, height: number): GPUTexture[] {
  const usage = GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST;
  const make = (name: 'base' | 'normal' | 'albedo' | 'surface') =>
    device.createTexture({ label: `lookupShade.${name}`, size: [width, height], format: GBUFFER_FORMATS[name], usage });
  const [base, normal, albedo, surface] = (['base', 'normal', 'albedo', 'surface'] as const).map(make);
  const halves = (f: (x: number, y: number) => readonly number[]) => {
    const out = new Uint16Array(width * height * 4);
    for (let y = 0; y < height; y++) for (let x = 0; x < width; x++) out.set(f(x, y).map(toHalf), 4 * (y * width + x));
    return out;
  };
  const write = (t: GPUTexture, data: Uint16Array | Uint32Array, bytesPerTexel: number) =>
    device.queue.writeTexture({ texture: t }, data, { bytesPerRow: width * bytesPerTexel }, [width, height]);
  write(
    base,
    halves(() => [0.5, 0.5, 0.5, 1]),
    8,
  );
  write(
    normal,
    halves((x, y) => {
      // A sphere filling the frame's height (outside it, normals keep turning): n·camera ≥ 0.
      const u = (2 * x - width) / height,
        v = 1 - (2 * y) / height;
      const z = Math.sqrt(Math.max(0, 1 - u * u - v * v));
      const l = Math.hypot(u, v, z) || 1;
      return [u / l, v / l, z / l, 1];
    }),
    8,
  );
  const packed = (r: number, g: number, b: number) =>
    (Math.round(r * 1023) | (Math.round(g * 1023) << 10) | (Math.round(b * 1023) << 20) | (3 << 30)) >>> 0;
  write(albedo, new Uint32Array(width * height).fill(packed(0.5, 0.5, 0.5)), 4);
  write(surface, new Uint32Array(width * height).fill(packed(1, 0, 0.5)), 4);
  return [base, normal, albedo, surface];
}

/** The studio shading pass's GPU time over `env`'s lookup, per roughness of the material override. */
export async function timeStudioShade(
  device: GPUDevice,
  env: StudioEnvironment,
  roughness: readonly number[],
  width: number,
  height: number,
  repeats: number,
): Promise<ShadeTiming[]> {
  const gbuffer = gbufferTextures(device, width, height);
  const views = gbuffer.map((t) => t.createView());
  const target = device.createTexture({
    label: 'lookupShade.target',
    size: [width, height],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT,
  });
  // One pass per roughness: a pass writes its uniform through the queue at encode time (studio-shade-pass.ts), and
  // every stage goes into one submission.
  const passes = roughness.map(() => new StudioShadePass(device, 'rgba8unorm'));
  const m = cameraMatrices({ eye: [0, 0, 3], target: [0, 0, 0], up: [0, 1, 0], fovyDeg: 30, width, height }, 0.01, 100);
  try {
    // The build (and any earlier work) done first, then one unmeasured run: pipelines compiled, clocks up.
    await device.queue.onSubmittedWorkDone();
    const stages: TimedStage[] = roughness.map((r, i) => ({
      name: `shade r=${r}`,
      encode: (e, tw) =>
        passes[i].encode(
          e,
          target.createView(),
          { gbuffer: views, environment: env, brdfLut: brdfLutFor(device) },
          {
            view: m.view,
            cameraPosition: [0, 0, 3],
            focal: m.focal,
            width,
            height,
            environmentRotation: environmentRotation({ up: 'y', yaw: 0 }),
            materialOverride: { reflectance: 1, roughness: r },
            background: [1, 1, 1],
            exposureEv: 0,
            intensity: 1,
            toneMap: 'neutral',
          },
          'shaded',
          tw,
        ),
    }));
    await timeStages(device, stages, 1);
    const times = await timeStages(device, stages, repeats);
    return roughness.map((r, i) => ({ roughness: r, ms: times.ms[i] }));
  } finally {
    for (const p of passes) p.destroy();
    target.destroy();
    for (const t of gbuffer) t.destroy();
  }
}
