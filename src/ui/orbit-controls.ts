import { isScriptedPointer } from './scripted-interaction.ts';

/**
 * Pointer, touch, wheel and keyboard input on a viewer, turned into orbit changes: one pointer (mouse or finger)
 * orbits, two fingers pinch to zoom and drag to pan, the wheel zooms, arrow keys orbit and +/− zoom. The element
 * applies the changes (and the orbit limits, orbit-sensitivity, disable-zoom and disable-pan). Drags and pinches are
 * `direct` (the camera follows the finger); keys and the wheel move the goal, which the camera approaches. The
 * host's `touch-action` (pan-y by default, as on model-viewer) leaves the one-finger page scroll to the browser.
 *
 * The wheel zooms only where zoom is on and the viewer is engaged: its canvas has focus (a click or a tap focuses
 * it) or a pointer is down on it. Otherwise it is left alone (no preventDefault), so the page scrolls past the
 * viewer. This is model-viewer 1.x's `interaction-policy="allow-when-focused"` rule (its default then; model-viewer
 * 4 zooms on every wheel event over the element unless disable-zoom), kept because a shop's page must scroll.
 */
export interface OrbitInput {
  /** Radians to add to θ and φ. */
  orbit(dTheta: number, dPhi: number, direct: boolean): void;
  /** Multiply the distance by this factor. */
  zoom(factor: number, direct: boolean): void;
  /** Move the target by this many pixels of the view (right, down). */
  pan(dx: number, dy: number): void;
  /** An interaction began (auto-rotate pauses). */
  interacted(): void;
  /** Whether zoom is on (disable-zoom absent): the wheel and the zoom keys are then ours. */
  canZoom(): boolean;
  /** A key moved the camera (the live region announces the view). */
  keyMoved(): void;
}

const KEY_STEP = (10 * Math.PI) / 180;
/** The distance factor of one zoom-out key press (a zoom-in press divides by it); zoom(n) takes n presses. */
export const KEY_ZOOM_STEP = 1.1;

export class OrbitControls {
  private readonly pointers = new Map<number, { x: number; y: number }>();
  private readonly abort = new AbortController();

  constructor(
    private readonly target: HTMLElement,
    private readonly input: OrbitInput,
  ) {
    const opts = { signal: this.abort.signal };
    target.addEventListener('pointerdown', (e) => this.down(e), opts);
    target.addEventListener('pointermove', (e) => this.move(e), opts);
    for (const type of ['pointerup', 'pointercancel', 'lostpointercapture'] as const)
      target.addEventListener(type, (e) => this.up(e), opts);
    target.addEventListener('wheel', (e) => this.wheel(e), { ...opts, passive: false });
    target.addEventListener('keydown', (e) => this.key(e), opts);
  }

  /** model-viewer's zoom(keyPresses): as many +/− key presses at once (positive zooms in), unless zoom is off. */
  zoomSteps(keyPresses: number): void {
    if (!this.input.canZoom() || keyPresses === 0) return;
    this.input.interacted();
    this.input.zoom(KEY_ZOOM_STEP ** -keyPresses, false);
  }

  dispose(): void {
    this.abort.abort();
    this.pointers.clear();
  }

  /** Radians per pixel of drag: half a turn across the element's height. */
  private get rate(): number {
    return Math.PI / Math.max(1, this.target.clientHeight);
  }

  private down(e: PointerEvent): void {
    if (e.pointerType === 'mouse' && e.button !== 0) return;
    this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    try {
      this.target.setPointerCapture(e.pointerId);
    } catch {
      // a synthetic pointer without capture support
    }
    // A scripted finger (interact()) is no visitor: the prompt and auto-rotate take no notice of it.
    if (!isScriptedPointer(e.pointerId)) this.input.interacted();
  }

  private move(e: PointerEvent): void {
    const last = this.pointers.get(e.pointerId);
    if (!last) return;
    const now = { x: e.clientX, y: e.clientY };
    if (this.pointers.size === 1) {
      this.input.orbit(-(now.x - last.x) * this.rate, -(now.y - last.y) * this.rate, true);
    } else if (this.pointers.size === 2) {
      const other = [...this.pointers.entries()].find(([id]) => id !== e.pointerId)![1];
      const before = Math.hypot(last.x - other.x, last.y - other.y);
      const after = Math.hypot(now.x - other.x, now.y - other.y);
      if (before > 0 && after > 0) this.input.zoom(before / after, true);
      // The midpoint moves by half of this pointer's move.
      this.input.pan((now.x - last.x) / 2, (now.y - last.y) / 2);
    }
    this.pointers.set(e.pointerId, now);
    e.preventDefault();
  }

  private up(e: PointerEvent): void {
    this.pointers.delete(e.pointerId);
  }

  /** Focused, or a pointer is down on it (the wheel's zoom needs one of them). */
  private get engaged(): boolean {
    return this.pointers.size > 0 || this.target.matches(':focus');
  }

  private wheel(e: WheelEvent): void {
    if (!this.input.canZoom() || !this.engaged) return; // the page scrolls
    e.preventDefault();
    this.input.interacted();
    const pixels = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
    this.input.zoom(Math.exp(pixels * 0.001), false);
  }

  private key(e: KeyboardEvent): void {
    const orbit: Record<string, [number, number]> = {
      ArrowLeft: [KEY_STEP, 0],
      ArrowRight: [-KEY_STEP, 0],
      ArrowUp: [0, KEY_STEP],
      ArrowDown: [0, -KEY_STEP],
    };
    const zoom: Record<string, number> = {
      '+': 1 / KEY_ZOOM_STEP,
      '=': 1 / KEY_ZOOM_STEP,
      '-': KEY_ZOOM_STEP,
      PageUp: 1 / KEY_ZOOM_STEP,
      PageDown: KEY_ZOOM_STEP,
    };
    if (e.key in orbit) {
      e.preventDefault();
      this.input.interacted();
      this.input.orbit(orbit[e.key][0], orbit[e.key][1], false);
    } else if (e.key in zoom && this.input.canZoom()) {
      e.preventDefault();
      this.input.interacted();
      this.input.zoom(zoom[e.key], false);
    } else {
      return;
    }
    this.input.keyMoved();
  }
}
