import { RelightError } from '../errors.ts';
import { decodeEnvironmentOffThread } from '../ibl/environment-decode-client.ts';
import type { HdrImage } from '../ibl/rgbe/rgbe-image.ts';
import {
  buildEnvironmentMaps,
  destroyEnvironmentMaps,
  type EnvironmentMaps,
  type ShadingMode,
} from '../ibl/environment.ts';
import { createEquirectTexture } from '../ibl/equirect-texture.ts';
import { STUDIO_ENV_FAST_OPTIONS } from '../ibl/studio-env.ts';
import { isRelightError } from '../errors.ts';
import { withGpuErrorScopes } from '../gpu/error-scopes.ts';
import { neutralEnvironmentImage } from './neutral-environment.ts';

/** The CC0 panoramas shipped in public/hdri/ (names usable as `environment-image`). */
export const BUNDLED_HDRIS = ['apartment', 'city', 'forest', 'night', 'park', 'studio', 'sunset', 'warehouse'] as const;
export type BundledHdri = (typeof BUNDLED_HDRIS)[number];

/**
 * Where an environment comes from: a URL (or a bundled name, resolved against a base), bytes the page gave, or the
 * built-in neutral studio (what lights the scene when the one asked for cannot be loaded).
 */
export type EnvironmentSource =
  | { readonly url: string; readonly credentials?: RequestCredentials }
  | { readonly bytes: Uint8Array }
  | { readonly builtin: 'neutral' };

/** The built-in neutral studio (src/viewer/neutral-environment.ts). */
export const NEUTRAL_ENVIRONMENT: EnvironmentSource = Object.freeze({ builtin: 'neutral' });

/** A bundled name → `${base}${name}.hdr`; anything else is taken as a URL relative to the document. */
export function resolveEnvironmentUrl(nameOrUrl: string, hdriBase: string): string {
  return (BUNDLED_HDRIS as readonly string[]).includes(nameOrUrl) ? `${hdriBase}${nameOrUrl}.hdr` : nameOrUrl;
}

/** A stable identity for the cache: the URL, or a 64-bit FNV-1a hash of the bytes with their length. */
export function sourceId(source: EnvironmentSource): string {
  // A credentialed response may differ per visitor: it never shares a cache entry with an anonymous one.
  if ('url' in source) return `url:${source.url}${source.credentials === 'include' ? '|credentials' : ''}`;
  if ('builtin' in source) return `builtin:${source.builtin}`;
  let h1 = 0x811c9dc5,
    h2 = 0xcbf29ce4;
  const b = source.bytes;
  for (let i = 0; i < b.length; i++) {
    h1 = Math.imul(h1 ^ b[i], 0x01000193);
    h2 = Math.imul(h2 ^ b[(i * 7919) % b.length], 0x01000193);
  }
  return `bytes:${b.length}:${(h1 >>> 0).toString(16)}${(h2 >>> 0).toString(16)}`;
}

/** Any environment format (.hdr, .exr, JPEG, gain-map JPEG, PNG, WebP, AVIF; by its bytes), decoded off the page's thread. */
export async function decodeEnvironment(source: EnvironmentSource, signal?: AbortSignal): Promise<HdrImage> {
  if ('builtin' in source) return neutralEnvironmentImage();
  try {
    return await decodeEnvironmentOffThread(source, {
      ...(signal ? { signal } : {}),
      ...('url' in source && source.credentials ? { credentials: source.credentials } : {}),
    });
  } catch (e) {
    if ('bytes' in source) throw e;
    if (e instanceof RelightError) throw e;
    throw new RelightError(
      'fetch-failed',
      `cannot load the environment "${source.url}": ${e instanceof Error ? e.message : String(e)}`,
    );
  }
}

/**
 * The error an environment that cannot be used is reported with: 'environment-failed' (about the lighting only; the
 * scene stays), its message naming the source and the cause's code and message (a GPU fault's too: gpu-validation,
 * gpu-out-of-memory).
 */
export function environmentError(source: EnvironmentSource, cause: unknown): RelightError {
  if (isRelightError(cause) && cause.code === 'environment-failed') return cause;
  const what = 'url' in source ? `"${source.url}"` : 'builtin' in source ? `"${source.builtin}"` : 'from bytes';
  const reason = isRelightError(cause)
    ? `${cause.code}: ${cause.message}`
    : cause instanceof Error
      ? cause.message
      : String(cause);
  return new RelightError('environment-failed', `the environment ${what} could not be used (${reason})`);
}

/** What one scene needs of an environment: relit scenes the maps of a mode, the sky only when it is the background. */
export interface EnvironmentNeed {
  readonly relit: boolean;
  readonly mode: ShadingMode;
  readonly sky: boolean;
}

/**
 * 'preview': the studio profile's quick build (STUDIO_ENV_FAST_OPTIONS), drawn while the full one builds on a slow
 * device; 'final': the full build. The reference profile and a sky alone have one build, always 'final'.
 */
export type EnvironmentQuality = 'preview' | 'final';

/** The GPU side of one environment for one need: maps (relit) and/or the sky (a colour scene on the sky). */
export interface BuiltEnvironment {
  readonly maps: EnvironmentMaps | null;
  readonly sky: GPUTexture | null;
}

/** `skyboxId`: the source of a sky separate from the lighting (a relit scene's skybox), or null. */
export function environmentKey(
  id: string,
  need: EnvironmentNeed,
  quality: EnvironmentQuality = 'final',
  skyboxId: string | null = null,
): string {
  const sky = skyboxId !== null && need.relit ? `+skybox(${skyboxId})` : need.sky ? '+sky' : '';
  const key = need.relit ? `${id}|${need.mode}${sky}` : `${id}|sky`;
  return quality === 'preview' ? `${key}|preview` : key;
}

/** Whether `need` has a quicker preview build worth drawing first (the studio profile's maps). */
export function hasPreviewBuild(need: EnvironmentNeed): boolean {
  return need.relit && need.mode === 'studio';
}

/**
 * Records the build and resolves once the GPU has finished it (the old environment stays on screen meanwhile).
 * `skybox`: a relit scene's background from another equirect than its lighting: uploaded whole beside the maps (a
 * sky needs no prefiltered levels), in the maps' scale so the shading's one 1/scale undoes both.
 */
export async function buildEnvironment(
  device: GPUDevice,
  image: HdrImage,
  need: EnvironmentNeed,
  quality: EnvironmentQuality = 'final',
  skybox: HdrImage | null = null,
): Promise<BuiltEnvironment> {
  // The build is recorded synchronously inside error scopes: a texture the GPU has no memory for, or work it rejects,
  // ends as gpu-out-of-memory or gpu-validation here (the old environment stays on screen), never as a black scene.
  const built = await withGpuErrorScopes(
    device,
    'environment build',
    (): BuiltEnvironment => {
      if (need.relit) {
        const studio = quality === 'preview' && need.mode === 'studio' ? { studio: STUDIO_ENV_FAST_OPTIONS } : {};
        const maps = buildEnvironmentMaps(device, image, need.mode, { sky: need.sky && !skybox, ...studio });
        const scale = maps.mode === 'studio' ? maps.environment.scale : 1;
        try {
          return { maps, sky: skybox ? createEquirectTexture(device, skybox, scale) : maps.sky };
        } catch (e) {
          destroyEnvironmentMaps(maps);
          throw e;
        }
      }
      return { maps: null, sky: createEquirectTexture(device, image) };
    },
    destroyEnvironment,
  );
  await device.queue.onSubmittedWorkDone();
  return built;
}

export function destroyEnvironment(env: BuiltEnvironment): void {
  if (env.maps) destroyEnvironmentMaps(env.maps);
  if (env.sky && env.sky !== env.maps?.sky) env.sky.destroy();
}
