/**
 * What a page asks the element about the scene itself, in model-viewer's shapes: its size and centre as a Vector3D
 * (getDimensions(), getBoundingBoxCenter()), and whether the model is in view (modelIsVisible, `model-visibility`).
 */

/** model-viewer's Vector3D: scene units (metres for a metric capture) along x (right), y (up), z (front). */
export interface Vector3D {
  readonly x: number;
  readonly y: number;
  readonly z: number;
  /** "x y z" in metres, as model-viewer spells it ("0.5m 1m 0.25m"). */
  toString(): string;
}

export function vector3D(v: readonly [number, number, number]): Vector3D {
  const [x, y, z] = v;
  return { x, y, z, toString: () => `${x}m ${y}m ${z}m` };
}

/**
 * modelIsVisible: the element intersects the viewport AND its scene is drawn on the canvas (a frame of it, or of
 * its streaming preview, since the last load began). Tells `onChange` each time the two together flip.
 */
export class ModelVisibility {
  private inView = false;
  private drawn = false;
  private readonly onChange: (visible: boolean) => void;

  constructor(onChange: (visible: boolean) => void) {
    this.onChange = onChange;
  }

  get visible(): boolean {
    return this.inView && this.drawn;
  }

  setInView(inView: boolean): void {
    this.update(() => (this.inView = inView));
  }

  setDrawn(drawn: boolean): void {
    this.update(() => (this.drawn = drawn));
  }

  private update(change: () => void): void {
    const before = this.visible;
    change();
    if (this.visible !== before) this.onChange(this.visible);
  }
}
