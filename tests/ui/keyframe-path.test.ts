// model-viewer's keyframe paths, which interact()'s fingers and the interaction prompt's wiggle are written in: the
// value at each point of the path, its easing, the checks on a page's paths, and the wiggle's cycle (left, right,
// back to the middle, so the object ends each cycle where it began).
import { describe, expect, it } from 'vitest';
import { checkPath, easeInOutQuad, pathAt, type Path } from '../../src/ui/keyframe-path.ts';
import {
  PROMPT_FADE,
  PROMPT_TURN,
  PROMPT_WIGGLE,
  parseInteractionPromptStyle,
} from '../../src/ui/interaction-prompt.ts';
import { checkInteraction, isScriptedPointer } from '../../src/ui/scripted-interaction.ts';
import { expectCode } from '../helpers/expect-code.ts';

describe('pathAt', () => {
  const path: Path = {
    initialValue: 0.2,
    keyframes: [
      { frames: 1, value: 0.6 },
      { frames: 3, value: 0 },
    ],
  };

  it('starts at initialValue, passes each keyframe at its share of the frames, and holds the last value', () => {
    expect(pathAt(path, 0)).toBe(0.2);
    expect(pathAt(path, 0.25)).toBeCloseTo(0.6, 12);
    expect(pathAt(path, 1)).toBe(0);
    expect(pathAt(path, 7)).toBe(0); // clamped
    expect(pathAt(path, -1)).toBe(0.2);
  });

  it('eases each move in and out quadratically unless the keyframe names its own ease', () => {
    // Halfway through the first move (t = 0.125 of the path): half the change; a quarter through: 2·0.25² of it.
    expect(pathAt(path, 0.125)).toBeCloseTo(0.2 + 0.4 * 0.5, 12);
    expect(pathAt(path, 0.0625)).toBeCloseTo(0.2 + 0.4 * 2 * 0.25 ** 2, 12);
    const linear: Path = { initialValue: 0, keyframes: [{ frames: 2, value: 1, ease: (t) => t }] };
    expect(pathAt(linear, 0.3)).toBeCloseTo(0.3, 12);
    expect(easeInOutQuad(0)).toBe(0);
    expect(easeInOutQuad(0.5)).toBe(0.5);
    expect(easeInOutQuad(1)).toBe(1);
    expect(easeInOutQuad(0.75)).toBeCloseTo(1 - 2 * 0.25 ** 2, 12);
  });

  it('a keyframe of 0 frames is a jump; a path of no keyframes stays at its start', () => {
    const jump: Path = {
      initialValue: 0,
      keyframes: [
        { frames: 0, value: 5 },
        { frames: 1, value: 5 },
      ],
    };
    expect(pathAt(jump, 0.5)).toBe(5);
    expect(pathAt({ initialValue: 3, keyframes: [] }, 0.5)).toBe(3);
  });
});

describe('checkPath and checkInteraction: bad paths from a page throw bad-option', () => {
  it('rejects what is not a path, and a duration that is not a positive number of ms', () => {
    expectCode(() => checkPath({ initialValue: 0 }, 'x'), 'bad-option');
    expectCode(() => checkPath({ initialValue: 0, keyframes: [{ frames: -1, value: 0 }] }, 'x'), 'bad-option');
    expectCode(() => checkPath({ initialValue: Number.NaN, keyframes: [] }, 'x'), 'bad-option');
    const finger = { x: { initialValue: 0.5, keyframes: [] }, y: { initialValue: 0.5, keyframes: [] } };
    expect(() => checkInteraction(1000, [finger])).not.toThrow();
    expectCode(() => checkInteraction(0, [finger]), 'bad-option');
    expectCode(() => checkInteraction(1000, [{ x: finger.x }]), 'bad-option');
    expectCode(() => checkInteraction(1000, [null]), 'bad-option');
  });

  it('scripted fingers have negative pointer ids, which a browser never gives', () => {
    expect(isScriptedPointer(-101)).toBe(true);
    expect(isScriptedPointer(1)).toBe(false);
  });
});

describe('the interaction prompt wiggle', () => {
  it('sways to −1 and +1 of its reach and back to the middle, turning the object ±π/16, then rests faded out', () => {
    const samples = Array.from({ length: 3801 }, (_, i) => pathAt(PROMPT_WIGGLE, i / 3800));
    expect(Math.min(...samples)).toBe(-1);
    expect(Math.max(...samples)).toBe(1);
    expect(samples[0]).toBe(0);
    expect(samples.at(-1)).toBe(0);
    // Rest: from frame 20 of 38 the hand is in the middle and faded out.
    for (const t of [21 / 38, 30 / 38, 1]) {
      expect(pathAt(PROMPT_WIGGLE, t)).toBe(0);
      expect(pathAt(PROMPT_FADE, t)).toBe(0);
    }
    // Through the sway the hand is fully visible.
    expect(pathAt(PROMPT_FADE, 0.3)).toBe(1);
    expect(PROMPT_TURN).toBeCloseTo((11.25 * Math.PI) / 180, 12);
  });

  it('interaction-prompt-style takes wiggle (the default) or basic', () => {
    expect(parseInteractionPromptStyle(null)).toBe('wiggle');
    expect(parseInteractionPromptStyle('basic')).toBe('basic');
    expectCode(() => parseInteractionPromptStyle('bounce'), 'bad-attribute');
  });
});
