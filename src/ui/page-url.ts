import { BUNDLED_HDRIS } from '../viewer/index.ts';

/**
 * A URL attribute resolved against the document's base URL, as the browser resolves an `<img src>`: a page with
 * `<base href>` (common in shop CMSs) means its files relative to that, not to the page's own address, which is
 * all the worker and the environment decoder could resolve against. A bundled environment name stays a name.
 */
export function pageUrl(value: string): string {
  if ((BUNDLED_HDRIS as readonly string[]).includes(value) || value.trim() === '') return value;
  try {
    return new URL(value, document.baseURI).href;
  } catch {
    return value; // not a URL: the viewer's own check names it
  }
}

/** pageUrl for an attribute that may be absent. */
export function pageUrlOrNull(value: string | null): string | null {
  return value === null ? null : pageUrl(value);
}
