import { describe, expect, it } from 'vitest';
import { resolveGBufferLayout } from '../../src/render/gbuffer-choice.ts';
import { GBUFFER_BASE_RANGE } from '../../src/render/gbuffer-pass.ts';

describe('G-buffer layout choice', () => {
  it('auto is compact for a scene whose base colours fit the compact range, in every view but depth', () => {
    const bound = [1.75, 1.2, 0.9];
    for (const view of ['shaded', 'base', 'normal', 'env', 'alpha'] as const)
      expect(resolveGBufferLayout('auto', view, bound)).toBe('compact');
    expect(resolveGBufferLayout('auto', 'depth', bound)).toBe('precise');
    expect(resolveGBufferLayout('auto', 'shaded', [GBUFFER_BASE_RANGE, GBUFFER_BASE_RANGE, GBUFFER_BASE_RANGE])).toBe(
      'compact',
    );
  });

  it('auto is precise where a base colour could pass the compact range (it would saturate there) or the bound is unknown', () => {
    expect(resolveGBufferLayout('auto', 'shaded', [1, GBUFFER_BASE_RANGE * 1.001, 1])).toBe('precise');
    expect(resolveGBufferLayout('auto', 'shaded', [Infinity, 0, 0])).toBe('precise');
    expect(resolveGBufferLayout('auto', 'shaded', [NaN, 0, 0])).toBe('precise');
    expect(resolveGBufferLayout('auto', 'shaded', null)).toBe('precise');
  });

  it('keeps an explicit layout, also where auto would pick the other', () => {
    expect(resolveGBufferLayout('precise', 'shaded', [1, 1, 1])).toBe('precise');
    expect(resolveGBufferLayout('compact', 'depth', [5, 5, 5])).toBe('compact');
  });
});
