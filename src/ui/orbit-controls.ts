/**
 * Pointer, touch, wheel and keyboard input on a viewer, turned into orbit changes: one pointer (mouse or finger)
 * orbits, two fingers pinch to zoom and drag to pan, the wheel zooms, arrow keys orbit and +/− zoom. The element
 * applies the changes (and the orbit limits). `touch-action: pan-y` on the host keeps vertical page scrolling
 * with one finger, as on model-viewer.
 */
export interface OrbitInput {
  /** Radians to add to θ and φ. */
  orbit(dTheta: number, dPhi: number): void;
  /** Multiply the distance by this factor. */
  zoom(factor: number): void;
  /** Move the target by this many pixels of the view (right, down). */
  pan(dx: number, dy: number): void;
  /** An interaction began (auto-rotate pauses). */
  interacted(): void;
}

const KEY_STEP = (10 * Math.PI) / 180;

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
    this.input.interacted();
  }

  private move(e: PointerEvent): void {
    const last = this.pointers.get(e.pointerId);
    if (!last) return;
    const now = { x: e.clientX, y: e.clientY };
    if (this.pointers.size === 1) {
      this.input.orbit(-(now.x - last.x) * this.rate, -(now.y - last.y) * this.rate);
    } else if (this.pointers.size === 2) {
      const other = [...this.pointers.entries()].find(([id]) => id !== e.pointerId)![1];
      const before = Math.hypot(last.x - other.x, last.y - other.y);
      const after = Math.hypot(now.x - other.x, now.y - other.y);
      if (before > 0 && after > 0) this.input.zoom(before / after);
      // The midpoint moves by half of this pointer's move.
      this.input.pan((now.x - last.x) / 2, (now.y - last.y) / 2);
    }
    this.pointers.set(e.pointerId, now);
    e.preventDefault();
  }

  private up(e: PointerEvent): void {
    this.pointers.delete(e.pointerId);
  }

  private wheel(e: WheelEvent): void {
    e.preventDefault();
    this.input.interacted();
    const pixels = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
    this.input.zoom(Math.exp(pixels * 0.001));
  }

  private key(e: KeyboardEvent): void {
    const steps: Record<string, () => void> = {
      ArrowLeft: () => this.input.orbit(KEY_STEP, 0),
      ArrowRight: () => this.input.orbit(-KEY_STEP, 0),
      ArrowUp: () => this.input.orbit(0, KEY_STEP),
      ArrowDown: () => this.input.orbit(0, -KEY_STEP),
      '+': () => this.input.zoom(1 / 1.1),
      '=': () => this.input.zoom(1 / 1.1),
      '-': () => this.input.zoom(1.1),
      PageUp: () => this.input.zoom(1 / 1.1),
      PageDown: () => this.input.zoom(1.1),
    };
    const step = steps[e.key];
    if (!step) return;
    e.preventDefault();
    this.input.interacted();
    step();
  }
}
