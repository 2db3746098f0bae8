import type { HdrImage } from './rgbe-image.ts';
import { brdfLutFor } from './brdf-lut.ts';
import { buildReferenceEnvironmentFromImage, type ReferenceEnvironment, type ReferenceEnvironmentOptions } from './reference-env.ts';
import { buildStudioEnvironment, type StudioEnvironment, type StudioEnvironmentOptions } from './studio-env.ts';

/**
 * What the shading pass samples, for one shading mode: the environment of that mode's profile and the device's shared
 * BRDF LUT. Only the active mode's profile is built (switching mode builds the other and lets this one go), and no
 * diffuse-irradiance map exists in either: Ref-Gaussian's shading has no such term.
 */
export type ShadingMode = 'reference' | 'studio';

export type EnvironmentMaps =
  | { readonly mode: 'reference'; readonly environment: ReferenceEnvironment; readonly brdfLut: GPUTexture }
  | { readonly mode: 'studio'; readonly environment: StudioEnvironment; readonly brdfLut: GPUTexture };

export interface EnvironmentMapOptions {
  readonly reference?: ReferenceEnvironmentOptions;
  readonly studio?: StudioEnvironmentOptions;
}

/** Records the build of `mode`'s profile from a decoded equirect (usable at once; the queue orders it). */
export function buildEnvironmentMaps(device: GPUDevice, image: HdrImage, mode: ShadingMode, options: EnvironmentMapOptions = {}): EnvironmentMaps {
  const brdfLut = brdfLutFor(device);
  return mode === 'reference'
    ? { mode, environment: buildReferenceEnvironmentFromImage(device, image, options.reference), brdfLut }
    : { mode, environment: buildStudioEnvironment(device, image, options.studio), brdfLut };
}

/** Frees the environment; the LUT stays (it belongs to the device and is shared). */
export function destroyEnvironmentMaps(maps: EnvironmentMaps): void {
  maps.environment.destroy();
}
