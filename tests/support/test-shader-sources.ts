import { SHADER_SOURCES } from '../../src/gpu/shader-sources.ts';
import type { ShaderSources } from '../../src/gpu/wgsl-compose.ts';

/**
 * The project's shaders plus the test-only ones under tests/shaders/, keyed "tests/<file>" (they include the
 * project's "common/…" files like any shader). Inlined by Vite, so it works under Vitest and in the browser
 * test pages alike; the library never sees these files, so they do not ship in dist/.
 */
const TEST_ONLY = import.meta.glob('../shaders/**/*.wgsl', { query: '?raw', import: 'default', eager: true }) as Record<
  string,
  string
>;

export const TEST_SHADER_SOURCES: ShaderSources = {
  ...SHADER_SOURCES,
  ...Object.fromEntries(
    Object.entries(TEST_ONLY).map(([path, text]) => [path.replace(/^.*?shaders\//, 'tests/'), text]),
  ),
};
