import { describe, expect, it } from 'vitest';
import { gridPixels, judgeFrame, SUSPECT_MIN_COVERED } from '../../src/viewer/render-suspect.ts';

// Protects the render-suspect verdict: only where the G-buffer says the scene covers a pixel (coverage ≥ 0.5), and
// only when every such pixel is black or every one transparent; too few covered pixels give no verdict.
const px = (coverage: number, rgba: number[]) => ({ coverage, rgba });

describe('render-suspect verdict', () => {
  it('a covered grid that is all rgb 0 is black, all α 0 transparent', () => {
    const black = [...Array(6)].map(() => px(1, [0, 0, 0, 255]));
    expect(judgeFrame([...black, px(0, [9, 9, 9, 255])])).toEqual({ reason: 'black', covered: 6, sampled: 7 });
    const clear = [...Array(5)].map(() => px(0.9, [0, 0, 0, 0]));
    expect(judgeFrame(clear)).toEqual({ reason: 'transparent', covered: 5, sampled: 5 });
  });

  it('one lit covered pixel, or uncovered pixels only, is no suspect', () => {
    const frame = [...Array(8)].map(() => px(1, [0, 0, 0, 255]));
    frame[3] = px(1, [0, 1, 0, 255]);
    expect(judgeFrame(frame)).toBeNull();
    // Black where nothing covers it is the background's business.
    expect(judgeFrame([...Array(8)].map(() => px(0.4, [0, 0, 0, 0])))).toBeNull();
  });

  it(`needs ${SUSPECT_MIN_COVERED} covered pixels for a verdict`, () => {
    const few = [...Array(SUSPECT_MIN_COVERED - 1)].map(() => px(1, [0, 0, 0, 0]));
    expect(judgeFrame(few)).toBeNull();
    expect(judgeFrame([...few, px(1, [0, 0, 0, 0])])?.reason).toBe('transparent');
  });

  it('reads an 8 × 8 grid of pixel centres inside the frame', () => {
    const grid = gridPixels(160, 120);
    expect(grid).toHaveLength(64);
    expect(grid[0]).toEqual({ x: 10, y: 7 });
    expect(grid[63]).toEqual({ x: 150, y: 112 });
    expect(grid.every((p) => p.x >= 0 && p.x < 160 && p.y >= 0 && p.y < 120)).toBe(true);
  });
});
