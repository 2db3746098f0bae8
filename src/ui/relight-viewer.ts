import {
  DEFAULT_OPTIONS,
  OPTION_ATTRIBUTES,
  RelightError,
  Viewer,
  checkOptions,
  isRelightError,
  parseOption,
  type MaterialOverride,
  type Orbit,
  type RelightErrorCode,
  type TextOption,
  type ViewerErrorDetail,
  type ViewerLoadDetail,
  type ViewerOptions,
  type ViewerProgressDetail,
  type RenderSuspectDetail,
  DEFAULT_MINIMUM_SCALE,
  RenderScaleController,
  TARGET_FRAME_MS,
  type RenderScaleReason,
  describeView,
  lightingImage,
} from '../viewer/index.ts';
import { OrbitControls } from './orbit-controls.ts';
import {
  INTERACTION_PROMPT_STYLE,
  InteractionPrompt,
  parseInteractionPrompt,
  parseInteractionPromptThreshold,
  parseInteractionPromptStyle,
} from './interaction-prompt.ts';
import {
  FINGER_STYLE,
  ScriptedInteraction,
  checkInteraction,
  type Finger,
  type InteractStoppedSource,
} from './scripted-interaction.ts';
import { OBSERVED_ATTRIBUTES } from './element-attributes.ts';
import { BUNDLED_HDRI_BASE } from './bundled-assets.ts';
import { pageUrl, pageUrlOrNull } from './page-url.ts';
import {
  OPTION_IN_USE,
  defineAttributeProperties,
  upgradeAttributeProperties,
  type AttributeProperties,
} from './element-properties.ts';
import { errorType, type RelightViewerErrorType } from './error-types.ts';
import { shopperMessage } from './shopper-messages.ts';
import { LoadProgress } from './load-progress.ts';
import { cropToAspect, idealAspect } from './snapshot-crop.ts';
import { HOTSPOT_STYLE, HotspotLayer, type HotspotUpdate } from './hotspots.ts';
import { TapRecentre } from './tap-recentre.ts';
import { ModelVisibility, vector3D, type Vector3D } from './scene-queries.ts';

/**
 * `<relight-viewer>`: a Ref-Gaussian (relit) or 3DGS/2DGS (captured colour) splat scene on a product page, in the
 * manner of `<model-viewer>`. The element is the DOM and the lifecycle; the view itself is a Viewer
 * (src/viewer/viewer.ts), whose options (src/viewer/options.ts) are the attributes, parsed once when they change:
 * environment-image, environment-rotation (deg), exposure (linear), tone-mapping, background, mode, debug-view,
 * gbuffer, up-axis, camera-orbit, camera-target, field-of-view, min-camera-orbit, max-camera-orbit, auto-rotate,
 * interpolation-decay, min-/max-field-of-view, disable-zoom, disable-pan, orbit-sensitivity, auto-rotate-delay,
 * rotation-per-second, with-credentials, zoom-sensitivity, pan-sensitivity; plus src, camera-controls, loading (eager | lazy | auto), poster, alt,
 * reveal, touch-action, interaction-prompt, interaction-prompt-threshold and interaction-prompt-style; each is also a property of the same
 * name in camelCase (src/ui/element-properties.ts). Events: load, progress, preview, preload, model-visibility,
 * environment-change, camera-change, render-scale, error ({ type, code, message }). The page never sees an uncaught
 * error: every failure lands in `error` and, in words for shoppers (src/ui/shopper-messages.ts), in the element's
 * message over the poster. Slots: default, poster, progress-bar, interaction-prompt and hotspot-*
 * (src/ui/hotspots.ts); dismissPoster() and showPoster(); positionAndNormalFromPoint(x, y), queryHotspot(name),
 * updateHotspot(config); a tap on the object recentres the camera there (src/ui/tap-recentre.ts; off with disable-tap).
 */
export interface RelightViewerErrorDetail {
  /** model-viewer's error type where the meaning is the same (src/ui/error-types.ts). */
  readonly type: RelightViewerErrorType;
  readonly code: RelightErrorCode;
  readonly message: string;
}

export type { RelightViewerErrorType } from './error-types.ts';

/** model-viewer's `totalProgress` (0 to 1, never falling within a load, 1 when it ends) with the bytes read. */
export interface RelightViewerProgressDetail extends ViewerProgressDetail {
  readonly totalProgress: number;
}

/** model-viewer's `url` (the src, resolved against the page) with what the Viewer tells of the scene. */
export interface RelightViewerLoadDetail extends ViewerLoadDetail {
  readonly url: string;
}

/** toBlob's options, as model-viewer's. */
export interface RelightViewerToBlobOptions {
  /** image/png (the default), image/jpeg or image/webp. */
  readonly mimeType?: string;
  /** The quality of a lossy mimeType, 0 to 1. */
  readonly qualityArgument?: number;
  /** Crop the frame to the scene's own aspect, centred (src/ui/snapshot-crop.ts). */
  readonly idealAspect?: boolean;
}

/** The first frame drawn from the splats read so far, while the file still streams in. */
export interface RelightViewerPreviewDetail {
  readonly splats: number;
}

/**
 * Why the render scale changed: the controller's 'slow-frames', 'headroom' or 'minimum-changed' while the view
 * animates; 'settled' when the motion stops (the still is drawn at full resolution); 'animating' when it starts again
 * (back to the measured scale).
 */
export type RelightViewerRenderScaleReason = RenderScaleReason | 'settled' | 'animating';

/**
 * A change of the canvas's render scale: model-viewer's render-scale fields (reportedDpr, renderedDpr, minimumDpr,
 * pixelWidth, pixelHeight, reason) plus the scale itself. The reason is a code here, where model-viewer writes a
 * phrase ('GPU throttling').
 */
export interface RelightViewerRenderScaleDetail {
  readonly reason: RelightViewerRenderScaleReason;
  /** The share of the device pixel ratio rendered, in [minimumRenderScale, 1]. */
  readonly scale: number;
  /** Device pixels rendered per CSS pixel: the device pixel ratio (at most 2) × scale. */
  readonly pixelRatio: number;
  readonly reportedDpr: number;
  /** model-viewer's name for pixelRatio. */
  readonly renderedDpr: number;
  readonly minimumDpr: number;
  readonly pixelWidth: number;
  readonly pixelHeight: number;
}

/** The element's events (load, progress and error replace the HTMLElement ones of those names). */
export interface RelightViewerEventMap extends Omit<HTMLElementEventMap, 'load' | 'progress' | 'error'> {
  load: CustomEvent<RelightViewerLoadDetail>;
  progress: CustomEvent<RelightViewerProgressDetail>;
  preview: CustomEvent<RelightViewerPreviewDetail>;
  error: CustomEvent<RelightViewerErrorDetail>;
  'environment-change': CustomEvent<{ readonly key: string; readonly quality: 'preview' | 'final' }>;
  'camera-change': CustomEvent<{ readonly source: 'user-interaction' | 'none' }>;
  'render-scale': CustomEvent<RelightViewerRenderScaleDetail>;
  'model-visibility': CustomEvent<{ readonly visible: boolean }>;
  preload: CustomEvent<{ readonly url: string }>;
  'render-suspect': CustomEvent<RenderSuspectDetail>;
}

export type { Vector3D } from './scene-queries.ts';

/** Attribute → the option it sets. */
const OPTION_OF: ReadonlyMap<string, TextOption> = new Map(
  (Object.entries(OPTION_ATTRIBUTES) as [TextOption, string][]).map(([option, attribute]) => [attribute, option]),
);

/** Device pixels per CSS pixel at most: beyond 2 the G-buffer costs more memory than an iPhone tab should spend. */
const MAX_PIXEL_RATIO = 2;

const STYLE = `
:host { display: block; position: relative; width: 300px; height: 150px; contain: strict; touch-action: pan-y; outline: none; }
:host([hidden]) { display: none; }
canvas, img.poster { position: absolute; inset: 0; width: 100%; height: 100%; display: block; }
img.poster { object-fit: contain; pointer-events: none; }
canvas:focus-visible { outline: 2px solid Highlight; outline-offset: -2px; }
.message { position: absolute; left: 8px; right: 8px; bottom: 8px; margin: 0; padding: 6px 10px; border-radius: 6px;
  background: rgba(0, 0, 0, 0.72); color: #fff; font: 13px/1.35 system-ui, sans-serif; }
.progress { position: absolute; left: 0; top: 0; height: 3px; width: 0; background: currentColor; opacity: 0.6; transition: width 0.15s; }
[hidden] { display: none !important; }
.slot.default { position: absolute; inset: 0; pointer-events: none; }
.slot.default ::slotted(*) { pointer-events: auto; }
.slot.poster { position: absolute; inset: 0; pointer-events: none; }
:host([touch-action="pan-x"]) { touch-action: pan-x; }
:host([touch-action="none"]) { touch-action: none; }
.visually-hidden { position: absolute; width: 1px; height: 1px; margin: -1px; padding: 0; overflow: hidden;
  clip-path: inset(50%); white-space: nowrap; border: 0; }
${HOTSPOT_STYLE}`;

/** The attribute properties (environmentImage, exposure, cameraOrbit, …), defined on the prototype below. */
export interface RelightViewerElement extends AttributeProperties {}

export class RelightViewerElement extends HTMLElement {
  static readonly observedAttributes = OBSERVED_ATTRIBUTES;
  /**
   * Where bundled environment names resolve (`${hdriBase}${name}.hdr`): by default the package's dist/hdri beside
   * this module (src/ui/bundled-assets.ts), not the page; a page that serves them elsewhere sets it.
   */
  static hdriBase = BUNDLED_HDRI_BASE;
  /**
   * Draw the splats read so far while a file streams in (each preview costs a copy, an upload and a sort of what
   * has arrived); false shows the scene only once it is whole.
   */
  static streamingPreview = true;
  /**
   * The lowest share of the device pixel ratio the dynamic render scale may go to on slow frames (as model-viewer's
   * static of this name), for every viewer on the page: clamped to [0.25, 1]; 1 turns the scaling off. Default 0.5.
   */
  static minimumRenderScale = DEFAULT_MINIMUM_SCALE;
  /**
   * The frame time the dynamic render scale aims at, ms, for every viewer on the page (not on model-viewer): it
   * steps down above 1.25× this and up below 0.6× this. Default 33.3 (30 frames a second); a non-finite or
   * non-positive value keeps the previous one.
   */
  static renderScaleTargetMs = TARGET_FRAME_MS;

  private readonly root: ShadowRoot;
  private readonly canvas: HTMLCanvasElement;
  private readonly posterImage: HTMLImageElement;
  private readonly message: HTMLParagraphElement;
  private readonly progressBar: HTMLDivElement;
  /** Children with slot="hotspot-…", placed over the canvas each frame (src/ui/hotspots.ts). */
  private readonly hotspots: HotspotLayer;
  /** The poster slot (the poster img by default), up until a frame is drawn and revealed (reveal, dismissPoster). */
  private readonly posterLayer: HTMLDivElement;
  private frameDrawn = false;
  private posterDismissed = false;
  /** positionAndNormalFromPoint was called: the G-buffer keeps depth from then on. */
  private picked = false;
  /** What the keyboard controls do (the canvas's aria-describedby while camera-controls is on). */
  private readonly controlsHelp: HTMLSpanElement;
  /** A polite live region that names the view after a keyboard move ("left side"). */
  private readonly viewAnnouncer: HTMLDivElement;
  /** `<slot name="interaction-prompt">` and its default hand, shown while nobody has interacted. */
  private readonly prompt = new InteractionPrompt({
    width: () => this.clientWidth,
    turn: (dTheta) => this.viewer?.nudgeOrbit(dTheta),
    reducedMotion: () => matchMedia('(prefers-reduced-motion: reduce)').matches,
    onScreen: () => this.visible,
  });
  /** When the current scene loaded (performance.now()): the prompt's threshold counts from it, as on model-viewer. */
  private loadedAt = 0;
  /** The interact() in progress, if any. */
  private scripted: ScriptedInteraction | null = null;
  /** showPoster() put the poster back up; dismissPoster() takes it down. */
  private posterShown = false;
  /** Tap-to-recentre on the canvas (src/ui/tap-recentre.ts), while connected. */
  private tapRecentre: TapRecentre | null = null;

  private viewer: Viewer | null = null;
  private context: GPUCanvasContext | null = null;
  private contextDevice: GPUDevice | null = null;
  private controls: OrbitControls | null = null;
  private resize: ResizeObserver | null = null;
  private intersection: IntersectionObserver | null = null;
  private visible = false;
  private started = false;
  private frameRequested = false;
  /** The device was lost and the scene is reloading on a new one (the message says so until it is back). */
  private recovering = false;
  /** Options set before the viewer exists (attributes parsed at upgrade, properties). */
  private options: Partial<ViewerOptions> = {};
  /** Steps the canvas's backing resolution down on slow animation frames and back up with headroom. */
  private readonly renderScale = new RenderScaleController({ minimumScale: RelightViewerElement.minimumRenderScale });
  /** The share of the device pixel ratio the canvas has now (the controller's while animating, else 1). */
  private renderedScale = 1;
  /** When the last animation frame was drawn, while the view animated (null: the chain of frames was broken). */
  private lastAnimationFrame: number | null = null;
  /** Aborted on disconnect: removes the listeners added on connect. */
  private connection: AbortController | null = null;
  private readonly loadProgress = new LoadProgress();
  /** In the viewport (no margin) and drawn: modelIsVisible and `model-visibility`. */
  private readonly modelVisibility = new ModelVisibility((visible) => this.dispatch('model-visibility', { visible }));
  private inViewObserver: IntersectionObserver | null = null;
  /** `preload` was told for the current load. */
  private preloaded = false;

  constructor() {
    super();
    this.root = this.attachShadow({ mode: 'open' });
    this.canvas = document.createElement('canvas');
    this.canvas.setAttribute('part', 'canvas');
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-roledescription', '3D view');
    this.canvas.tabIndex = 0;
    this.controlsHelp = document.createElement('span');
    this.controlsHelp.id = 'controls-help';
    this.controlsHelp.hidden = true;
    this.controlsHelp.textContent = 'Use the arrow keys to turn the product; + and - to zoom.';
    this.viewAnnouncer = document.createElement('div');
    this.viewAnnouncer.className = 'visually-hidden';
    this.viewAnnouncer.setAttribute('aria-live', 'polite');
    this.viewAnnouncer.setAttribute('part', 'view-announcer');
    this.posterImage = document.createElement('img');
    this.posterImage.className = 'poster';
    this.posterImage.setAttribute('part', 'poster');
    this.posterImage.alt = '';
    this.posterImage.hidden = true;
    this.message = document.createElement('p');
    this.message.className = 'message';
    this.message.setAttribute('part', 'message');
    this.message.setAttribute('role', 'status');
    this.message.hidden = true;
    this.progressBar = document.createElement('div');
    this.progressBar.className = 'progress';
    this.progressBar.setAttribute('part', 'progress-bar');
    this.progressBar.hidden = true;
    // Slots (model-viewer's): default content over the canvas, hotspot-*, poster and progress-bar in place of ours.
    const defaultSlot = document.createElement('div');
    defaultSlot.className = 'slot default';
    defaultSlot.append(document.createElement('slot'));
    this.hotspots = new HotspotLayer(
      this,
      () => this.hotspotsChanged(),
      (e) => this.showError(e),
    );
    this.posterLayer = slotWith('poster', this.posterImage);
    this.posterLayer.className = 'slot poster';
    const progressSlot = slotWith('progress-bar', this.progressBar);
    adoptElementStyle(this.root);
    this.root.append(this.canvas, defaultSlot, this.hotspots.container, this.posterLayer, progressSlot, this.message);
    this.root.append(this.controlsHelp, this.viewAnnouncer, this.prompt.slot);
  }

  // ---- public API ---------------------------------------------------------------------------------------

  override addEventListener<K extends keyof RelightViewerEventMap>(
    type: K,
    listener: (this: RelightViewerElement, ev: RelightViewerEventMap[K]) => unknown,
    options?: boolean | AddEventListenerOptions,
  ): void;
  override addEventListener(
    type: string,
    listener: EventListenerOrEventListenerObject,
    options?: boolean | AddEventListenerOptions,
  ): void;
  override addEventListener(
    type: string,
    listener: EventListenerOrEventListenerObject,
    options?: boolean | AddEventListenerOptions,
  ): void {
    super.addEventListener(type, listener, options);
  }

  /**
   * Resolves once the current src can be drawn: the scene is on the GPU, sorted, and (when it needs one) its
   * environment is built; rejects with the RelightError that stopped it. Off-screen viewers get ready too; they
   * draw when they come into view (or on renderFrame).
   */
  get ready(): Promise<void> {
    return this.ensureViewer().ready;
  }

  /** "Use trained material" off: uniform reflectance and roughness for every splat (null = trained). */
  get materialOverride(): MaterialOverride | null {
    return this.options.materialOverride ?? null;
  }

  set materialOverride(value: MaterialOverride | null) {
    const materialOverride = value ? { reflectance: value.reflectance, roughness: value.roughness } : null;
    checkOptions({ materialOverride }); // a value out of [0, 1] throws here, at the page's assignment
    this.setOptions({ materialOverride });
  }

  /** The time the last frame took to record and submit on the CPU, ms (the GPU time needs timestamp queries). */
  get frameTimeMs(): number {
    return this.viewer?.frameTimeMs ?? 0;
  }

  /** Switches the environment to a URL, a bundled name, or the bytes of an .hdr; resolves once it is on screen. */
  async setEnvironment(source: string | Uint8Array | ArrayBuffer): Promise<void> {
    if (typeof source === 'string' && this.getAttribute('environment-image') !== source) {
      this.setAttribute('environment-image', source); // the attribute follows, as on model-viewer
    }
    if (typeof source === 'string') {
      this.options = {
        ...this.options,
        environmentImage: parseOption('environmentImage', pageUrl(source), 'environment'),
      };
    }
    await this.ensureViewer().setEnvironment(typeof source === 'string' ? pageUrl(source) : source);
  }

  /** The current orbit (θ, φ in radians, distance in world units) and its model-viewer spelling. */
  getCameraOrbit(): Orbit & { toString(): string } {
    return this.ensureViewer().getCameraOrbit();
  }

  /** The current camera target (world units) and its camera-target spelling. */
  getCameraTarget(): { x: number; y: number; z: number; toString(): string } {
    return this.ensureViewer().getCameraTarget();
  }

  /** The current vertical field of view, degrees. */
  getFieldOfView(): number {
    return this.ensureViewer().getFieldOfView();
  }

  /** The narrowest field of view a zoom reaches, degrees (min-field-of-view, or the field of view if narrower). */
  getMinimumFieldOfView(): number {
    return this.ensureViewer().getMinimumFieldOfView();
  }

  /** The widest field of view, degrees: the un-zoomed one (field-of-view inside max-field-of-view). */
  getMaximumFieldOfView(): number {
    return this.ensureViewer().getMaximumFieldOfView();
  }

  /**
   * model-viewer's zoom(keyPresses): zooms as that many + key presses would (negative zooms out), through the
   * controls: only with camera-controls and without disable-zoom, scaled by zoom-sensitivity.
   */
  zoom(keyPresses: number): void {
    if (typeof keyPresses !== 'number' || !Number.isFinite(keyPresses))
      throw new RelightError('bad-option', `zoom(): keyPresses must be a finite number, not ${String(keyPresses)}`);
    this.controls?.zoomSteps(keyPresses);
  }

  /**
   * model-viewer's interact(duration, finger0, finger1?): one or two fingers move over the view along keyframe
   * paths (x, y as fractions of its width and height) for `duration` ms, turning, pinching or panning the camera as
   * a visitor's would (with camera-controls); ends with `interact-stopped`. One already running is left to finish.
   */
  interact(duration: number, finger0: Finger, finger1?: Finger): void {
    const fingers = finger1 === undefined ? [finger0] : [finger0, finger1];
    checkInteraction(duration, fingers);
    if (this.scripted?.running) {
      console.warn('<relight-viewer>: interact() ignored while an earlier interaction is running');
      return;
    }
    this.scripted = new ScriptedInteraction(this.canvas, this.root, duration, fingers, (source) => {
      this.scripted = null;
      this.dispatch('interact-stopped', { source } satisfies { source: InteractStoppedSource });
    });
  }

  /** model-viewer's resetInteractionPrompt(): the prompt shows again after its threshold, as if nobody had interacted. */
  resetInteractionPrompt(): void {
    this.prompt.reset();
    this.armPrompt();
  }

  /** Ends a camera transition at once: the camera takes the goal the attributes (or keys) set. */
  jumpCameraToGoal(): void {
    this.ensureViewer().jumpCameraToGoal();
  }

  /** Re-frames the camera from the scene's bounds and the element's current size (after a layout change, say). */
  updateFraming(): void {
    const viewer = this.ensureViewer();
    viewer.setViewSize(Math.max(1, this.clientWidth), Math.max(1, this.clientHeight));
    viewer.updateFraming();
  }

  /**
   * Draws a frame now, whatever changed, once the scene, its sort and the environment are in (for screenshots);
   * resolves when the GPU has finished it. Rejects if the viewer failed.
   */
  async renderFrame(): Promise<void> {
    this.start();
    const viewer = this.ensureViewer();
    await viewer.ready;
    await viewer.settled();
    this.draw(performance.now(), true);
    await viewer.device?.device.queue.onSubmittedWorkDone();
  }

  /**
   * An image of a freshly rendered frame, as model-viewer's toBlob({ mimeType, qualityArgument, idealAspect });
   * the older positional form toBlob(type, quality) still works.
   */
  async toBlob(options?: RelightViewerToBlobOptions | string, quality?: number): Promise<Blob> {
    const {
      mimeType = 'image/png',
      qualityArgument = quality,
      idealAspect: crop = false,
    } = typeof options === 'string' ? { mimeType: options } : (options ?? {});
    // A device lost in between leaves nothing drawn, or a frame of the dead device: again, once the view is back
    // on the new one (renderFrame waits for it, and rejects where a second loss stopped the view).
    for (let attempt = 0; ; attempt++) {
      await this.renderFrame();
      const device = this.viewer?.device?.device;
      // The canvas keeps its last frame only until the next task; render and read (or copy) in one go.
      const drawn = this.draw(performance.now(), true);
      const source = drawn ? (crop ? this.croppedFrame() : this.canvas) : null;
      const blob = source ? await canvasBlob(source, mimeType, qualityArgument) : null;
      const sameDevice = this.viewer?.device?.device === device;
      if (blob && sameDevice) return blob;
      if (drawn && sameDevice) throw new RelightError('internal', 'toBlob produced nothing');
      if (attempt >= 2)
        throw new RelightError('device-lost', 'toBlob: the GPU device was lost while drawing the frame');
    }
  }

  /**
   * Loads src again: a page's "try again" after the view stopped (a second device loss in a row, a failed fetch);
   * resolves once it is ready, rejects with the error that stopped it.
   */
  async reload(): Promise<void> {
    if (this.started) this.loadSrc();
    else this.start();
    await this.ensureViewer().ready;
  }

  /**
   * A data: URL of the frame, as HTMLCanvasElement.toDataURL (and model-viewer's): drawn again now from what is
   * loaded, since a WebGPU canvas keeps its last frame only until the next task. Blank before the scene is in;
   * await `ready` (or use toBlob) first.
   */
  toDataURL(type?: string, quality?: number): string {
    this.draw(performance.now(), true);
    return this.canvas.toDataURL(type, quality);
  }

  /** model-viewer's modelIsVisible: the element is in the viewport and its scene is drawn. */
  get modelIsVisible(): boolean {
    return this.modelVisibility.visible;
  }

  /** The scene's bounding box size in scene units along the displayed x, y (up), z; zeros before a scene is in. */
  getDimensions(): Vector3D {
    return vector3D(this.viewer?.sceneExtent?.size ?? [0, 0, 0]);
  }

  /** The centre of the scene's bounding box, in the displayed axes; zeros before a scene is in. */
  getBoundingBoxCenter(): Vector3D {
    return vector3D(this.viewer?.sceneExtent?.center ?? [0, 0, 0]);
  }

  /** The aspect toBlob({ idealAspect: true }) crops to (width / height); null before a scene or for a flat one. */
  getIdealAspect(): number | null {
    const bounds = this.viewer?.scene?.bounds;
    const extent = this.viewer?.sceneExtent;
    return bounds && extent ? idealAspect(bounds, extent.up) : null;
  }

  /** The frame on the canvas cropped to the scene's aspect (src/ui/snapshot-crop.ts), in a 2D canvas. */
  private croppedFrame(): HTMLCanvasElement {
    const aspect = this.getIdealAspect();
    const crop = cropToAspect(this.canvas.width, this.canvas.height, aspect);
    const out = document.createElement('canvas');
    out.width = crop.width;
    out.height = crop.height;
    const context = out.getContext('2d');
    if (!context) throw new RelightError('internal', 'no 2D canvas for the cropped frame');
    context.drawImage(this.canvas, crop.x, crop.y, crop.width, crop.height, 0, 0, crop.width, crop.height);
    return out;
  }

  /**
   * The surface under (x, y), CSS pixels from the element's top left: `{ position, normal, uv: null }` in scene
   * units (model-viewer's shape, toString "xm ym zm"), picked from the last frame's G-buffer (the camera ray at its
   * expected depth Σw·d/α, the blended normal), or null where no splat covers the pixel. A Promise (model-viewer's
   * is synchronous: WebGPU reads back asynchronously). Rejects with 'render-unsupported' for a colour scene or
   * gbuffer="compact", which keep no depth.
   */
  async positionAndNormalFromPoint(x: number, y: number): Promise<RelightViewerSurfacePoint | null> {
    const viewer = this.ensureViewer();
    if (viewer.state !== 'ready' || !viewer.drawable) return null;
    if (!this.picked) {
      this.picked = true;
      viewer.setDepthNeeded(true); // `auto` keeps depth from now on; the frame below draws it
    }
    // A read that the loss of the device cut off ('device-lost') is made again once the view is back on a new one.
    for (let attempt = 0; ; attempt++) {
      await this.renderFrame();
      const width = this.clientWidth,
        height = this.clientHeight;
      if (!(width > 0 && height > 0)) return null;
      try {
        const hit = await viewer.positionAndNormalFromPoint(
          (x * this.canvas.width) / width,
          (y * this.canvas.height) / height,
        );
        return hit ? { position: vector3(hit.position), normal: vector3(hit.normal), uv: null } : null;
      } catch (e) {
        if (!(isRelightError(e) && e.code === 'device-lost') || attempt >= 2) throw e;
      }
    }
  }

  /** With reveal="manual", takes the poster down (once a frame is drawn); model-viewer's dismissPoster(). */
  dismissPoster(): void {
    this.posterDismissed = true;
    this.posterShown = false;
    this.updatePosterLayer();
  }

  /** Puts the poster (slotted or ours) back up over the view until dismissPoster(); model-viewer's showPoster(). */
  showPoster(): void {
    this.posterShown = true;
    this.updatePosterLayer();
  }

  /**
   * model-viewer's queryHotspot(name): the hotspot's `position` and `normal` (scene units), its `canvasPosition` in
   * the current view (x, y in CSS pixels from the element's top left; z its view depth in world units, where
   * model-viewer's is a clip-space depth) and `facingCamera`; null for a name no child carries, or before a scene is
   * framed.
   */
  queryHotspot(name: string): RelightViewerHotspotData | null {
    const viewer = this.viewer;
    const width = this.canvas.width,
      height = this.canvas.height;
    const camera = viewer && width > 0 && height > 0 ? viewer.camera(width, height) : null;
    const data = this.hotspots.queryHotspot(name, camera, this.clientWidth);
    if (!data) return null;
    return {
      position: vector3(data.position),
      normal: vector3(data.normal),
      canvasPosition: vector3(data.canvasPosition),
      facingCamera: data.facingCamera,
    };
  }

  /**
   * model-viewer's updateHotspot({ name, position, normal }): rewrites the data-position / data-normal of the
   * hotspot's children ("x y z" in m, cm or mm) and places it again; a name no child carries changes nothing. Throws
   * a RelightError ('bad-attribute') for a vector that does not parse.
   */
  updateHotspot(config: HotspotUpdate): void {
    this.hotspots.updateHotspot(config);
  }

  // ---- lifecycle ----------------------------------------------------------------------------------------

  connectedCallback(): void {
    upgradeAttributeProperties(this);
    // A resize is seen in draw (the canvas size changes); coming into view draws only what changed meanwhile
    // (the canvas keeps its last frame).
    this.resize = new ResizeObserver(() => this.schedule());
    this.resize.observe(this);
    this.intersection = new IntersectionObserver(
      (entries) => {
        this.visible = entries.some((e) => e.isIntersecting);
        if (this.visible) {
          this.start();
          this.schedule();
        }
      },
      { rootMargin: '200px' },
    );
    this.intersection.observe(this);
    this.inViewObserver = new IntersectionObserver((entries) =>
      this.modelVisibility.setInView(entries.some((e) => e.isIntersecting)),
    );
    this.inViewObserver.observe(this);
    this.updateControls();
    this.updatePoster();
    this.hotspots.connect();
    this.tapRecentre = new TapRecentre(this.canvas, {
      enabled: () =>
        this.hasAttribute('camera-controls') && !this.hasAttribute('disable-tap') && !this.hasAttribute('disable-pan'),
      pick: async (x, y) => {
        const hit = await this.positionAndNormalFromPoint(x, y);
        return hit ? [hit.position.x, hit.position.y, hit.position.z] : null;
      },
      recentre: (point) => {
        this.viewer?.interacted();
        this.viewer?.recentre(point);
      },
    });
    this.connection = new AbortController();
    const motion = matchMedia('(prefers-reduced-motion: reduce)');
    motion.addEventListener('change', () => this.updateAutoRotate(), { signal: this.connection.signal });
    if (loadingOf(this.getAttribute('loading')) === 'eager') this.start();
  }

  disconnectedCallback(): void {
    this.resize?.disconnect();
    this.intersection?.disconnect();
    this.inViewObserver?.disconnect();
    this.modelVisibility.setInView(false);
    this.controls?.dispose();
    this.controls = null;
    this.hotspots.disconnect();
    this.prompt.cancel();
    this.scripted?.cancel('user-interaction');
    this.tapRecentre?.dispose();
    this.tapRecentre = null;
    this.connection?.abort();
    this.viewer?.dispose();
    this.started = false;
  }

  attributeChangedCallback(name: string, oldValue: string | null, value: string | null): void {
    if (oldValue === value) return;
    const option = OPTION_OF.get(name);
    if (option) {
      try {
        if (option === 'autoRotate') this.updateAutoRotate();
        else if (option === 'skyboxImage' || option === 'environmentImage') this.updateImages();
        else this.setOptions({ [option]: parseOption(option, value) });
      } catch (e) {
        this.showError(e);
      }
      return;
    }
    switch (name) {
      case 'src':
        if (this.started) this.loadSrc();
        break;
      case 'camera-controls':
        this.updateControls();
        break;
      case 'poster':
        this.updatePoster();
        break;
      case 'reveal':
        this.updatePosterLayer();
        break;
      case 'interaction-prompt':
      case 'interaction-prompt-threshold':
      case 'interaction-prompt-style':
        this.armPrompt();
        break;
      case 'alt':
        if (value === null) this.canvas.removeAttribute('aria-label');
        else this.canvas.setAttribute('aria-label', value);
        break;
    }
  }

  /** A number option's value in the view now, for its property (src/ui/element-properties.ts). */
  [OPTION_IN_USE](option: TextOption): unknown {
    return this.options[option] ?? DEFAULT_OPTIONS[option];
  }

  private setOptions(partial: Partial<ViewerOptions>): void {
    this.options = { ...this.options, ...partial };
    this.viewer?.setOptions(partial);
  }

  /** skybox-image and the lighting: the skybox lights the scene too unless environment-image is set (model-viewer). */
  private updateImages(): void {
    const skybox = pageUrlOrNull(this.getAttribute('skybox-image'));
    const skyboxImage = parseOption('skyboxImage', skybox);
    const lighting = parseOption(
      'environmentImage',
      lightingImage(pageUrlOrNull(this.getAttribute('environment-image')), skybox),
    );
    // Only a change names the lighting anew (which replaces bytes given to setEnvironment).
    const named = lighting !== (this.options.environmentImage ?? DEFAULT_OPTIONS.environmentImage);
    this.setOptions(named ? { skyboxImage, environmentImage: lighting } : { skyboxImage });
  }

  /** auto-rotate, off where the visitor asks for reduced motion. */
  private updateAutoRotate(): void {
    const autoRotate = this.hasAttribute('auto-rotate') && !matchMedia('(prefers-reduced-motion: reduce)').matches;
    this.setOptions({ autoRotate });
    this.schedule();
  }

  // ---- the viewer ---------------------------------------------------------------------------------------

  private ensureViewer(): Viewer {
    if (this.viewer) return this.viewer;
    const viewer = new Viewer({
      hdriBase: () => RelightViewerElement.hdriBase,
      streamingPreview: () => RelightViewerElement.streamingPreview,
    });
    viewer.setOptions(this.options);
    viewer.setDepthNeeded(this.hotspots.active || this.picked);
    viewer.on('invalidate', () => {
      // The whole scene is sorted and its first frame is yet to come (the next animation frame, if in view).
      if (!this.preloaded && viewer.sorted) {
        this.preloaded = true;
        this.dispatch('preload', { url: this.srcUrl() });
      }
      this.schedule();
    });
    viewer.on('state', ({ state }) => {
      if (state === 'loading') {
        if (!this.recovering) this.message.hidden = true;
        this.progressBar.hidden = false;
        this.progressBar.style.width = '0';
        this.loadProgress.reset();
        this.preloaded = false;
      } else if (state !== 'preview') {
        this.progressBar.hidden = true;
      }
      if (state === 'failed') this.updatePosterLayer();
      if (state === 'loading' || state === 'failed' || state === 'idle') this.modelVisibility.setDrawn(false);
    });
    let bytes: ViewerProgressDetail = { loadedBytes: 0, totalBytes: null, splats: 0 };
    viewer.on('progress', (p) => {
      bytes = p;
      const totalProgress = this.loadProgress.bytes(p.loadedBytes, p.totalBytes);
      this.progressBar.style.width = `${100 * totalProgress}%`;
      this.dispatch('progress', { ...p, totalProgress } satisfies RelightViewerProgressDetail);
    });
    // The last progress of a load says 1, whether it ended loaded or failed (as model-viewer's).
    const finishProgress = () => {
      if (this.loadProgress.current === 1) return;
      this.dispatch('progress', {
        ...bytes,
        totalProgress: this.loadProgress.done(),
      } satisfies RelightViewerProgressDetail);
    };
    viewer.on('preview', (p) => this.dispatch('preview', p satisfies RelightViewerPreviewDetail));
    viewer.on('load', (detail) => {
      if (this.recovering) this.message.hidden = true; // the scene is back on the new device
      this.recovering = false;
      finishProgress();
      this.dispatch('load', { url: this.srcUrl(), ...detail } satisfies RelightViewerLoadDetail);
      this.loadedAt = performance.now();
      this.armPrompt();
    });
    viewer.on('camera-change', (detail) => this.dispatch('camera-change', detail));
    viewer.on('environment-change', (detail) => {
      if (viewer.state === 'ready') this.message.hidden = true; // an earlier environment's error is over
      this.dispatch('environment-change', detail);
    });
    viewer.on('error', (detail) => {
      if (detail.fatal) this.recovering = false; // the view stopped: its message replaces "coming back"
      if (detail.fatal) finishProgress();
      this.onViewerError(detail);
    });
    viewer.on('render-suspect', (detail) => this.dispatch('render-suspect', detail));
    viewer.on('recovering', () => {
      this.context?.unconfigure(); // lets go of the old device's canvas textures
      this.context = null;
      this.recovering = true;
      // The canvas is empty until the first frame on the new device: the poster covers it meanwhile.
      this.frameDrawn = false;
      this.updatePosterLayer();
      this.modelVisibility.setDrawn(false);
      this.message.textContent = shopperMessage('device-lost', false);
      this.message.hidden = false;
    });
    this.viewer = viewer;
    return viewer;
  }

  /** First need (connected and eager, or near the viewport): device, worker, then the scene. */
  private start(): void {
    if (this.started || !this.isConnected) return;
    this.started = true;
    this.loadSrc();
  }

  /** The src resolved against the page, as model-viewer's events give it. */
  private srcUrl(): string {
    return new URL(this.getAttribute('src') ?? '', document.baseURI).href;
  }

  private loadSrc(): void {
    const viewer = this.ensureViewer();
    this.progressBar.style.width = '0'; // also when one load replaces another still in flight
    // An absent or empty src shows nothing (as on model-viewer); failures arrive as `error` events.
    const src = this.getAttribute('src');
    viewer.load(src ? pageUrl(src) : null).catch(() => undefined);
  }

  /** The canvas's WebGPU context on the viewer's device (configured again after a device loss). */
  private canvasContext(): GPUCanvasContext | null {
    const gpu = this.viewer?.device;
    if (!gpu) return null;
    if (this.context && this.contextDevice === gpu.device) return this.context;
    const context = this.canvas.getContext('webgpu');
    if (!context) {
      this.viewer!.abort(new RelightError('webgpu-unavailable', 'the canvas gave no WebGPU context'));
      return null;
    }
    // COPY_SRC: the viewer reads a few pixels of one frame per scene back (render-suspect, src/viewer/render-suspect.ts).
    context.configure({
      device: gpu.device,
      format: gpu.format,
      alphaMode: 'premultiplied',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    this.context = context;
    this.contextDevice = gpu.device;
    return context;
  }

  // ---- camera input -------------------------------------------------------------------------------------

  private updateControls(): void {
    const on = this.hasAttribute('camera-controls');
    // With controls the canvas is operated, not looked at: role=application lets screen readers pass the arrow
    // keys through (model-viewer #443, #5024), and the description says what they do.
    this.canvas.setAttribute('role', on ? 'application' : 'img');
    if (on) this.canvas.setAttribute('aria-describedby', this.controlsHelp.id);
    else this.canvas.removeAttribute('aria-describedby');
    if (on && !this.controls) {
      this.controls = new OrbitControls(this.canvas, {
        orbit: (dt, dp, direct) => this.viewer?.moveOrbit({ theta: dt, phi: dp }, direct),
        zoom: (f, direct) => this.viewer?.moveOrbit({ radiusFactor: f }, direct),
        pan: (dx, dy) => this.viewer?.pan(dx, dy, this.clientHeight),
        interacted: () => {
          this.scripted?.cancel('user-interaction');
          this.prompt.dismiss();
          this.viewer?.interacted();
        },
        canZoom: () => !(this.viewer?.options.disableZoom ?? this.options.disableZoom ?? false),
        keyMoved: () => this.announceView(),
      });
    } else if (!on && this.controls) {
      this.controls.dispose();
      this.controls = null;
    }
    this.armPrompt();
  }

  /** Shows the interaction prompt after its threshold, once a scene is on screen with camera-controls (not 'none'). */
  private armPrompt(): void {
    if (!this.hasAttribute('camera-controls') || this.viewer?.state !== 'ready' || !this.isConnected) {
      this.prompt.cancel();
      return;
    }
    try {
      const mode = parseInteractionPrompt(this.getAttribute('interaction-prompt'));
      const threshold = parseInteractionPromptThreshold(this.getAttribute('interaction-prompt-threshold'));
      const style = parseInteractionPromptStyle(this.getAttribute('interaction-prompt-style'));
      this.prompt.arm(mode, Math.max(0, this.loadedAt + threshold - performance.now()), style);
    } catch (e) {
      this.prompt.cancel();
      this.showError(e);
    }
  }

  /** Names the view the camera is headed for in the live region. */
  private announceView(): void {
    const goal = this.viewer?.cameraGoal;
    if (goal) this.viewAnnouncer.textContent = describeView(goal.theta, goal.phi);
  }

  // ---- frames -------------------------------------------------------------------------------------------

  /** Asks for an animation frame, which draws only if something changed. */
  private schedule(): void {
    if (this.frameRequested || !this.isConnected) return;
    this.frameRequested = true;
    requestAnimationFrame((t) => {
      this.frameRequested = false;
      this.draw(t, false);
    });
  }

  /**
   * Draws if something changed (or `force`) and the element is on screen; keeps animating while auto-rotating.
   * Returns whether a frame was drawn.
   */
  private draw(time: number, force: boolean): boolean {
    const viewer = this.viewer;
    const previousFrame = this.lastAnimationFrame;
    this.lastAnimationFrame = null;
    if (!viewer || (!this.visible && !force)) return false;
    const dpr = Math.min(MAX_PIXEL_RATIO, globalThis.devicePixelRatio || 1);
    const target = RelightViewerElement.renderScaleTargetMs;
    if (Number.isFinite(target) && target > 0) this.renderScale.setTargetFrameMs(target);
    // The interval since the last animation frame is the last frame's time (only between two drawn frames in a row).
    const change =
      this.renderScale.setMinimumScale(RelightViewerElement.minimumRenderScale) ??
      (previousFrame !== null && !force ? this.renderScale.sample(time - previousFrame) : null);
    // The measured scale while the view moves; a still (the motion over) at full resolution, as on model-viewer. A
    // forced draw (renderFrame, toBlob) keeps the size on screen rather than resizing twice.
    const animating = viewer.animating;
    const renderScale = animating ? (force ? this.renderedScale : this.renderScale.scale) : 1;
    const width = Math.max(1, Math.round(this.clientWidth * dpr * renderScale)),
      height = Math.max(1, Math.round(this.clientHeight * dpr * renderScale));
    if (renderScale !== this.renderedScale) {
      this.renderedScale = renderScale;
      const reason = !animating ? 'settled' : change ? change.reason : 'animating';
      this.dispatchRenderScale(reason, dpr, width, height);
    }
    const resized = this.canvas.width !== width || this.canvas.height !== height;
    let drew = false;
    try {
      viewer.setViewSize(width, height);
      if (viewer.tick(time, force || resized)) {
        const context = this.canvasContext();
        if (!context) return false;
        if (resized) {
          this.canvas.width = width;
          this.canvas.height = height;
        }
        if (viewer.render(context.getCurrentTexture())) {
          drew = true;
          this.frameDrawn = true;
          this.updatePosterLayer();
          this.placeHotspots(true);
          if (viewer.animating && !force) this.lastAnimationFrame = time;
          this.modelVisibility.setDrawn(true);
        }
      }
    } catch (e) {
      // Nothing from an animation frame may reach the page uncaught: it stops the view, told as any failure.
      viewer.abort(isRelightError(e) ? e : new RelightError('internal', e instanceof Error ? e.message : String(e)));
      return false;
    }
    if (viewer.animating && this.visible) this.schedule();
    return drew;
  }

  private dispatchRenderScale(
    reason: RelightViewerRenderScaleReason,
    dpr: number,
    pixelWidth: number,
    pixelHeight: number,
  ): void {
    const scale = this.renderedScale;
    this.dispatch('render-scale', {
      reason,
      scale,
      pixelRatio: dpr * scale,
      reportedDpr: globalThis.devicePixelRatio || 1,
      renderedDpr: dpr * scale,
      minimumDpr: dpr * this.renderScale.minimumScale,
      pixelWidth,
      pixelHeight,
    } satisfies RelightViewerRenderScaleDetail);
  }

  // ---- failure ------------------------------------------------------------------------------------------

  private updatePoster(): void {
    const url = this.getAttribute('poster');
    if (url) this.posterImage.src = url;
    else this.posterImage.removeAttribute('src');
    this.posterImage.hidden = !url;
    this.updatePosterLayer();
  }

  /** The poster (slotted or ours) is up until a frame is drawn and revealed (reveal="manual": dismissPoster), and when the view fails. */
  private updatePosterLayer(): void {
    const revealed = (this.getAttribute('reveal') !== 'manual' || this.posterDismissed) && !this.posterShown;
    this.posterLayer.hidden = this.viewer?.state !== 'failed' && this.frameDrawn && revealed;
  }

  // ---- hotspots -----------------------------------------------------------------------------------------

  /** Hotspots came or went, or their data changed: the G-buffer keeps depth while any exist; place them now. */
  private hotspotsChanged(): void {
    this.viewer?.setDepthNeeded(this.hotspots.active || this.picked);
    this.placeHotspots(true);
  }

  /** Places the hotspots for the frame on the canvas; `drew`: a new frame is there to read occlusion from. */
  private placeHotspots(drew: boolean): void {
    const viewer = this.viewer;
    if (!viewer || !this.frameDrawn) return;
    this.hotspots.place(viewer, viewer.camera(this.canvas.width, this.canvas.height), this.clientWidth, drew);
  }

  /** An error the element itself met (a bad attribute, no canvas context): told as the viewer's are. */
  private showError(e: unknown): void {
    const error = isRelightError(e) ? e : new RelightError('internal', e instanceof Error ? e.message : String(e));
    this.onViewerError({ code: error.code, message: error.message, fatal: false });
  }

  private onViewerError(detail: ViewerErrorDetail): void {
    const words = shopperMessage(detail.code, detail.fatal);
    if (words !== null) {
      this.message.textContent = words;
      this.message.hidden = false;
    }
    const type = errorType(detail.code, detail.fatal);
    this.dispatch('error', { type, code: detail.code, message: detail.message } satisfies RelightViewerErrorDetail);
  }

  private dispatch(type: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}

/** A point or direction as positionAndNormalFromPoint returns it: model-viewer's Vector3D. */
export interface RelightViewerVector3 {
  readonly x: number;
  readonly y: number;
  readonly z: number;
  toString(): string;
}

/** queryHotspot's result: model-viewer's HotspotData. */
export interface RelightViewerHotspotData {
  readonly position: RelightViewerVector3;
  readonly normal: RelightViewerVector3;
  readonly canvasPosition: RelightViewerVector3;
  readonly facingCamera: boolean;
}

/** positionAndNormalFromPoint's result: model-viewer's shape (a splat has no texture coordinates: uv is null). */
export interface RelightViewerSurfacePoint {
  readonly position: RelightViewerVector3;
  readonly normal: RelightViewerVector3;
  readonly uv: null;
}

function vector3([x, y, z]: readonly [number, number, number]): RelightViewerVector3 {
  return { x, y, z, toString: () => `${x}m ${y}m ${z}m` };
}

/** A wrapper holding a named slot whose fallback content is `fallback`. */
function slotWith(name: string, fallback: HTMLElement): HTMLDivElement {
  const wrapper = document.createElement('div');
  const slot = document.createElement('slot');
  slot.name = name;
  slot.append(fallback);
  wrapper.append(slot);
  return wrapper;
}

/** The canvas's image as a Blob, or null where the browser made none. */
function canvasBlob(canvas: HTMLCanvasElement, mimeType: string, quality: number | undefined): Promise<Blob | null> {
  return new Promise((resolve) => canvas.toBlob(resolve, mimeType, quality));
}

function loadingOf(value: string | null): 'eager' | 'lazy' | 'auto' {
  return value === 'eager' || value === 'lazy' ? value : 'auto';
}

defineAttributeProperties(RelightViewerElement.prototype);

/** Registers the element as `<relight-viewer>` (once; a second call is a no-op). */
export function defineRelightViewer(name = 'relight-viewer'): void {
  if (!customElements.get(name)) customElements.define(name, RelightViewerElement);
}

declare global {
  interface HTMLElementTagNameMap {
    'relight-viewer': RelightViewerElement;
  }
}

/**
 * One constructed style sheet for every element on the page: a page's Content-Security-Policy need not allow
 * 'unsafe-inline' styles (constructed sheets are not inline), and twelve viewers share one parsed sheet. Browsers
 * without constructed sheets get a <style> element.
 */
let elementSheet: CSSStyleSheet | null = null;
function adoptElementStyle(root: ShadowRoot): void {
  const css = STYLE + INTERACTION_PROMPT_STYLE + FINGER_STYLE;
  if ('adoptedStyleSheets' in root && typeof CSSStyleSheet === 'function' && 'replaceSync' in CSSStyleSheet.prototype) {
    if (!elementSheet) {
      elementSheet = new CSSStyleSheet();
      elementSheet.replaceSync(css);
    }
    root.adoptedStyleSheets = [elementSheet];
    return;
  }
  const style = document.createElement('style');
  style.textContent = css;
  root.append(style);
}
