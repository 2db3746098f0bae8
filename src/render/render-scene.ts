import type { SplatCloud } from '../loader/splat-cloud.ts';
import { guessUpAxis } from '../loader/up-axis.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { HdrImage } from '../ibl/rgbe/rgbe-image.ts';
import {
  buildEnvironmentMaps,
  destroyEnvironmentMaps,
  type EnvironmentMaps,
  type ShadingMode,
} from '../ibl/environment.ts';
import { createEquirectTexture } from '../ibl/equirect-texture.ts';
import type { ToneMap } from './tonemap.ts';
import { RelightError } from '../errors.ts';
import { readRgba8Texture } from '../gpu/read-rgba8-texture.ts';
import { uploadSortedScene } from './scene-upload.ts';
import { RelitRenderer } from './relit-renderer.ts';
import type { GBufferLayout } from './gbuffer-pass.ts';
import { ColorRenderer } from './color-renderer.ts';
import type { SplatRenderer } from './splat-renderer.ts';
import type { MaterialOverride } from './shade-uniform.ts';
import type { PinholeCamera } from './camera.ts';
import type { Background, DebugView } from './shade-pass.ts';

/** The view, shading and output settings of one still (renderStill). */
export interface StillRenderOptions {
  readonly camera: PinholeCamera;
  /** Shading mode of a scene with material (ignored for scenes without). */
  readonly mode: ShadingMode;
  /** Uniform reflectance and roughness in place of the trained material. */
  readonly materialOverride?: MaterialOverride | null;
  /** Studio mode: exposure (EV), environment intensity, tone map. */
  readonly exposureEv?: number;
  readonly intensity?: number;
  readonly toneMap?: ToneMap;
  /** Studio mode: face size of the environment cube (default 256; smaller builds faster, for previews and tests). */
  readonly studioBaseSize?: number;
  readonly view?: DebugView;
  /** 'auto' uses the loader's guess. */
  readonly up?: UpAxis | 'auto';
  /** Environment yaw about the up axis, degrees. */
  readonly envRotationDeg?: number;
  /** Solid colour in [0, 1], 'environment' (the sky), or null for transparent; default white. */
  readonly background?: Background;
  /** The relit G-buffer's layout (default 'precise'; 'compact' has no depth view). */
  readonly gbuffer?: GBufferLayout;
  /** An equirect drawn behind the object in place of `background`, the lighting staying `environment`; or null. */
  readonly skybox?: HdrImage | null;
}

export interface StillRender {
  readonly width: number;
  readonly height: number;
  /** RGBA, row 0 at the top. */
  readonly rgba: Uint8Array;
  readonly upAxis: UpAxis;
  readonly visibleSplats: number;
}

/**
 * One still frame of a scene under an environment, start to finish on a given device (what `relight render` and
 * the render tests run): pack → precise depth sort → upload → environment maps for the mode → renderer (G-buffer → shade) → RGBA8.
 * Reference mode writes its sRGB-domain values as they are; studio mode tone-maps and encodes sRGB. A scene without
 * material (3DGS, 2DGS) shows its captured colour: no maps are built, and the environment (optional) serves only
 * as the sky background. DOM-free: the same code runs under Dawn in Node and in a browser.
 *
 * `environment` may be null for a scene without material on a background other than the environment.
 */
export async function renderStill(
  device: GPUDevice,
  cloud: SplatCloud,
  environment: HdrImage | null,
  options: StillRenderOptions,
): Promise<StillRender> {
  const { camera } = options;
  const relit = cloud.kind === 'ref-gaussian';
  const upAxis = !options.up || options.up === 'auto' ? guessUpAxis(cloud).axis : options.up;
  const skybox = options.skybox ?? null;
  const background: Background = skybox
    ? 'environment'
    : options.background === undefined
      ? [1, 1, 1]
      : options.background;
  const sky = background === 'environment';
  if (!environment && (relit || (sky && !skybox))) {
    throw new RelightError(
      'render-unsupported',
      relit
        ? 'a scene with material needs an environment to be lit by'
        : 'the environment background needs an environment',
    );
  }
  // First the environment: anything refused there is refused before the scene is uploaded.
  let maps: EnvironmentMaps | null = null;
  let skyTexture: GPUTexture | null = null;
  if (relit) {
    maps = buildEnvironmentMaps(device, environment!, options.mode, {
      sky: sky && !skybox,
      ...(options.studioBaseSize ? { studio: { baseSize: options.studioBaseSize } } : {}),
    });
    // The skybox in the maps' scale, so the studio shading's one 1/scale undoes both.
    if (skybox) skyTexture = createEquirectTexture(device, skybox, maps.mode === 'studio' ? maps.environment.scale : 1);
  } else if (sky) {
    skyTexture = createEquirectTexture(device, skybox ?? environment!);
  }
  const { splats, visible } = uploadSortedScene(device, cloud, camera);
  const output = device.createTexture({
    label: 'renderStill.output',
    size: [camera.width, camera.height],
    format: 'rgba8unorm',
    usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
  });
  let renderer: SplatRenderer | null = null;
  try {
    renderer = maps
      ? new RelitRenderer(device, splats, maps, 'rgba8unorm', { gbuffer: options.gbuffer, sky: skyTexture })
      : new ColorRenderer(device, splats, 'rgba8unorm', { sky: skyTexture });
    renderer.render({
      camera,
      orientation: { up: upAxis, yaw: ((options.envRotationDeg ?? 0) * Math.PI) / 180 },
      settings: {
        view: options.view ?? 'shaded',
        background,
        depthFar: depthRange(cloud, camera),
        ...(options.exposureEv !== undefined ? { exposureEv: options.exposureEv } : {}),
        ...(options.intensity !== undefined ? { intensity: options.intensity } : {}),
        ...(options.toneMap !== undefined ? { toneMap: options.toneMap } : {}),
        materialOverride: options.materialOverride ?? null,
      },
      orderVersion: 1,
      output,
    });
    const rgba = await readRgba8Texture(device, output);
    return { width: camera.width, height: camera.height, rgba, upAxis, visibleSplats: visible };
  } finally {
    renderer?.destroy();
    output.destroy();
    splats.destroy();
    if (maps) destroyEnvironmentMaps(maps);
    skyTexture?.destroy();
  }
}

/** Far end of the depth view: the eye's distance to the scene's box centre plus the box's largest extent. */
function depthRange(cloud: SplatCloud, camera: PinholeCamera): number {
  const lo = [Infinity, Infinity, Infinity],
    hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < cloud.count; i++) {
    for (let a = 0; a < 3; a++) {
      const v = cloud.positions[i * 3 + a];
      if (v < lo[a]) lo[a] = v;
      if (v > hi[a]) hi[a] = v;
    }
  }
  const extent = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const distance = Math.hypot(...[0, 1, 2].map((a) => camera.eye[a] - (lo[a] + hi[a]) / 2));
  return Math.max(1e-3, distance + extent);
}
