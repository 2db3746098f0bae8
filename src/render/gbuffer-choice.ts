import { GBUFFER_BASE_RANGE, GBUFFER_HAS_DEPTH, GBUFFER_LAYOUTS, type GBufferLayout } from './gbuffer-pass.ts';
import type { DebugView } from './shade-pass.ts';

/** What a viewer asks for: a G-buffer layout, or `auto`, which picks one per scene and view. */
export type GBufferLayoutChoice = GBufferLayout | 'auto';
export const GBUFFER_LAYOUT_CHOICES: readonly GBufferLayoutChoice[] = ['auto', ...GBUFFER_LAYOUTS];

/**
 * `auto` is compact (16 B per pixel against 24, the faster one to blend) unless the frame needs what only precise
 * holds: the depth view (compact stores no depth), or base colours that can pass the compact base range (the
 * scene's bound from its SH coefficients, src/loader/base-color-bound.ts), which compact would saturate, or a host
 * that reads depth back (`depthRead`: hotspot occlusion, picking). An explicit layout is kept as asked.
 */
export function resolveGBufferLayout(
  choice: GBufferLayoutChoice,
  view: DebugView,
  baseBound: readonly number[] | null,
  depthRead = false,
): GBufferLayout {
  if (choice !== 'auto') return choice;
  const needsDepth = (view === 'depth' || depthRead) && !GBUFFER_HAS_DEPTH.compact;
  const baseFits = baseBound !== null && baseBound.every((b) => b <= GBUFFER_BASE_RANGE);
  return needsDepth || !baseFits ? 'precise' : 'compact';
}
