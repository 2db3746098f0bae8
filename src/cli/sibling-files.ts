import { readFile } from 'node:fs/promises';
import { dirname, isAbsolute, resolve as resolvePath } from 'node:path';
import { RelightError } from '../errors.ts';
import type { ResourceResolver } from '../loader/formats/splat-format.ts';

/**
 * Files a multi-file asset names (an unzipped SOG's images, a .gltf's buffers), read from beside it on disk; the
 * CLI reads no URL the file names, only its neighbours.
 */
export function siblingFileResolver(path: string): ResourceResolver {
  return async (uri) => {
    let name: string;
    try {
      name = decodeURIComponent(uri);
    } catch {
      throw new RelightError('format-missing-resource', `"${path}" names "${uri}", which is not a file name`);
    }
    // A scheme, an absolute path or a step up would read files the asset's owner did not put beside it.
    if (/^[a-z][a-z0-9+.-]*:/i.test(name) || isAbsolute(name) || name.split(/[\\/]/).includes('..')) {
      throw new RelightError('format-missing-resource', `"${path}" names "${uri}"; relight reads only files beside it`);
    }
    const file = resolvePath(dirname(path), name);
    try {
      return new Uint8Array(await readFile(file));
    } catch {
      throw new RelightError('format-missing-resource', `"${path}" names "${uri}", which cannot be read at ${file}`);
    }
  };
}
