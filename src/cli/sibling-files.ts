import { readFile } from 'node:fs/promises';
import { dirname, resolve as resolvePath } from 'node:path';
import { fileURLToPath } from 'node:url';
import { RelightError } from '../errors.ts';
import type { ResourceResolver } from '../loader/formats/splat-format.ts';

/**
 * Files a multi-file asset names (an unzipped SOG's images, a .gltf's buffers), read from beside it on disk; the
 * CLI reads no URL the file names, only its neighbours.
 */
export function siblingFileResolver(path: string): ResourceResolver {
  return async (uri) => {
    if (/^[a-z][a-z0-9+.-]*:/i.test(uri) && !uri.startsWith('file:')) {
      throw new RelightError('format-missing-resource', `"${path}" names "${uri}"; relight reads only files beside it`);
    }
    const file = uri.startsWith('file:') ? fileURLToPath(uri) : resolvePath(dirname(path), decodeURIComponent(uri));
    try {
      return new Uint8Array(await readFile(file));
    } catch {
      throw new RelightError('format-missing-resource', `"${path}" names "${uri}", which cannot be read at ${file}`);
    }
  };
}
