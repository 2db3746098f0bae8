import { RelightError } from '../viewer/index.ts';
import { checkPath, pathAt, type Path } from './keyframe-path.ts';

/**
 * model-viewer's `interact(duration, finger0, finger1?)`: fingers that move over the view along keyframe paths (x and
 * y as fractions of its width and height, from its top left) for `duration` ms, shown as dots, their touches fed to
 * the canvas as pointer events, so the same orbit input a visitor's fingers reach turns (one finger) or pinches and
 * pans (two) the camera. A visitor's own input stops it, as does removing the element; either way it ends with
 * `interact-stopped`.
 */
export interface Finger {
  readonly x: Path;
  readonly y: Path;
}

/** Why a scripted interaction stopped: it ran its course ('automatic', model-viewer's word) or a visitor took over. */
export type InteractStoppedSource = 'automatic' | 'user-interaction';

/** Pointer ids of scripted fingers are negative, where a browser's own are not: the controls tell them apart by it. */
export function isScriptedPointer(pointerId: number): boolean {
  return pointerId < 0;
}

const FINGER_IDS = [-101, -102] as const;

export const FINGER_STYLE = `
.finger { position: absolute; left: 0; top: 0; width: 28px; height: 28px; margin: -14px 0 0 -14px; border-radius: 50%;
  background: rgba(255, 255, 255, 0.55); box-shadow: 0 0 0 2px rgba(0, 0, 0, 0.25); pointer-events: none; }
`;

/** Throws 'bad-option' unless duration is a number of ms > 0 and each finger's x and y are keyframe paths. */
export function checkInteraction(duration: unknown, fingers: readonly unknown[]): asserts fingers is Finger[] {
  if (typeof duration !== 'number' || !Number.isFinite(duration) || duration <= 0)
    throw new RelightError('bad-option', `interact(): duration must be a number of ms > 0, not ${String(duration)}`);
  fingers.forEach((f, i) => {
    if (typeof f !== 'object' || f === null)
      throw new RelightError('bad-option', `interact(): finger${i} must be { x: Path, y: Path }`);
    checkPath((f as Finger).x, `interact(): finger${i}.x`);
    checkPath((f as Finger).y, `interact(): finger${i}.y`);
  });
}

export class ScriptedInteraction {
  private readonly dots: HTMLDivElement[];
  private frame: number | null = null;
  private readonly start = performance.now();
  private positions: { x: number; y: number }[] = [];

  /** Starts at once: the fingers touch down at their paths' starts and move from the next animation frame. */
  constructor(
    private readonly canvas: HTMLCanvasElement,
    layer: ShadowRoot,
    private readonly duration: number,
    private readonly fingers: readonly Finger[],
    private readonly stopped: (source: InteractStoppedSource) => void,
  ) {
    this.dots = fingers.map(() => {
      const dot = document.createElement('div');
      dot.className = 'finger';
      dot.setAttribute('part', 'finger');
      layer.append(dot);
      return dot;
    });
    this.place(0);
    this.touch('pointerdown');
    this.frame = requestAnimationFrame(() => this.step());
  }

  /** A visitor took over (or the element went): the fingers lift, cancelled, and it ends. */
  cancel(source: InteractStoppedSource = 'user-interaction'): void {
    if (this.frame === null) return;
    cancelAnimationFrame(this.frame);
    this.finish('pointercancel', source);
  }

  get running(): boolean {
    return this.frame !== null;
  }

  private step(): void {
    const t = Math.min(1, (performance.now() - this.start) / this.duration);
    this.place(t);
    this.touch('pointermove');
    if (t < 1) this.frame = requestAnimationFrame(() => this.step());
    else this.finish('pointerup', 'automatic');
  }

  private finish(type: 'pointerup' | 'pointercancel', source: InteractStoppedSource): void {
    this.frame = null;
    this.touch(type);
    for (const dot of this.dots) dot.remove();
    this.stopped(source);
  }

  /** Each finger's point at `t` of the duration, in CSS pixels from the canvas's top left. */
  private place(t: number): void {
    const width = this.canvas.clientWidth,
      height = this.canvas.clientHeight;
    this.positions = this.fingers.map((f) => ({ x: pathAt(f.x, t) * width, y: pathAt(f.y, t) * height }));
    this.positions.forEach((p, i) => {
      this.dots[i].style.transform = `translate(${p.x.toFixed(1)}px, ${p.y.toFixed(1)}px)`;
    });
  }

  private touch(type: string): void {
    const rect = this.canvas.getBoundingClientRect();
    this.positions.forEach((p, i) => {
      this.canvas.dispatchEvent(
        new PointerEvent(type, {
          pointerId: FINGER_IDS[i],
          pointerType: 'touch',
          isPrimary: i === 0,
          clientX: rect.left + p.x,
          clientY: rect.top + p.y,
          bubbles: true,
          cancelable: true,
        }),
      );
    });
  }
}
