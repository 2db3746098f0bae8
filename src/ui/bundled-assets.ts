/**
 * Where the element's bundled panoramas (`environment-image="studio"` and the other names) are found by default:
 * the folder beside the module that holds this code, never the page, so a product page at any URL finds them.
 * - Library build: this code sits in a chunk at the top of dist/, and scripts/build.mjs (vite.config.ts) puts the
 *   panoramas in dist/hdri/, so the default follows dist/ wherever it is hosted (a CDN path, node_modules).
 * - The repo's Vite dev server: this module is /src/ui/bundled-assets.ts and public/hdri is served at /hdri/.
 *   Vite replaces `import.meta.env.DEV` with false in the build; plain Node has no `import.meta.env`.
 * A site that serves the files elsewhere (a bundler that does not copy dist/hdri) sets `hdriBase` itself.
 */
export const BUNDLED_HDRI_BASE: string = new URL(import.meta.env?.DEV ? '../../hdri/' : './hdri/', import.meta.url)
  .href;
