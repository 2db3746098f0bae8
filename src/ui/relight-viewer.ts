import {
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
  type ViewerOptions,
  DEFAULT_OPTIONS,
  lightingImage,
} from '../viewer/index.ts';
import { OrbitControls } from './orbit-controls.ts';
import { OBSERVED_ATTRIBUTES } from './element-attributes.ts';
import { BUNDLED_HDRI_BASE } from './bundled-assets.ts';

/**
 * `<relight-viewer>`: a Ref-Gaussian (relit) or 3DGS/2DGS (captured colour) splat scene on a product page, in the
 * manner of `<model-viewer>`. The element is the DOM and the lifecycle; the view itself is a Viewer
 * (src/viewer/viewer.ts), whose options (src/viewer/options.ts) are the attributes, parsed once when they change:
 * environment-image, environment-rotation (deg), exposure (linear), tone-mapping, background, mode, debug-view,
 * gbuffer, up-axis, camera-orbit, camera-target, field-of-view, min-camera-orbit, max-camera-orbit, auto-rotate;
 * plus src, camera-controls, loading (eager | lazy | auto), poster and alt. Events: load, progress, preview,
 * environment-change, camera-change, error ({ code, message }). The page never sees an uncaught error: every
 * failure lands in `error` and the element's message, over the poster.
 */
export interface RelightViewerErrorDetail {
  readonly code: RelightErrorCode;
  readonly message: string;
}

export type {
  ViewerProgressDetail as RelightViewerProgressDetail,
  ViewerLoadDetail as RelightViewerLoadDetail,
} from '../viewer/index.ts';

/** The first frame drawn from the splats read so far, while the file still streams in. */
export interface RelightViewerPreviewDetail {
  readonly splats: number;
}

/** The element's events (load, progress and error replace the HTMLElement ones of those names). */
export interface RelightViewerEventMap extends Omit<HTMLElementEventMap, 'load' | 'progress' | 'error'> {
  load: CustomEvent<import('../viewer/index.ts').ViewerLoadDetail>;
  progress: CustomEvent<import('../viewer/index.ts').ViewerProgressDetail>;
  preview: CustomEvent<RelightViewerPreviewDetail>;
  error: CustomEvent<RelightViewerErrorDetail>;
  'environment-change': CustomEvent<{ readonly key: string; readonly quality: 'preview' | 'final' }>;
  'camera-change': CustomEvent<{ readonly source: 'user-interaction' | 'none' }>;
}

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
`;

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

  private readonly root: ShadowRoot;
  private readonly canvas: HTMLCanvasElement;
  private readonly poster: HTMLImageElement;
  private readonly message: HTMLParagraphElement;
  private readonly progressBar: HTMLDivElement;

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
  /** Aborted on disconnect: removes the listeners added on connect. */
  private connection: AbortController | null = null;

  constructor() {
    super();
    this.root = this.attachShadow({ mode: 'open' });
    const style = document.createElement('style');
    style.textContent = STYLE;
    this.canvas = document.createElement('canvas');
    this.canvas.setAttribute('part', 'canvas');
    this.canvas.setAttribute('role', 'img');
    this.canvas.tabIndex = 0;
    this.poster = document.createElement('img');
    this.poster.className = 'poster';
    this.poster.setAttribute('part', 'poster');
    this.poster.alt = '';
    this.poster.hidden = true;
    this.message = document.createElement('p');
    this.message.className = 'message';
    this.message.setAttribute('part', 'message');
    this.message.setAttribute('role', 'status');
    this.message.hidden = true;
    this.progressBar = document.createElement('div');
    this.progressBar.className = 'progress';
    this.progressBar.setAttribute('part', 'progress-bar');
    this.progressBar.hidden = true;
    this.root.append(style, this.canvas, this.poster, this.progressBar, this.message);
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
      this.options = { ...this.options, environmentImage: parseOption('environmentImage', source, 'environment') };
    }
    await this.ensureViewer().setEnvironment(source);
  }

  /** The current orbit (θ, φ in radians, distance in world units) and its model-viewer spelling. */
  getCameraOrbit(): Orbit & { toString(): string } {
    return this.ensureViewer().getCameraOrbit();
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

  /** A PNG (or `type`) of a freshly rendered frame. */
  async toBlob(type = 'image/png', quality?: number): Promise<Blob> {
    await this.renderFrame();
    // The canvas keeps its last frame only until the next task; render and read in one go.
    this.draw(performance.now(), true);
    return new Promise((resolve, reject) =>
      this.canvas.toBlob(
        (b) => (b ? resolve(b) : reject(new RelightError('internal', 'toBlob produced nothing'))),
        type,
        quality,
      ),
    );
  }

  // ---- lifecycle ----------------------------------------------------------------------------------------

  connectedCallback(): void {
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
    this.updateControls();
    this.updatePoster();
    this.connection = new AbortController();
    const motion = matchMedia('(prefers-reduced-motion: reduce)');
    motion.addEventListener('change', () => this.updateAutoRotate(), { signal: this.connection.signal });
    if (loadingOf(this.getAttribute('loading')) === 'eager') this.start();
  }

  disconnectedCallback(): void {
    this.resize?.disconnect();
    this.intersection?.disconnect();
    this.controls?.dispose();
    this.controls = null;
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
      case 'alt':
        if (value === null) this.canvas.removeAttribute('aria-label');
        else this.canvas.setAttribute('aria-label', value);
        break;
    }
  }

  private setOptions(partial: Partial<ViewerOptions>): void {
    this.options = { ...this.options, ...partial };
    this.viewer?.setOptions(partial);
  }

  /** skybox-image and the lighting: the skybox lights the scene too unless environment-image is set (model-viewer). */
  private updateImages(): void {
    const skybox = this.getAttribute('skybox-image');
    const skyboxImage = parseOption('skyboxImage', skybox);
    const lighting = parseOption('environmentImage', lightingImage(this.getAttribute('environment-image'), skybox));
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
    viewer.on('invalidate', () => this.schedule());
    viewer.on('state', ({ state }) => {
      if (state === 'loading') {
        if (!this.recovering) this.message.hidden = true;
        this.progressBar.hidden = false;
        this.progressBar.style.width = '0';
      } else if (state !== 'preview') {
        this.progressBar.hidden = true;
      }
      if (state === 'failed' && this.getAttribute('poster')) this.poster.hidden = false;
    });
    viewer.on('progress', (p) => {
      if (p.totalBytes) this.progressBar.style.width = `${(100 * p.loadedBytes) / p.totalBytes}%`;
      this.dispatch('progress', p);
    });
    viewer.on('preview', (p) => this.dispatch('preview', p satisfies RelightViewerPreviewDetail));
    viewer.on('load', (detail) => {
      if (this.recovering) this.message.hidden = true; // the scene is back on the new device
      this.recovering = false;
      this.dispatch('load', detail);
    });
    viewer.on('camera-change', (detail) => this.dispatch('camera-change', detail));
    viewer.on('environment-change', (detail) => {
      if (viewer.state === 'ready') this.message.hidden = true; // an earlier environment's error is over
      this.dispatch('environment-change', detail);
    });
    viewer.on('error', (detail) => this.onViewerError(detail));
    viewer.on('recovering', () => {
      this.context = null;
      this.recovering = true;
      this.message.textContent = 'The graphics device was reset; reloading the 3D view…';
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

  private loadSrc(): void {
    const viewer = this.ensureViewer();
    this.progressBar.style.width = '0'; // also when one load replaces another still in flight
    // An absent or empty src shows nothing (as on model-viewer); failures arrive as `error` events.
    viewer.load(this.getAttribute('src') || null).catch(() => undefined);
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
    context.configure({ device: gpu.device, format: gpu.format, alphaMode: 'premultiplied' });
    this.context = context;
    this.contextDevice = gpu.device;
    return context;
  }

  // ---- camera input -------------------------------------------------------------------------------------

  private updateControls(): void {
    const on = this.hasAttribute('camera-controls');
    if (on && !this.controls) {
      this.controls = new OrbitControls(this.canvas, {
        orbit: (dt, dp) => this.viewer?.moveOrbit({ theta: dt, phi: dp }),
        zoom: (f) => this.viewer?.moveOrbit({ radiusFactor: f }),
        pan: (dx, dy) => this.viewer?.pan(dx, dy, this.clientHeight),
        interacted: () => this.viewer?.interacted(),
      });
    } else if (!on && this.controls) {
      this.controls.dispose();
      this.controls = null;
    }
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

  /** Draws if something changed (or `force`) and the element is on screen; keeps animating while auto-rotating. */
  private draw(time: number, force: boolean): void {
    const viewer = this.viewer;
    if (!viewer || (!this.visible && !force)) return;
    const dpr = Math.min(MAX_PIXEL_RATIO, globalThis.devicePixelRatio || 1);
    const width = Math.max(1, Math.round(this.clientWidth * dpr)),
      height = Math.max(1, Math.round(this.clientHeight * dpr));
    const resized = this.canvas.width !== width || this.canvas.height !== height;
    try {
      if (viewer.tick(time, force || resized)) {
        const context = this.canvasContext();
        if (!context) return;
        if (resized) {
          this.canvas.width = width;
          this.canvas.height = height;
        }
        if (viewer.render(context.getCurrentTexture())) this.poster.hidden = true;
      }
    } catch (e) {
      // Nothing from an animation frame may reach the page uncaught: it stops the view, told as any failure.
      viewer.abort(isRelightError(e) ? e : new RelightError('internal', e instanceof Error ? e.message : String(e)));
      return;
    }
    if (viewer.animating && this.visible) this.schedule();
  }

  // ---- failure ------------------------------------------------------------------------------------------

  private updatePoster(): void {
    const url = this.getAttribute('poster');
    if (url) {
      this.poster.src = url;
      this.poster.hidden = this.viewer?.state === 'ready' && this.viewer.drawable;
    } else {
      this.poster.removeAttribute('src');
      this.poster.hidden = true;
    }
  }

  /** An error the element itself met (a bad attribute, no canvas context): told as the viewer's are. */
  private showError(e: unknown): void {
    const error = isRelightError(e) ? e : new RelightError('internal', e instanceof Error ? e.message : String(e));
    this.onViewerError({ code: error.code, message: error.message, fatal: false });
  }

  private onViewerError(detail: ViewerErrorDetail): void {
    this.message.textContent = userMessage(detail.code, detail.message);
    this.message.hidden = false;
    this.dispatch('error', { code: detail.code, message: detail.message } satisfies RelightViewerErrorDetail);
  }

  private dispatch(type: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}

function loadingOf(value: string | null): 'eager' | 'lazy' | 'auto' {
  return value === 'eager' || value === 'lazy' ? value : 'auto';
}

/** A short sentence for the page's visitors; the code and the technical message go to the `error` event. */
function userMessage(code: RelightErrorCode, message: string): string {
  switch (code) {
    case 'webgpu-unavailable':
      return 'This 3D view needs WebGPU, which this browser does not offer.';
    case 'device-lost':
      return 'The graphics device stopped; reload the page to see the 3D view.';
    case 'fetch-failed':
      return 'The 3D file could not be loaded.';
    case 'bad-attribute':
      return `Setting ignored: ${message}`;
    default:
      return /^(ply|rgbe|format|archive)-/.test(code)
        ? `The file could not be read (${code}).`
        : `The 3D view failed (${code}).`;
  }
}

/** Registers the element as `<relight-viewer>` (once; a second call is a no-op). */
export function defineRelightViewer(name = 'relight-viewer'): void {
  if (!customElements.get(name)) customElements.define(name, RelightViewerElement);
}

declare global {
  interface HTMLElementTagNameMap {
    'relight-viewer': RelightViewerElement;
  }
}
