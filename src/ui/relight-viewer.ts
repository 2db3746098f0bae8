import { RelightError, isRelightError, type RelightErrorCode } from '../errors.ts';
import { SplatLoader, startLoaderWorker, type LoadResult } from '../loader/splat-loader.ts';
import { SortScheduler } from '../loader/sort-scheduler.ts';
import type { UpAxis } from '../format/up-axis.ts';
import { cameraMatrices, type PinholeCamera } from '../render/camera.ts';
import { SURFEL_NEAR } from '../render/gbuffer-pass.ts';
import type { GBufferLayoutChoice } from '../render/gbuffer-choice.ts';
import type { Background, DebugView } from '../render/shade-pass.ts';
import { checkMaterialOverride, type MaterialOverride } from '../render/shade-uniform.ts';
import type { ToneMap } from '../render/tonemap.ts';
import type { ShadingMode } from '../ibl/environment.ts';
import { SceneView } from '../viewer/scene-view.ts';
import type { CacheHandle } from '../viewer/resource-cache.ts';
import {
  buildEnvironment, decodeEnvironment, environmentKey, resolveEnvironmentUrl, sourceId,
  type BuiltEnvironment, type EnvironmentNeed, type EnvironmentSource,
} from '../viewer/environment-source.ts';
import {
  DEFAULT_ORBIT, clampOrbit, defaultLimits, formatOrbit, framingOf, orbitCamera, parseFieldOfView,
  parseOrbit, parseTarget, resolveOrbit, type Framing, type Orbit, type OrbitLimits, type Vec3,
} from '../viewer/camera-orbit.ts';
import { onGpuLost, sharedGpu, type SharedGpu } from './gpu-device.ts';
import { OrbitControls } from './orbit-controls.ts';
import { parseBackground, parseDebugView, parseGBufferLayout, parseLoading, parseMode, parseNumber, parseToneMap, parseUpAxis } from './attributes.ts';

/**
 * `<relight-viewer>`: a Ref-Gaussian (relit) or 3DGS/2DGS (captured colour) splat scene on a product page, in the
 * manner of `<model-viewer>`. Attributes: src, environment-image (URL or bundled name), environment-rotation (deg),
 * exposure (linear, 1 = as captured), tone-mapping (neutral | aces), background (environment | colour | transparent),
 * mode (studio | reference), debug-view, gbuffer (auto | precise | compact: 24 or 16 B per pixel, see
 * src/render/gbuffer-pass.ts; auto, the default, is compact where the scene and view allow: gbuffer-choice.ts), up-axis
 * (auto | y | -y | z), camera-orbit, camera-target, field-of-view, min-camera-orbit, max-camera-orbit, camera-controls,
 * auto-rotate, loading (eager | lazy | auto), poster, alt. Events: load, progress ({ loadedBytes, totalBytes }),
 * environment-change, camera-change, error ({ code, message }). The page never sees an uncaught error: every failure
 * lands in `error` and the element's message, over the poster.
 */
export interface RelightViewerErrorDetail {
  readonly code: RelightErrorCode;
  readonly message: string;
}

export interface RelightViewerProgressDetail {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  /** Splats decoded so far (a PLY counts as it streams; the other formats once decoded). */
  readonly splats: number;
}

/** The first frame drawn from the splats read so far, while the file still streams in. */
export interface RelightViewerPreviewDetail {
  readonly splats: number;
}

export interface RelightViewerLoadDetail {
  readonly splats: number;
  readonly kind: string;
  /** The file's container, detected from its bytes (ply, compressed-ply, spz, splat, sog, gltf). */
  readonly format: string;
  /** The up axis drawn with ('auto' resolved), and whether the format defined it or it was guessed. */
  readonly upAxis: UpAxis;
  readonly upAxisSource: 'format' | 'guess';
}

/** The element's events (load, progress and error replace the HTMLElement ones of those names). */
export interface RelightViewerEventMap extends Omit<HTMLElementEventMap, 'load' | 'progress' | 'error'> {
  load: CustomEvent<RelightViewerLoadDetail>;
  progress: CustomEvent<RelightViewerProgressDetail>;
  preview: CustomEvent<RelightViewerPreviewDetail>;
  error: CustomEvent<RelightViewerErrorDetail>;
  'environment-change': CustomEvent<{ readonly key: string }>;
  'camera-change': CustomEvent<{ readonly source: 'user-interaction' | 'none' }>;
}

const OBSERVED = [
  'src', 'environment-image', 'environment-rotation', 'exposure', 'tone-mapping', 'background', 'mode', 'debug-view', 'gbuffer', 'up-axis',
  'camera-orbit', 'camera-target', 'field-of-view', 'min-camera-orbit', 'max-camera-orbit', 'camera-controls', 'auto-rotate',
  'loading', 'poster', 'alt',
] as const;

/** Degrees per second of auto-rotate, and the pause after an interaction (model-viewer's defaults). */
const AUTO_ROTATE_DEG_PER_S = 30;
const AUTO_ROTATE_DELAY_MS = 3000;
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

/** 'preview': drawing the splats read so far while the file streams in. */
type State = 'idle' | 'loading' | 'preview' | 'ready' | 'failed';

export class RelightViewerElement extends HTMLElement {
  static readonly observedAttributes = OBSERVED;
  /** Where bundled environment names resolve (`${hdriBase}${name}.hdr`), relative to the document. */
  static hdriBase = 'hdri/';
  /**
   * Draw the splats read so far while a PLY streams in (each preview costs a copy, an upload and a sort of what has
   * arrived); false shows the scene only once it is whole.
   */
  static streamingPreview = true;

  private readonly root: ShadowRoot;
  private readonly canvas: HTMLCanvasElement;
  private readonly poster: HTMLImageElement;
  private readonly message: HTMLParagraphElement;
  private readonly progressBar: HTMLDivElement;

  private gpu: SharedGpu | null = null;
  private context: GPUCanvasContext | null = null;
  private loader: SplatLoader | null = null;
  private scheduler: SortScheduler | null = null;
  private view: SceneView | null = null;
  private framing: Framing | null = null;
  private sceneUp: UpAxis = 'y';
  private environment: CacheHandle<BuiltEnvironment> | null = null;
  private environmentBytes: Uint8Array | null = null;
  private wantedEnvironment: { key: string; source: EnvironmentSource; need: EnvironmentNeed } | null = null;
  private environmentLoop: Promise<void> | null = null;
  private orbit: Orbit | null = null;
  private target: Vec3 | null = null;
  private override: MaterialOverride | null = null;
  private controls: OrbitControls | null = null;
  private resize: ResizeObserver | null = null;
  private intersection: IntersectionObserver | null = null;
  private visible = false;
  private started = false;
  private state: State = 'idle';
  private srcRequest = 0;
  private frameRequested = false;
  private dirty = true;
  private lastTime = 0;
  private lastInteraction = -Infinity;
  /** Whether this load's first preview frame has been announced. */
  private previewShown = false;
  /** When this load first framed a scene (null before): later scenes keep a camera the visitor moved since. */
  private framedAt: number | null = null;
  private stopLost: (() => void) | null = null;
  /** Aborted on disconnect: removes the listeners added on connect. */
  private connection: AbortController | null = null;
  private recoveries = 0;
  private readyWaiters: { resolve: () => void; reject: (e: RelightError) => void }[] = [];
  private lastFrameMs = 0;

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

  override addEventListener<K extends keyof RelightViewerEventMap>(type: K, listener: (this: RelightViewerElement, ev: RelightViewerEventMap[K]) => unknown, options?: boolean | AddEventListenerOptions): void;
  override addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  override addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void {
    super.addEventListener(type, listener, options);
  }

  /**
   * Resolves once the current src can be drawn: the scene is on the GPU, sorted, and (when it needs one) its
   * environment is built; rejects with the RelightError that stopped it. Off-screen viewers get ready too; they
   * draw when they come into view (or on renderFrame).
   */
  get ready(): Promise<void> {
    if (this.state === 'ready' && this.view?.ready && !this.wantedEnvironment) return Promise.resolve();
    return new Promise((resolve, reject) => this.readyWaiters.push({ resolve, reject }));
  }

  private checkReady(): void {
    if (this.state === 'ready' && this.view?.ready && !this.wantedEnvironment) for (const w of this.readyWaiters.splice(0)) w.resolve();
  }

  /** "Use trained material" off: uniform reflectance and roughness for every splat (null = trained). */
  get materialOverride(): MaterialOverride | null {
    return this.override;
  }

  set materialOverride(value: MaterialOverride | null) {
    if (value) checkMaterialOverride(value);
    this.override = value ? { reflectance: value.reflectance, roughness: value.roughness } : null;
    this.invalidate();
  }

  /** The time the last frame took to record and submit on the CPU, ms (the GPU time needs timestamp queries). */
  get frameTimeMs(): number {
    return this.lastFrameMs;
  }

  /** Switches the environment to a URL, a bundled name, or the bytes of an .hdr; resolves once it is on screen. */
  async setEnvironment(source: string | Uint8Array | ArrayBuffer): Promise<void> {
    if (typeof source === 'string') {
      this.environmentBytes = null;
      if (this.getAttribute('environment-image') !== source) this.setAttribute('environment-image', source);
      else this.requestEnvironment();
    } else {
      this.environmentBytes = source instanceof Uint8Array ? source : new Uint8Array(source);
      this.requestEnvironment();
    }
    await this.environmentSettled();
  }

  /** The current orbit (θ, φ in radians, distance in world units) and its model-viewer spelling. */
  getCameraOrbit(): Orbit & { toString(): string } {
    const o = this.orbit ?? { theta: 0, phi: (75 * Math.PI) / 180, radius: 1 };
    return { ...o, toString: () => formatOrbit(o) };
  }

  /**
   * Draws a frame now, whatever changed, once the scene, its sort and the environment are in (for screenshots);
   * resolves when the GPU has finished it. Rejects if the viewer failed.
   */
  async renderFrame(): Promise<void> {
    this.start();
    await this.ready;
    await this.environmentSettled();
    this.dirty = true;
    this.draw(performance.now(), true);
    await this.gpu?.device.queue.onSubmittedWorkDone();
  }

  /** A PNG (or `type`) of a freshly rendered frame. */
  async toBlob(type = 'image/png', quality?: number): Promise<Blob> {
    await this.renderFrame();
    // The canvas keeps its last frame only until the next task; render and read in one go.
    this.dirty = true;
    this.draw(performance.now(), true);
    return new Promise((resolve, reject) => this.canvas.toBlob((b) => (b ? resolve(b) : reject(new RelightError('internal', 'toBlob produced nothing'))), type, quality));
  }

  // ---- lifecycle ----------------------------------------------------------------------------------------

  connectedCallback(): void {
    // A resize is seen in draw (the canvas size changes); coming into view draws only what changed meanwhile
    // (the canvas keeps its last frame).
    this.resize = new ResizeObserver(() => this.schedule());
    this.resize.observe(this);
    this.intersection = new IntersectionObserver((entries) => {
      this.visible = entries.some((e) => e.isIntersecting);
      if (this.visible) {
        this.start();
        this.schedule();
      }
    }, { rootMargin: '200px' });
    this.intersection.observe(this);
    this.updateControls();
    this.updatePoster();
    this.stopLost = onGpuLost((reason) => void this.deviceLost(reason));
    if (parseLoadingSafe(this.getAttribute('loading')) === 'eager') this.start();
    this.connection = new AbortController();
    matchMedia('(prefers-reduced-motion: reduce)').addEventListener('change', () => this.invalidate(), { signal: this.connection.signal });
  }

  disconnectedCallback(): void {
    this.resize?.disconnect();
    this.intersection?.disconnect();
    this.controls?.dispose();
    this.controls = null;
    this.stopLost?.();
    this.connection?.abort();
    this.teardownScene();
    this.loader?.dispose();
    this.loader = null;
    this.started = false;
    this.state = 'idle';
  }

  attributeChangedCallback(name: (typeof OBSERVED)[number], oldValue: string | null, value: string | null): void {
    if (oldValue === value) return;
    try {
      switch (name) {
        case 'src':
          if (this.started) void this.loadScene();
          break;
        case 'environment-image':
          this.environmentBytes = null;
          this.requestEnvironment();
          break;
        case 'mode':
        case 'background':
          this.readSettings();
          this.requestEnvironment();
          this.invalidate();
          break;
        case 'camera-orbit':
        case 'camera-target':
        case 'field-of-view':
        case 'min-camera-orbit':
        case 'max-camera-orbit':
        case 'up-axis':
          this.resetCamera();
          this.dispatch('camera-change', { source: 'none' });
          break;
        case 'camera-controls':
          this.updateControls();
          break;
        case 'gbuffer':
          this.view?.setGBufferLayout(this.settings().gbuffer);
          this.invalidate();
          break;
        case 'poster':
          this.updatePoster();
          break;
        case 'alt':
          if (value === null) this.canvas.removeAttribute('aria-label');
          else this.canvas.setAttribute('aria-label', value);
          break;
        default:
          this.readSettings();
          this.invalidate();
      }
    } catch (e) {
      this.fail(e);
    }
  }

  // ---- loading ------------------------------------------------------------------------------------------

  /** First need (connected and eager, or near the viewport): device, worker, then the scene. */
  private start(): void {
    if (this.started || !this.isConnected) return;
    this.started = true;
    void this.loadScene();
  }

  private async loadScene(): Promise<void> {
    const request = ++this.srcRequest;
    this.teardownScene();
    const src = this.getAttribute('src');
    if (!src) {
      this.state = 'idle';
      return;
    }
    this.state = 'loading';
    this.previewShown = false;
    this.framedAt = null;
    this.message.hidden = true;
    try {
      await this.ensureGpu();
      this.loader ??= new SplatLoader(startLoaderWorker());
      this.progressBar.hidden = false;
      this.progressBar.style.width = '0';
      const loader = this.loader;
      const result: LoadResult = await loader.load({ url: src }, {
        onProgress: (p) => {
          if (request !== this.srcRequest) return;
          if (p.totalBytes) this.progressBar.style.width = `${(100 * p.loadedBytes) / p.totalBytes}%`;
          this.dispatch('progress', { loadedBytes: p.loadedBytes, totalBytes: p.totalBytes, splats: p.splats } satisfies RelightViewerProgressDetail);
        },
        // Draw what has arrived while a PLY streams in; the environment starts building with the first preview.
        ...(RelightViewerElement.streamingPreview ? { onPartial: (partial: LoadResult) => {
          if (request !== this.srcRequest || !this.gpu) return;
          try {
            this.installScene(partial, request, loader);
            if (this.state === 'loading') {
              this.state = 'preview';
              this.requestEnvironment();
            }
            this.invalidate();
          } catch (e) {
            this.fail(e);
          }
        } } : {}),
      });
      if (request !== this.srcRequest || !this.gpu) return;
      this.progressBar.hidden = true;
      const { scene } = result;
      this.installScene(result, request, loader);
      this.state = 'ready';
      this.requestEnvironment();
      this.dispatch('load', { splats: scene.count, kind: scene.kind, format: scene.format, upAxis: this.upAxis(), upAxisSource: scene.upAxisSource } satisfies RelightViewerLoadDetail);
      this.invalidate();
    } catch (e) {
      if (request !== this.srcRequest || (isRelightError(e) && e.code === 'aborted')) return;
      this.fail(e);
    }
  }

  /**
   * Puts a scene (a preview of the splats read so far, or the final one) on screen in place of the one before,
   * keeping the environment; the camera is framed on it unless the visitor has moved it since this load first framed
   * a scene.
   */
  private installScene(result: LoadResult, request: number, loader: SplatLoader): void {
    const gpu = this.gpu!;
    const { scene } = result;
    const view = new SceneView(gpu.device, scene, gpu.format, this.settings().gbuffer);
    if (this.environment) view.setEnvironment(this.environment.value);
    this.view?.destroy();
    this.view = view;
    this.framing = framingOf(scene.bounds);
    const previousUp = this.sceneUp;
    this.sceneUp = scene.upAxis;
    // Balanced: a third of the precise sort's time in the worker at an order error far below a visible difference
    // (bench/README's sort section); where the page's CSP refuses WebAssembly it sorts as precise.
    this.scheduler = new SortScheduler(loader, result.sceneId, scene.count, {
      precision: 'balanced',
      near: SURFEL_NEAR,
      onOrder: (order) => {
        // A sort for a preview that has since been replaced belongs to no view on screen.
        if (request !== this.srcRequest || this.view !== view) return;
        view.setOrder(order);
        this.checkReady();
        this.invalidate();
      },
    });
    // Frame the scene unless the visitor has moved the camera since this load first framed one (or the up axis
    // changed under it: a preview's guess from the first rows can differ from the whole file's).
    const upChanged = this.framedAt !== null && scene.upAxis !== previousUp;
    if (this.framedAt === null || !(this.lastInteraction > this.framedAt) || upChanged) {
      this.resetCamera();
      this.framedAt = performance.now();
    }
    // The first sort starts now, visible or not (the aspect ratio does not change the depth order).
    const camera = this.camera(1, 1);
    if (camera) this.scheduler.update(cameraMatrices(camera, 0.01, 1e4).view);
  }

  private async ensureGpu(): Promise<SharedGpu> {
    if (this.gpu) return this.gpu;
    const gpu = await sharedGpu();
    const context = this.canvas.getContext('webgpu');
    if (!context) throw new RelightError('webgpu-unavailable', 'the canvas gave no WebGPU context');
    context.configure({ device: gpu.device, format: gpu.format, alphaMode: 'premultiplied' });
    this.gpu = gpu;
    this.context = context;
    return gpu;
  }

  private teardownScene(): void {
    this.scheduler = null;
    this.view?.destroy();
    this.view = null;
    this.environment?.release();
    this.environment = null;
    this.wantedEnvironment = null;
  }

  // ---- environment --------------------------------------------------------------------------------------

  private settings() {
    const attr = (name: string) => this.getAttribute(name);
    const mode: ShadingMode = attr('mode') !== null ? parseMode(attr('mode')!) : 'studio';
    const background: Background = attr('background') !== null ? parseBackground(attr('background')!) : null;
    const view: DebugView = attr('debug-view') !== null ? parseDebugView(attr('debug-view')!) : 'shaded';
    const toneMap: ToneMap = attr('tone-mapping') !== null ? parseToneMap(attr('tone-mapping')!) : 'neutral';
    const exposure = attr('exposure') !== null ? parseNumber('exposure', attr('exposure')!, 0, 1e6) : 1;
    const yawDeg = attr('environment-rotation') !== null ? parseNumber('environment-rotation', attr('environment-rotation')!, -1e6, 1e6) : 0;
    const up: UpAxis | 'auto' = attr('up-axis') !== null ? parseUpAxis(attr('up-axis')!) : 'auto';
    const gbuffer: GBufferLayoutChoice = attr('gbuffer') !== null ? parseGBufferLayout(attr('gbuffer')!) : 'auto';
    return { mode, background, view, toneMap, exposureEv: exposure > 0 ? Math.log2(exposure) : -30, yawDeg, up, gbuffer };
  }

  /** Validates the attributes now (a bad value reports 'bad-attribute' once, when it is set). */
  private readSettings(): void {
    this.settings();
  }

  /** Asks for the environment the attributes (or setEnvironment's bytes) name, for what the scene needs. */
  private requestEnvironment(): void {
    const view = this.view;
    if (!view || !this.gpu) return;
    let s: ReturnType<RelightViewerElement['settings']>;
    try {
      s = this.settings();
    } catch (e) {
      this.fail(e);
      return;
    }
    const need: EnvironmentNeed = { relit: view.relit, mode: s.mode, sky: s.background === 'environment' };
    if (!need.relit && !need.sky) {
      // A colour scene on a solid or transparent background needs no environment at all.
      this.wantedEnvironment = null;
      view.setEnvironment(null);
      this.environment?.release();
      this.environment = null;
      this.checkReady();
      this.invalidate();
      return;
    }
    const source: EnvironmentSource = this.environmentBytes
      ? { bytes: this.environmentBytes }
      : { url: resolveEnvironmentUrl(this.getAttribute('environment-image') ?? 'studio', RelightViewerElement.hdriBase) };
    const key = environmentKey(sourceId(source), need);
    if (this.environment?.key === key && !this.wantedEnvironment) return;
    this.wantedEnvironment = { key, source, need };
    this.environmentLoop ??= this.runEnvironmentLoop().finally(() => (this.environmentLoop = null));
  }

  /**
   * Builds the wanted environment, one at a time, while the old one stays on screen; requests made meanwhile
   * collapse into the latest (the last one wins; skipped ones are never fetched or built).
   */
  private async runEnvironmentLoop(): Promise<void> {
    while (this.wantedEnvironment && this.gpu && this.view) {
      const wanted = this.wantedEnvironment;
      const gpu = this.gpu;
      let handle: CacheHandle<BuiltEnvironment>;
      try {
        handle = await gpu.environments.acquire(wanted.key, async () => buildEnvironment(gpu.device, await decodeEnvironment(wanted.source), wanted.need));
      } catch (e) {
        if (this.wantedEnvironment === wanted) {
          this.wantedEnvironment = null;
          // With an environment on screen, a bad new one is reported and the old one stays.
          this.fail(e, { keepShowing: this.environment !== null });
        }
        continue;
      }
      if (this.wantedEnvironment !== wanted || !this.view || this.gpu !== gpu) {
        handle.release();
        continue;
      }
      this.wantedEnvironment = null;
      const previous = this.environment;
      this.environment = handle;
      this.view.setEnvironment(handle.value);
      previous?.release();
      if (this.state === 'ready') this.message.hidden = true; // an earlier environment's error is over
      this.checkReady();
      this.invalidate();
      this.dispatch('environment-change', { key: wanted.key });
    }
  }

  private async environmentSettled(): Promise<void> {
    while (this.environmentLoop) await this.environmentLoop;
  }

  // ---- camera -------------------------------------------------------------------------------------------

  private fov(): number {
    const v = this.getAttribute('field-of-view');
    return v === null ? parseFieldOfView('auto') : parseFieldOfView(v);
  }

  private upAxis(): UpAxis {
    const up = this.settings().up;
    return up === 'auto' ? this.sceneUp : up;
  }

  private limits(): OrbitLimits {
    const framing = this.framing!;
    const fov = this.fov();
    const base = defaultLimits(framing, fov);
    const read = (name: string, fallback: Orbit): Orbit => {
      const v = this.getAttribute(name);
      return v === null ? fallback : resolveOrbit(parseOrbit(v, name), fallback, framing, fov);
    };
    return { min: read('min-camera-orbit', base.min), max: read('max-camera-orbit', base.max) };
  }

  /** The orbit and target from the attributes (and the scene's framing). */
  private resetCamera(): void {
    if (!this.framing) return;
    try {
      const fov = this.fov();
      const spec = parseOrbit(this.getAttribute('camera-orbit') ?? DEFAULT_ORBIT);
      const fallback = resolveOrbit(parseOrbit(DEFAULT_ORBIT), { theta: 0, phi: 0, radius: 0 }, this.framing, fov);
      this.orbit = clampOrbit(resolveOrbit(spec, fallback, this.framing, fov), this.limits());
      const t = parseTarget(this.getAttribute('camera-target') ?? 'auto');
      this.target = t === 'auto' ? this.framing.center : t;
      this.upAxis(); // validates up-axis
      this.invalidate();
    } catch (e) {
      this.fail(e);
    }
  }

  private camera(width: number, height: number): PinholeCamera | null {
    if (!this.orbit || !this.target) return null;
    return orbitCamera(this.orbit, this.target, this.upAxis(), this.fov(), width, height);
  }

  private updateControls(): void {
    const on = this.hasAttribute('camera-controls');
    if (on && !this.controls) {
      this.controls = new OrbitControls(this.canvas, {
        orbit: (dt, dp) => this.moveOrbit({ theta: dt, phi: dp }),
        zoom: (f) => this.orbit && this.moveOrbit({ radiusFactor: f }),
        pan: (dx, dy) => this.pan(dx, dy),
        interacted: () => (this.lastInteraction = performance.now()),
      });
    } else if (!on && this.controls) {
      this.controls.dispose();
      this.controls = null;
    }
  }

  private moveOrbit(change: { theta?: number; phi?: number; radiusFactor?: number }, source = 'user-interaction'): void {
    if (!this.orbit || !this.framing) return;
    try {
      const o = this.orbit;
      this.orbit = clampOrbit({ theta: o.theta + (change.theta ?? 0), phi: o.phi + (change.phi ?? 0), radius: o.radius * (change.radiusFactor ?? 1) }, this.limits());
      this.invalidate();
      this.dispatch('camera-change', { source });
    } catch (e) {
      this.fail(e);
    }
  }

  private pan(dx: number, dy: number): void {
    if (!this.orbit || !this.target) return;
    const camera = this.camera(this.canvas.width || 1, this.canvas.height || 1)!;
    const m = cameraMatrices(camera, 0.01, 1e4);
    // World units per CSS pixel at the target's distance.
    const perPixel = (2 * this.orbit.radius * Math.tan((this.fov() * Math.PI) / 360)) / Math.max(1, this.clientHeight);
    const right = [m.view[0], m.view[4], m.view[8]], up = [m.view[1], m.view[5], m.view[9]];
    this.target = [0, 1, 2].map((k) => this.target![k] - perPixel * (dx * right[k] - dy * up[k])) as unknown as Vec3;
    this.invalidate();
    this.dispatch('camera-change', { source: 'user-interaction' });
  }

  // ---- frames -------------------------------------------------------------------------------------------

  /** Something the picture depends on changed: draw it at the next animation frame (if on screen). */
  private invalidate(): void {
    this.dirty = true;
    this.schedule();
  }

  /** Asks for an animation frame, which draws only if something changed. */
  private schedule(): void {
    if (this.frameRequested || !this.isConnected) return;
    this.frameRequested = true;
    requestAnimationFrame((t) => {
      this.frameRequested = false;
      this.draw(t, false);
    });
  }

  private autoRotating(): boolean {
    return this.hasAttribute('auto-rotate') && !matchMedia('(prefers-reduced-motion: reduce)').matches;
  }

  /** Draws if something changed (or `force`) and the element is on screen; keeps animating while auto-rotating. */
  private draw(time: number, force: boolean): void {
    const dt = this.lastTime ? Math.min(0.1, (time - this.lastTime) / 1000) : 0;
    this.lastTime = time;
    const view = this.view, context = this.context, gpu = this.gpu;
    if (!view || !context || !gpu || (this.state !== 'ready' && this.state !== 'preview') || (!this.visible && !force)) return;
    try {
      if (this.autoRotating() && time - this.lastInteraction > AUTO_ROTATE_DELAY_MS && this.orbit) {
        this.orbit = { ...this.orbit, theta: this.orbit.theta + (dt * AUTO_ROTATE_DEG_PER_S * Math.PI) / 180 };
        this.dirty = true;
      }
      const dpr = Math.min(MAX_PIXEL_RATIO, globalThis.devicePixelRatio || 1);
      const width = Math.max(1, Math.round(this.clientWidth * dpr)), height = Math.max(1, Math.round(this.clientHeight * dpr));
      if (this.canvas.width !== width || this.canvas.height !== height) {
        this.canvas.width = width;
        this.canvas.height = height;
        this.dirty = true;
      }
      const camera = this.camera(width, height);
      if (!camera) return;
      this.scheduler?.update(cameraMatrices(camera, 0.01, 1e4).view);
      if (this.dirty && view.ready) {
        const s = this.settings();
        const t0 = performance.now();
        view.render({
          camera,
          orientation: { up: this.upAxis(), yaw: (s.yawDeg * Math.PI) / 180 },
          settings: {
            view: s.view, background: s.background, depthFar: 2 * (this.orbit!.radius + this.framing!.sphereRadius),
            exposureEv: s.exposureEv, toneMap: s.toneMap, materialOverride: this.override,
          },
          output: context.getCurrentTexture(),
        });
        this.lastFrameMs = performance.now() - t0;
        this.dirty = false;
        this.poster.hidden = true;
        if (this.state === 'preview' && !this.previewShown) {
          this.previewShown = true;
          this.dispatch('preview', { splats: this.view?.scene.count ?? 0 } satisfies RelightViewerPreviewDetail);
        }
      }
    } catch (e) {
      this.fail(e);
      return;
    }
    if (this.autoRotating() && this.visible) this.schedule();
  }

  // ---- failure ------------------------------------------------------------------------------------------

  private updatePoster(): void {
    const url = this.getAttribute('poster');
    if (url) {
      this.poster.src = url;
      this.poster.hidden = this.state === 'ready' && !!this.view?.ready;
    } else {
      this.poster.removeAttribute('src');
      this.poster.hidden = true;
    }
  }

  private fail(e: unknown, options: { keepShowing?: boolean } = {}): void {
    const error = isRelightError(e) ? e : new RelightError('internal', e instanceof Error ? e.message : String(e));
    if (error.code !== 'bad-attribute' && !options.keepShowing) {
      this.state = 'failed';
      this.progressBar.hidden = true;
      if (this.getAttribute('poster')) this.poster.hidden = false;
    }
    this.message.textContent = userMessage(error);
    this.message.hidden = false;
    if (options.keepShowing) this.checkReady();
    else for (const w of this.readyWaiters.splice(0)) w.reject(error);
    this.dispatch('error', { code: error.code, message: error.message } satisfies RelightViewerErrorDetail);
  }

  /** The shared device is gone: everything on it is invalid. Rebuild once (scene and environment) on a new one. */
  private async deviceLost(reason: string): Promise<void> {
    if (!this.gpu) return;
    this.gpu = null;
    this.context = null;
    this.view = null; // its buffers died with the device
    this.environment = null;
    this.wantedEnvironment = null;
    this.dispatch('error', { code: 'device-lost', message: reason } satisfies RelightViewerErrorDetail);
    if (this.recoveries++ >= 1) {
      this.fail(new RelightError('device-lost', `the GPU device was lost again (${reason})`));
      return;
    }
    this.message.textContent = 'The graphics device was reset; reloading the 3D view…';
    this.message.hidden = false;
    if (this.started) await this.loadScene();
    if (this.state === 'ready') this.message.hidden = true;
  }

  private dispatch(type: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}

function parseLoadingSafe(value: string | null): 'eager' | 'lazy' | 'auto' {
  try {
    return value === null ? 'auto' : parseLoading(value);
  } catch {
    return 'auto';
  }
}

/** A short sentence for the page's visitors; the code and the technical message go to the `error` event. */
function userMessage(e: RelightError): string {
  switch (e.code) {
    case 'webgpu-unavailable':
      return 'This 3D view needs WebGPU, which this browser does not offer.';
    case 'device-lost':
      return 'The graphics device stopped; reload the page to see the 3D view.';
    case 'fetch-failed':
      return 'The 3D file could not be loaded.';
    case 'bad-attribute':
      return `Setting ignored: ${e.message}`;
    default:
      return /^(ply|rgbe|format|archive)-/.test(e.code) ? `The file could not be read (${e.code}).` : `The 3D view failed (${e.code}).`;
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

