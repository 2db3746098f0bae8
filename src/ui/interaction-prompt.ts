/**
 * The interaction prompt, in the manner of model-viewer's `interaction-prompt`: once the scene has loaded and nobody
 * has touched the view for `interaction-prompt-threshold` ms, a small hand shows over the view with a visible label
 * ("Drag to turn"); the first interaction hides it until resetInteractionPrompt(). Its `interaction-prompt-style` is
 * model-viewer's: `wiggle` (the default) sways the hand left, right and back every 5 s, fading it out between
 * sways, and turns the object with it as though the hand dragged it; `basic` shows the hand still. It sits in
 * `<slot name="interaction-prompt">`, so a page can put its own prompt there. Under prefers-reduced-motion neither
 * the hand nor the object moves.
 */
import { RelightError } from '../viewer/index.ts';
import { pathAt, type Path } from './keyframe-path.ts';

export type InteractionPromptMode = 'auto' | 'none';
export type InteractionPromptStyle = 'wiggle' | 'basic';

/** model-viewer's default wait before the prompt, ms. */
export const DEFAULT_INTERACTION_PROMPT_THRESHOLD_MS = 3000;

/** One sway and its pause, ms (model-viewer's). */
export const PROMPT_CYCLE_MS = 5000;

/** The sway over one cycle, in units of its reach: left, right, back to the middle, then a rest (model-viewer's). */
export const PROMPT_WIGGLE: Path = {
  initialValue: 0,
  keyframes: [
    { frames: 5, value: -1 },
    { frames: 1, value: -1 },
    { frames: 8, value: 1 },
    { frames: 1, value: 1 },
    { frames: 5, value: 0 },
    { frames: 18, value: 0 },
  ],
};

/** The hand's opacity over one cycle: in, held through the sway, out for the rest. */
export const PROMPT_FADE: Path = {
  initialValue: 0,
  keyframes: [
    { frames: 1, value: 1 },
    { frames: 5, value: 1 },
    { frames: 1, value: 0 },
    { frames: 6, value: 0 },
  ],
};

/** The hand's reach, as a fraction of the view's width, and the object's turn at full reach (π/16 rad). */
export const PROMPT_REACH = 0.05;
export const PROMPT_TURN = Math.PI / 16;

export const INTERACTION_PROMPT_STYLE = `
.interaction-prompt { position: absolute; left: 50%; top: 50%; transform: translate(-50%, -50%); pointer-events: none;
  display: flex; flex-direction: column; align-items: center; gap: 4px; color: #fff;
  font: 600 13px/1.2 system-ui, sans-serif; text-shadow: 0 1px 3px rgba(0, 0, 0, 0.6); }
.interaction-prompt svg { width: 40px; height: 40px; filter: drop-shadow(0 1px 2px rgba(0, 0, 0, 0.5)); }
.interaction-prompt span { padding: 3px 8px; border-radius: 10px; background: rgba(0, 0, 0, 0.55); }
`;

/** A pointing hand, drawn as one path (our own drawing). */
const HAND_SVG = `<svg viewBox="0 0 24 24" aria-hidden="true" focusable="false"><path fill="currentColor" stroke="rgba(0,0,0,0.35)" stroke-width="0.6" d="M9 3.5a1.5 1.5 0 0 1 3 0V10h.5V8.6a1.5 1.5 0 0 1 3 0V10h.5V9.4a1.5 1.5 0 0 1 3 0v5.1c0 3.6-2.6 6.5-6 6.5h-1.2c-1.9 0-3.6-1-4.6-2.6L4.3 14a1.4 1.4 0 0 1 2.3-1.6L9 15V3.5z"/></svg>`;

/** What the prompt needs of its element while it wiggles. */
export interface PromptHost {
  /** The view's width in CSS pixels (the hand's reach is a share of it). */
  width(): number;
  /** Turn the object by this many radians (no visitor behind it). */
  turn(dTheta: number): void;
  /** Whether the visitor asks for reduced motion. */
  reducedMotion(): boolean;
  /** Whether the view is on screen: off it, the hand and the object wait (as model-viewer's do). */
  onScreen(): boolean;
}

export class InteractionPrompt {
  /** The slot (with the default prompt inside) to append to the shadow root. */
  readonly slot: HTMLSlotElement;
  private readonly hand: SVGElement;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private frame: number | null = null;
  private interacted = false;
  private style: InteractionPromptStyle = 'wiggle';
  private shownAt = 0;
  private lastOffset = 0;

  constructor(
    private readonly host: PromptHost,
    label = 'Drag to turn',
  ) {
    this.slot = document.createElement('slot');
    this.slot.name = 'interaction-prompt';
    this.slot.hidden = true;
    const prompt = document.createElement('div');
    prompt.className = 'interaction-prompt';
    prompt.setAttribute('part', 'interaction-prompt');
    prompt.innerHTML = HAND_SVG;
    this.hand = prompt.querySelector('svg')!;
    const text = document.createElement('span');
    text.textContent = label;
    prompt.append(text);
    this.slot.append(prompt);
  }

  get visible(): boolean {
    return !this.slot.hidden;
  }

  /**
   * The scene is on screen: show the prompt in `style` after `thresholdMs` unless someone interacts first (or mode
   * is none).
   */
  arm(mode: InteractionPromptMode, thresholdMs: number, style: InteractionPromptStyle = 'wiggle'): void {
    this.cancel();
    this.style = style;
    if (mode === 'none' || this.interacted) return;
    this.timer = setTimeout(() => {
      this.timer = null;
      if (!this.interacted) this.show();
    }, thresholdMs);
  }

  /** The visitor interacted: the prompt goes, and does not come back until reset(). */
  dismiss(): void {
    this.interacted = true;
    this.cancel();
  }

  /** resetInteractionPrompt(): as if nobody had interacted yet (the element arms it again). */
  reset(): void {
    this.interacted = false;
    this.cancel();
  }

  /** Hides the prompt and stops its timer and sway (controls off, mode none, disconnect); a later arm() may show it again. */
  cancel(): void {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
    if (this.frame !== null) cancelAnimationFrame(this.frame);
    this.frame = null;
    this.slot.hidden = true;
  }

  private show(): void {
    this.slot.hidden = false;
    this.shownAt = performance.now();
    this.lastOffset = 0;
    this.hand.style.transform = '';
    this.hand.style.opacity = '';
    if (this.style === 'wiggle') this.frame = requestAnimationFrame((t) => this.sway(t));
  }

  /**
   * One frame of the wiggle: the hand's place and opacity, and the object's turn since the last frame. Off screen
   * nothing moves; back on it, the sway takes up its cycle where the clock has got to.
   */
  private sway(time: number): void {
    this.frame = null;
    if (this.slot.hidden) return;
    if (this.host.reducedMotion()) {
      this.hand.style.transform = '';
      this.hand.style.opacity = '';
    } else if (this.host.onScreen()) {
      const t = (((time - this.shownAt) % PROMPT_CYCLE_MS) + PROMPT_CYCLE_MS) % PROMPT_CYCLE_MS;
      const offset = pathAt(PROMPT_WIGGLE, t / PROMPT_CYCLE_MS);
      this.hand.style.transform = `translateX(${(offset * PROMPT_REACH * this.host.width()).toFixed(2)}px)`;
      this.hand.style.opacity = pathAt(PROMPT_FADE, t / PROMPT_CYCLE_MS).toFixed(3);
      // The hand drags the object: a hand moving right turns it as a drag to the right does (θ falls).
      if (offset !== this.lastOffset) this.host.turn(-(offset - this.lastOffset) * PROMPT_TURN);
      this.lastOffset = offset;
    }
    this.frame = requestAnimationFrame((t) => this.sway(t));
  }
}

/** interaction-prompt: auto (the default) or none; throws 'bad-attribute' for anything else. */
export function parseInteractionPrompt(value: string | null): InteractionPromptMode {
  if (value === null || value === 'auto') return 'auto';
  if (value === 'none') return 'none';
  throw new RelightError('bad-attribute', `interaction-prompt="${value}": expected auto or none`);
}

/** interaction-prompt-style: wiggle (the default) or basic; throws 'bad-attribute' for anything else. */
export function parseInteractionPromptStyle(value: string | null): InteractionPromptStyle {
  if (value === null || value === 'wiggle') return 'wiggle';
  if (value === 'basic') return 'basic';
  throw new RelightError('bad-attribute', `interaction-prompt-style="${value}": expected wiggle or basic`);
}

/** interaction-prompt-threshold: ms ≥ 0 (default 3000); throws 'bad-attribute' otherwise. */
export function parseInteractionPromptThreshold(value: string | null): number {
  if (value === null) return DEFAULT_INTERACTION_PROMPT_THRESHOLD_MS;
  const ms = Number(value.trim());
  if (value.trim() === '' || !Number.isFinite(ms) || ms < 0)
    throw new RelightError('bad-attribute', `interaction-prompt-threshold="${value}": expected a number of ms ≥ 0`);
  return ms;
}
