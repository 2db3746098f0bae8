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

/** The CC0 panoramas shipped in public/hdri/ (names usable as `environment-image`). */
export const BUNDLED_HDRIS = ['apartment', 'city', 'forest', 'night', 'park', 'studio', 'sunset', 'warehouse'] as const;
export type BundledHdri = (typeof BUNDLED_HDRIS)[number];

/** Where an environment comes from: a URL (or a bundled name, resolved against a base) or bytes the page gave. */
export type EnvironmentSource =
  | { readonly url: string; readonly credentials?: RequestCredentials }
  | { readonly bytes: Uint8Array };

/** A bundled name → `${base}${name}.hdr`; anything else is taken as a URL relative to the document. */
export function resolveEnvironmentUrl(nameOrUrl: string, hdriBase: string): string {
  return (BUNDLED_HDRIS as readonly string[]).includes(nameOrUrl) ? `${hdriBase}${nameOrUrl}.hdr` : nameOrUrl;
}

/** A stable identity for the cache: the URL, or a 64-bit FNV-1a hash of the bytes with their length. */
export function sourceId(source: EnvironmentSource): string {
  // A credentialed response may differ per visitor: it never shares a cache entry with an anonymous one.
  if ('url' in source) return `url:${source.url}${source.credentials === 'include' ? '|credentials' : ''}`;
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

/** What one scene needs of an environment: relit scenes the maps of a mode, the sky only when it is the background. */
export interface EnvironmentNeed {
  readonly relit: boolean;
  readonly mode: ShadingMode;
  readonly sky: boolean;
}

/** The GPU side of one environment for one need: maps (relit) and/or the sky (a colour scene on the sky). */
export interface BuiltEnvironment {
  readonly maps: EnvironmentMaps | null;
  readonly sky: GPUTexture | null;
}

export function environmentKey(id: string, need: EnvironmentNeed): string {
  return need.relit ? `${id}|${need.mode}${need.sky ? '+sky' : ''}` : `${id}|sky`;
}

/** Records the build and resolves once the GPU has finished it (the old environment stays on screen meanwhile). */
export async function buildEnvironment(
  device: GPUDevice,
  image: HdrImage,
  need: EnvironmentNeed,
): Promise<BuiltEnvironment> {
  if (need.relit) {
    const maps = buildEnvironmentMaps(device, image, need.mode, { sky: need.sky });
    await device.queue.onSubmittedWorkDone();
    return { maps, sky: maps.sky };
  }
  const sky = createEquirectTexture(device, image);
  await device.queue.onSubmittedWorkDone();
  return { maps: null, sky };
}

export function destroyEnvironment(env: BuiltEnvironment): void {
  if (env.maps) destroyEnvironmentMaps(env.maps);
  else env.sky?.destroy();
}
