import type { Vec3 } from '../viewer/index.ts';

/**
 * model-viewer's tap-to-recentre: with camera-controls on, a tap or click on the object makes the point under it the
 * camera's target, and one off the object returns the target to the page's camera-target
 * (https://modelviewer.dev/examples/stagingandcameras, "Disable Tap"). A tap is one primary pointer pressed and
 * released within TAP_MAX_MS, never straying more than TAP_MAX_PX from where it went down; anything longer or
 * further is a drag (the orbit's), and a second finger makes it a pinch.
 */
export const TAP_MAX_MS = 300;
/** CSS pixels: a finger wobbles a few pixels in a tap; an orbit drag moves far more. */
export const TAP_MAX_PX = 6;

/** What a tap does, supplied by the element. */
export interface TapRecentreInput {
  /** Whether taps recentre now (camera-controls on, disable-tap and disable-pan off). */
  enabled(): boolean;
  /** The scene point under (x, y), CSS pixels from the element's top left; null off the object. */
  pick(x: number, y: number): Promise<Vec3 | null>;
  /** Makes `point` the target, or (null) returns to the page's target. */
  recentre(point: Vec3 | null): void;
}

interface Press {
  readonly id: number;
  readonly x: number;
  readonly y: number;
  readonly time: number;
  moved: boolean;
}

export class TapRecentre {
  private press: Press | null = null;
  private readonly abort = new AbortController();
  /** Taps answered in order: a pick still reading back is superseded by a later tap's. */
  private latest = 0;

  constructor(
    private readonly surface: HTMLElement,
    private readonly input: TapRecentreInput,
  ) {
    const opts = { signal: this.abort.signal };
    surface.addEventListener('pointerdown', (e) => this.down(e), opts);
    surface.addEventListener('pointermove', (e) => this.move(e), opts);
    surface.addEventListener('pointerup', (e) => this.up(e), opts);
    surface.addEventListener('pointercancel', () => (this.press = null), opts);
  }

  dispose(): void {
    this.abort.abort();
    this.press = null;
  }

  private down(e: PointerEvent): void {
    // A second pointer while one is down is a pinch or a two-finger pan, never a tap.
    if (this.press || !e.isPrimary || (e.pointerType === 'mouse' && e.button !== 0)) {
      this.press = null;
      return;
    }
    this.press = { id: e.pointerId, x: e.clientX, y: e.clientY, time: e.timeStamp, moved: false };
  }

  private move(e: PointerEvent): void {
    const p = this.press;
    if (p && e.pointerId === p.id && Math.hypot(e.clientX - p.x, e.clientY - p.y) > TAP_MAX_PX) p.moved = true;
  }

  private up(e: PointerEvent): void {
    const p = this.press;
    this.press = null;
    if (!p || e.pointerId !== p.id || p.moved) return;
    if (e.timeStamp - p.time > TAP_MAX_MS || Math.hypot(e.clientX - p.x, e.clientY - p.y) > TAP_MAX_PX) return;
    if (!this.input.enabled()) return;
    const rect = this.surface.getBoundingClientRect();
    const tap = ++this.latest;
    this.input.pick(e.clientX - rect.left, e.clientY - rect.top).then(
      (point) => {
        if (tap === this.latest && this.input.enabled()) this.input.recentre(point);
      },
      // No depth to pick from (a colour scene, gbuffer="compact") or a lost device: the tap does nothing.
      () => undefined,
    );
  }
}
