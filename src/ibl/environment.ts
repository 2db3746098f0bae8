import type { HdrImage } from './rgbe/rgbe-image.ts';
import { brdfLutFor } from './brdf-lut.ts';
import {
  buildReferenceEnvironment,
  type ReferenceEnvironment,
  type ReferenceEnvironmentOptions,
} from './reference-env.ts';
import { createEquirectTexture } from './equirect-texture.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';
import { buildStudioEnvironment, type StudioEnvironment, type StudioEnvironmentOptions } from './studio-env.ts';

/** Which environment profile a relit scene is shaded with. */
export type ShadingMode = 'reference' | 'studio';

interface SharedMaps {
  readonly brdfLut: GPUTexture;
  /** The linear equirect (rgba16float, row 0 = +Y; studio: × the environment's scale), kept only when the background is the environment. */
  readonly sky: GPUTexture | null;
}

/**
 * An environment as the shading passes keep it: the atlas they sample, and the cube it was copied from only when
 * asked for (`keepCube`): the shading never reads the cube, so by default it is let go once the build is done
 * (4.2 MB per studio environment at 256², 1 MB per reference one at 128²).
 */
export type CubeOptional<E extends { readonly texture: GPUTexture }> = Omit<E, 'texture'> & {
  readonly texture: GPUTexture | null;
};

/**
 * What the shading pass samples, for one shading mode: the environment of that mode's profile and the device's shared
 * BRDF LUT. Only the active mode's profile is built (switching mode builds the other and lets this one go), and no
 * diffuse-irradiance map exists in either: Ref-Gaussian's shading has no such term.
 */
export type EnvironmentMaps =
  | ({ readonly mode: 'reference'; readonly environment: CubeOptional<ReferenceEnvironment> } & SharedMaps)
  | ({ readonly mode: 'studio'; readonly environment: LevelsOptional<StudioEnvironment> } & SharedMaps);

/** The studio environment's counterpart of CubeOptional: its level textures (each level has its own face size). */
export type LevelsOptional<E extends { readonly levelTextures: readonly GPUTexture[] }> = Omit<E, 'levelTextures'> & {
  readonly levelTextures: readonly GPUTexture[] | null;
};

export interface EnvironmentMapOptions {
  readonly reference?: ReferenceEnvironmentOptions;
  readonly studio?: StudioEnvironmentOptions;
  /** Keep the equirect for a sky background (default false: the texture is let go once the maps are built). */
  readonly sky?: boolean;
  /** Keep the environment's cube texture (studio: its level textures; default false): for reading its levels back (reports, tests). */
  readonly keepCube?: boolean;
}

/** The environment with its cube let go once the submitted build is done, unless kept. */
function dropCubeUnlessKept<E extends { readonly texture: GPUTexture }>(
  device: GPUDevice,
  environment: E,
  keepCube: boolean | undefined,
): CubeOptional<E> {
  if (keepCube) return environment;
  releaseAfterSubmittedWork(device, [environment.texture]);
  return { ...environment, texture: null };
}

/** The studio environment with its level textures let go once the submitted build is done, unless kept. */
function dropLevelsUnlessKept(
  device: GPUDevice,
  environment: StudioEnvironment,
  keepCube: boolean | undefined,
): LevelsOptional<StudioEnvironment> {
  if (keepCube) return environment;
  releaseAfterSubmittedWork(device, [...environment.levelTextures]);
  return { ...environment, levelTextures: null };
}

/** Records the build of `mode`'s profile from a decoded equirect (usable at once; the queue orders it). */
export function buildEnvironmentMaps(
  device: GPUDevice,
  image: HdrImage,
  mode: ShadingMode,
  options: EnvironmentMapOptions = {},
): EnvironmentMaps {
  const brdfLut = brdfLutFor(device);
  if (mode === 'reference') {
    const equirect = createEquirectTexture(device, image);
    const environment = dropCubeUnlessKept(
      device,
      buildReferenceEnvironment(device, equirect, options.reference),
      options.keepCube,
    );
    if (!options.sky) releaseAfterSubmittedWork(device, [equirect]);
    return { mode, environment, brdfLut, sky: options.sky ? equirect : null };
  }
  const environment = dropLevelsUnlessKept(
    device,
    buildStudioEnvironment(device, image, options.studio),
    options.keepCube,
  );
  // The sky shares the cube's scale, so one 1/scale in the shader undoes both.
  return {
    mode,
    environment,
    brdfLut,
    sky: options.sky ? createEquirectTexture(device, image, environment.scale) : null,
  };
}

/** Frees the environment and the sky; the LUT stays (it belongs to the device and is shared). */
export function destroyEnvironmentMaps(maps: EnvironmentMaps): void {
  maps.environment.destroy();
  maps.sky?.destroy();
}
