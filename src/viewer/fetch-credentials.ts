import { BUNDLED_HDRIS } from './environment-source.ts';

/**
 * The fetch credentials mode of the scene and environment requests: model-viewer's with-credentials sends cookies and
 * HTTP auth cross-origin too ('include'); without it they go to the page's own origin only (fetch's default).
 */
export function fetchCredentials(withCredentials: boolean): RequestCredentials {
  return withCredentials ? 'include' : 'same-origin';
}

/**
 * An environment's mode: a bundled name resolves to the package's own files (a CDN that answers `*` to CORS, which
 * refuses credentialed requests), so only a page's own environment URL takes with-credentials.
 */
export function environmentCredentials(nameOrUrl: string, withCredentials: boolean): RequestCredentials {
  return (BUNDLED_HDRIS as readonly string[]).includes(nameOrUrl) ? 'same-origin' : fetchCredentials(withCredentials);
}
