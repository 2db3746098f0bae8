import {
  DEFAULT_HOTSPOT_NORMAL,
  DEFAULT_HOTSPOT_POSITION,
  OCCLUSION_TOLERANCE,
  facesCamera,
  framingOf,
  hotspotVisible,
  occludedAt,
  parseHotspotVector,
  projectPoint,
  type PinholeCamera,
  type Vec3,
  type Viewer,
} from '../viewer/index.ts';

/**
 * The hotspot layer's shadow-DOM styles (model-viewer's: a hidden hotspot dims to --min-hotspot-opacity); a hidden
 * one takes no clicks, so a hotspot behind the object never catches one meant for what is in front.
 */
export const HOTSPOT_STYLE = `
.hotspots { position: absolute; inset: 0; overflow: hidden; pointer-events: none; }
.annotation-wrapper { position: absolute; left: 0; top: 0; width: 0; height: 0; --hotspot-visibility: 1; }
.annotation-wrapper.hide { --hotspot-visibility: 0; }
.annotation-wrapper > .pivot { position: absolute; display: flex; transform: translate(-50%, -50%); }
.annotation-wrapper ::slotted(*) { pointer-events: auto; opacity: var(--max-hotspot-opacity, 1); transition: opacity 0.3s; }
.annotation-wrapper.hide ::slotted(*) { opacity: var(--min-hotspot-opacity, 0.25); pointer-events: none; }
`;

/** What the page's `hotspot-visibility` event carries (model-viewer's). */
export interface HotspotVisibilityDetail {
  readonly visible: boolean;
}

/**
 * model-viewer's HotspotData, in scene units and numbers (the element wraps them as Vector3D): where the hotspot
 * lands on the canvas (CSS pixels from its top left, and its view depth in world units) and whether its normal faces
 * the camera.
 */
export interface HotspotQuery {
  readonly position: Vec3;
  readonly normal: Vec3;
  readonly canvasPosition: Vec3;
  readonly facingCamera: boolean;
}

/** updateHotspot's argument (model-viewer's HotspotConfiguration): "x y z" strings as data-position takes. */
export interface HotspotUpdate {
  readonly name: string;
  readonly position?: string;
  readonly normal?: string;
}

/** One `hotspot-…` slot: its wrapper in the shadow root, where its first element puts it, and what the frame says. */
interface Hotspot {
  readonly wrapper: HTMLDivElement;
  readonly slot: HTMLSlotElement;
  position: Vec3;
  normal: Vec3;
  /** Facing the camera and in front of the eye, in the frame last placed. */
  facing: boolean;
  /** From the latest G-buffer read (null: not read yet, or a frame that keeps no depth). */
  occluded: boolean | null;
  visible: boolean;
}

/**
 * The element's hotspots (children with slot="hotspot-<name>"): one wrapper and named slot per name, placed over the
 * canvas at the projected data-position each frame (a CSS transform), dimmed and told (`data-<visibility-attribute>`,
 * the `hotspot-visibility` event) when the data-normal faces away or the rendered splats hide the point. Whether they
 * hide it comes from the frame's own G-buffer (Viewer.readFrame: depth and coverage at the hotspot's pixel), read
 * one at a time after a frame and never waited for inside one, so it can lag the picture by a frame or two.
 */
export class HotspotLayer {
  readonly container: HTMLDivElement;
  private readonly host: HTMLElement;
  private readonly hotspots = new Map<string, Hotspot>();
  private readonly observer: MutationObserver;
  private reading = false;
  private readAgain = false;
  /** Called when a hotspot is added or its data changes: the element places it at once. */
  private readonly changed: () => void;
  /** An attribute that does not parse: told as the element's other bad attributes are. */
  private readonly onError: (e: unknown) => void;

  constructor(host: HTMLElement, changed: () => void, onError: (e: unknown) => void) {
    this.host = host;
    this.changed = changed;
    this.onError = onError;
    this.container = document.createElement('div');
    this.container.className = 'hotspots';
    this.container.hidden = true; // until the first frame places them (not piled at the top left before it)
    this.observer = new MutationObserver(() => this.refresh());
  }

  /** Starts following the host's children (on connect). */
  connect(): void {
    this.observer.observe(this.host, {
      childList: true,
      attributes: true,
      subtree: true,
      attributeFilter: ['slot', 'data-position', 'data-normal'],
    });
    this.refresh();
  }

  disconnect(): void {
    this.observer.disconnect();
  }

  /** Whether any hotspot exists (the viewer then keeps depth in its G-buffer). */
  get active(): boolean {
    return this.hotspots.size > 0;
  }

  /** The wrappers follow the children whose slot starts with "hotspot"; each reads its first element's data. */
  private refresh(): void {
    const seen = new Set<string>();
    for (const child of Array.from(this.host.children)) {
      const name = child.getAttribute('slot');
      if (!name?.startsWith('hotspot') || seen.has(name)) continue;
      seen.add(name);
      let h = this.hotspots.get(name);
      if (!h) {
        h = this.create(name);
        this.hotspots.set(name, h);
      }
      try {
        h.position = readVector(child, 'data-position', DEFAULT_HOTSPOT_POSITION);
        h.normal = readVector(child, 'data-normal', DEFAULT_HOTSPOT_NORMAL);
      } catch (e) {
        this.onError(e);
      }
      h.occluded = null;
    }
    for (const [name, h] of this.hotspots) {
      if (seen.has(name)) continue;
      h.wrapper.remove();
      this.hotspots.delete(name);
    }
    this.changed();
  }

  private create(name: string): Hotspot {
    const wrapper = document.createElement('div');
    wrapper.className = 'annotation-wrapper';
    const pivot = document.createElement('div');
    pivot.className = 'pivot';
    const slot = document.createElement('slot');
    slot.name = name;
    pivot.append(slot);
    wrapper.append(pivot);
    this.container.append(wrapper);
    const h: Hotspot = {
      wrapper,
      slot,
      position: DEFAULT_HOTSPOT_POSITION,
      normal: DEFAULT_HOTSPOT_NORMAL,
      facing: true,
      occluded: null,
      visible: true,
    };
    // Elements slotted later get the current state's attribute (no event: nothing changed for them).
    slot.addEventListener('slotchange', () => this.tell(h, false));
    return h;
  }

  /**
   * Places every hotspot for the frame drawn with `camera` (its pixels; the element is `cssWidth` CSS pixels wide)
   * and asks for a G-buffer read of their pixels when `drew` (a new frame is on the canvas).
   */
  place(viewer: Viewer, camera: PinholeCamera | null, cssWidth: number, drew: boolean): void {
    if (this.hotspots.size === 0) return;
    this.container.hidden = camera === null;
    if (!camera) return;
    const scale = cssWidth / camera.width;
    for (const h of this.hotspots.values()) {
      const p = projectPoint(camera, h.position);
      h.wrapper.style.transform = `translate(${(p.x * scale).toFixed(2)}px, ${(p.y * scale).toFixed(2)}px)`;
      h.facing = p.inFront && facesCamera(camera, h.position, h.normal);
      this.update(h, hotspotVisible(h.facing, p, h.occluded));
    }
    if (drew) this.readOcclusion(viewer);
  }

  /**
   * The hotspot named `name` as the frame of `camera` (its pixels; the element is `cssWidth` CSS pixels wide) shows
   * it; null for a name no child carries, or before a scene is framed.
   */
  queryHotspot(name: string, camera: PinholeCamera | null, cssWidth: number): HotspotQuery | null {
    this.flush();
    const h = this.hotspots.get(name);
    if (!h || !camera) return null;
    const scale = cssWidth / camera.width;
    const p = projectPoint(camera, h.position);
    return {
      position: h.position,
      normal: h.normal,
      canvasPosition: [p.x * scale, p.y * scale, p.depth],
      facingCamera: p.inFront && facesCamera(camera, h.position, h.normal),
    };
  }

  /**
   * Moves the hotspot `name` by rewriting data-position / data-normal on every child in its slot (the attributes stay
   * the one state, as on model-viewer); a name no child carries changes nothing. A vector that does not parse throws
   * 'bad-attribute' before anything changes.
   */
  updateHotspot(update: HotspotUpdate): void {
    this.flush();
    if (!this.hotspots.has(update.name)) return;
    const changes: [string, string][] = [];
    if (update.position !== undefined) {
      parseHotspotVector(update.position, 'updateHotspot position');
      changes.push(['data-position', update.position]);
    }
    if (update.normal !== undefined) {
      parseHotspotVector(update.normal, 'updateHotspot normal');
      changes.push(['data-normal', update.normal]);
    }
    for (const child of Array.from(this.host.children)) {
      if (child.getAttribute('slot') !== update.name) continue;
      for (const [attribute, value] of changes) child.setAttribute(attribute, value);
    }
    this.flush();
  }

  /** Applies the children's changes not yet seen (the observer reports them a microtask later). */
  private flush(): void {
    if (this.observer.takeRecords().length > 0) this.refresh();
  }

  /** One G-buffer read at a time; a frame drawn meanwhile asks for one more when it ends. */
  private readOcclusion(viewer: Viewer): void {
    if (this.reading) {
      this.readAgain = true;
      return;
    }
    this.reading = true;
    this.readAgain = false;
    const list = [...this.hotspots.values()];
    let projected: ReturnType<typeof projectPoint>[] = [];
    viewer
      .readFrame((camera) => {
        projected = list.map((h) => projectPoint(camera, h.position));
        return projected.map((p) => ({ x: p.x, y: p.y }));
      })
      .then((read) => {
        const bounds = viewer.scene?.bounds;
        if (!read || !bounds) return;
        const tolerance = OCCLUSION_TOLERANCE * framingOf(bounds).sphereRadius;
        list.forEach((h, i) => {
          const p = projected[i];
          if (!this.hotspots.has(h.slot.name) || !p) return;
          const inside = p.x >= 0 && p.y >= 0 && p.x < read.camera.width && p.y < read.camera.height;
          h.occluded = inside ? occludedAt(read.samples[i], p.depth, tolerance) : false;
          h.facing = p.inFront && facesCamera(read.camera, h.position, h.normal);
          this.update(h, hotspotVisible(h.facing, p, h.occluded));
        });
      })
      .catch(() => undefined) // a read that fails (a lost device) leaves the last state; the viewer reports the loss
      .finally(() => {
        this.reading = false;
        if (this.readAgain) this.readOcclusion(viewer);
      });
  }

  private update(h: Hotspot, visible: boolean): void {
    if (visible === h.visible) return;
    h.visible = visible;
    h.wrapper.classList.toggle('hide', !visible);
    this.tell(h, true);
  }

  /** model-viewer's protocol: each slotted element's `data-<data-visibility-attribute>` is present while visible. */
  private tell(h: Hotspot, notify: boolean): void {
    for (const element of h.slot.assignedElements()) {
      if (!(element instanceof HTMLElement)) continue;
      const attribute = element.dataset.visibilityAttribute;
      if (attribute) element.toggleAttribute(`data-${attribute}`, h.visible);
      if (notify) {
        const detail: HotspotVisibilityDetail = { visible: h.visible };
        element.dispatchEvent(new CustomEvent('hotspot-visibility', { detail }));
      }
    }
  }
}

function readVector(element: Element, attribute: string, fallback: Vec3): Vec3 {
  const text = element.getAttribute(attribute);
  return text === null ? fallback : parseHotspotVector(text, attribute);
}
