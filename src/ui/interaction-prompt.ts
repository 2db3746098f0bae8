/**
 * The interaction prompt, in the manner of model-viewer's `interaction-prompt`: once the scene has loaded and nobody
 * has touched the view for `interaction-prompt-threshold` ms, a small hand sways over the view with a visible label
 * ("Drag to turn"); the first interaction hides it for good. It sits in `<slot name="interaction-prompt">`, so a page
 * can put its own prompt there. Under prefers-reduced-motion the hand stands still.
 */
import { RelightError } from '../viewer/index.ts';

export type InteractionPromptMode = 'auto' | 'none';

/** model-viewer's default wait before the prompt, ms. */
export const DEFAULT_INTERACTION_PROMPT_THRESHOLD_MS = 3000;

export const INTERACTION_PROMPT_STYLE = `
.interaction-prompt { position: absolute; left: 50%; top: 50%; transform: translate(-50%, -50%); pointer-events: none;
  display: flex; flex-direction: column; align-items: center; gap: 4px; color: #fff;
  font: 600 13px/1.2 system-ui, sans-serif; text-shadow: 0 1px 3px rgba(0, 0, 0, 0.6); }
.interaction-prompt svg { width: 40px; height: 40px; filter: drop-shadow(0 1px 2px rgba(0, 0, 0, 0.5));
  animation: relight-prompt-sway 2.4s ease-in-out infinite; }
.interaction-prompt span { padding: 3px 8px; border-radius: 10px; background: rgba(0, 0, 0, 0.55); }
@keyframes relight-prompt-sway { 0%, 100% { transform: translateX(-18px); } 50% { transform: translateX(18px); } }
@media (prefers-reduced-motion: reduce) { .interaction-prompt svg { animation: none; } }
`;

/** A pointing hand, drawn as one path (our own drawing). */
const HAND_SVG = `<svg viewBox="0 0 24 24" aria-hidden="true" focusable="false"><path fill="currentColor" stroke="rgba(0,0,0,0.35)" stroke-width="0.6" d="M9 3.5a1.5 1.5 0 0 1 3 0V10h.5V8.6a1.5 1.5 0 0 1 3 0V10h.5V9.4a1.5 1.5 0 0 1 3 0v5.1c0 3.6-2.6 6.5-6 6.5h-1.2c-1.9 0-3.6-1-4.6-2.6L4.3 14a1.4 1.4 0 0 1 2.3-1.6L9 15V3.5z"/></svg>`;

export class InteractionPrompt {
  /** The slot (with the default prompt inside) to append to the shadow root. */
  readonly slot: HTMLSlotElement;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private interacted = false;

  constructor(label = 'Drag to turn') {
    this.slot = document.createElement('slot');
    this.slot.name = 'interaction-prompt';
    this.slot.hidden = true;
    const prompt = document.createElement('div');
    prompt.className = 'interaction-prompt';
    prompt.setAttribute('part', 'interaction-prompt');
    prompt.innerHTML = HAND_SVG;
    const text = document.createElement('span');
    text.textContent = label;
    prompt.append(text);
    this.slot.append(prompt);
  }

  get visible(): boolean {
    return !this.slot.hidden;
  }

  /** The scene is on screen: show the prompt after `thresholdMs` unless someone interacts first (or mode is none). */
  arm(mode: InteractionPromptMode, thresholdMs: number): void {
    this.cancel();
    if (mode === 'none' || this.interacted) return;
    this.timer = setTimeout(() => {
      this.timer = null;
      if (!this.interacted) this.slot.hidden = false;
    }, thresholdMs);
  }

  /** The visitor interacted: the prompt goes, and does not come back. */
  dismiss(): void {
    this.interacted = true;
    this.cancel();
  }

  /** Hides the prompt and stops its timer (controls off, mode none, disconnect); a later arm() may show it again. */
  cancel(): void {
    if (this.timer !== null) clearTimeout(this.timer);
    this.timer = null;
    this.slot.hidden = true;
  }
}

/** interaction-prompt: auto (the default) or none; throws 'bad-attribute' for anything else. */
export function parseInteractionPrompt(value: string | null): InteractionPromptMode {
  if (value === null || value === 'auto') return 'auto';
  if (value === 'none') return 'none';
  throw new RelightError('bad-attribute', `interaction-prompt="${value}": expected auto or none`);
}

/** interaction-prompt-threshold: ms ≥ 0 (default 3000); throws 'bad-attribute' otherwise. */
export function parseInteractionPromptThreshold(value: string | null): number {
  if (value === null) return DEFAULT_INTERACTION_PROMPT_THRESHOLD_MS;
  const ms = Number(value.trim());
  if (value.trim() === '' || !Number.isFinite(ms) || ms < 0)
    throw new RelightError('bad-attribute', `interaction-prompt-threshold="${value}": expected a number of ms ≥ 0`);
  return ms;
}
