import { RelightError, isRelightError, type RelightErrorCode } from '../errors.ts';
import { SplatLoader, startLoaderWorker, type LoadResult } from '../loader/splat-loader.ts';
import { SortScheduler } from '../loader/sort-scheduler.ts';
import type { LoadSource } from '../loader/messages.ts';
import type { UpAxis } from '../format/up-axis.ts';
import { cameraMatrices, type PinholeCamera } from '../render/camera.ts';
import { SURFEL_NEAR } from '../render/gbuffer-pass.ts';
import type { Background } from '../render/shade-pass.ts';
import type { HdrImage } from '../ibl/rgbe/rgbe-image.ts';
import { SceneView } from './scene-view.ts';
import type { CacheHandle } from './resource-cache.ts';
import {
  buildEnvironment,
  decodeEnvironment,
  environmentError,
  environmentKey,
  hasPreviewBuild,
  NEUTRAL_ENVIRONMENT,
  resolveEnvironmentUrl,
  sourceId,
  type BuiltEnvironment,
  type EnvironmentNeed,
  type EnvironmentQuality,
  type EnvironmentSource,
} from './environment-source.ts';
import {
  DEFAULT_MIN_FIELD_OF_VIEW_DEG,
  clampFieldOfView,
  clampOrbit,
  defaultLimits,
  formatOrbit,
  formatTarget,
  framingOf,
  orbitCamera,
  parseFieldOfView,
  parseFieldOfViewOrAuto,
  parseOrbit,
  parseRotationPerSecond,
  parseTarget,
  resolveOrbit,
  type Framing,
  type Orbit,
  type OrbitLimits,
  type Vec3,
} from './camera-orbit.ts';
import { CameraMotion, type CameraPose } from './camera-motion.ts';
import { checkOptions, DEFAULT_OPTIONS, parseOption, type ViewerOptions } from './options.ts';
import { onGpuLost, sharedGpu, type SharedGpu } from './shared-gpu.ts';
import { DeviceLossStreak, lostDuring, readCutOff } from './device-loss.ts';
import { GBufferProbe, type GBufferPixel, type ProbePixel } from '../render/gbuffer-probe.ts';
import { surfaceAt } from './hotspot-geometry.ts';
import { environmentCredentials, fetchCredentials } from './fetch-credentials.ts';
import { sceneExtent, type SceneExtent } from './scene-extent.ts';
import { deviceMemoryGiB, splatBudget, type SplatBudget } from './splat-budget.ts';
import { sceneFitProblem } from '../format/gpu-fit.ts';
import { captureGpuErrors, uncapturedGpuFault } from '../gpu/error-scopes.ts';
import { DEFAULT_MAX_SPLATS } from '../format/splat-limits.ts';
import { RenderSuspectCheck, type RenderSuspectDetail } from './render-suspect.ts';

/** 'preview': drawing the splats read so far while the file streams in. */
export type ViewerState = 'idle' | 'loading' | 'preview' | 'ready' | 'failed';

export interface ViewerErrorDetail {
  readonly code: RelightErrorCode;
  readonly message: string;
  /**
   * True where the view stopped (state 'failed'); false where it goes on: a bad option that was ignored, or a new
   * environment that failed while the previous one stays on screen.
   */
  readonly fatal: boolean;
}

export interface ViewerProgressDetail {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  /** Splats decoded so far (a PLY or .splat counts as it streams; the other formats once decoded). */
  readonly splats: number;
}

export interface ViewerLoadDetail {
  readonly splats: number;
  readonly kind: string;
  /** The file's container, detected from its bytes (ply, compressed-ply, spz, splat, sog, gltf). */
  readonly format: string;
  /** The up axis drawn with ('auto' resolved), and whether the format defined it or it was guessed. */
  readonly upAxis: UpAxis;
  readonly upAxisSource: 'format' | 'guess';
  /** The SH degree drawn, and the file's: they differ where the budget dropped bands (src/viewer/splat-budget.ts). */
  readonly shDegree: number;
  readonly fileShDegree: number;
  /** The budget this load ran under: the page's max-splats and max-sh-degree, or the device's defaults. */
  readonly budget: SplatBudget;
}

/** What a Viewer reports; `invalidate` asks its host for a frame (the element's next animation frame). */
export interface ViewerEventMap {
  load: ViewerLoadDetail;
  progress: ViewerProgressDetail;
  /** The first frame drawn from the splats read so far, while the file still streams in. */
  preview: { readonly splats: number };
  error: ViewerErrorDetail;
  /**
   * An environment is on screen: `quality` 'preview' for the studio profile's quick build drawn first where nothing
   * lit was on screen, 'final' for the full maps (what `ready` waits for).
   */
  'environment-change': { readonly key: string; readonly quality: EnvironmentQuality };
  'camera-change': { readonly source: 'user-interaction' | 'none' };
  state: { readonly state: ViewerState };
  /** The GPU device was lost and the view is being rebuilt on a new one. */
  recovering: { readonly reason: string };
  /** A warning, once per scene: a lit frame came out entirely black or transparent where the scene covers the view. */
  'render-suspect': RenderSuspectDetail;
  invalidate: Record<string, never>;
}

export type ViewerListener<K extends keyof ViewerEventMap> = (detail: ViewerEventMap[K]) => void;

/** The device every viewer of a page shares, and the environment cache on it (src/viewer/shared-gpu.ts). */
export type ViewerGpu = SharedGpu;

export interface ViewerConfig {
  /** The device to draw with; defaults to the page's shared one (navigator.gpu, Safari's limits). */
  readonly gpu?: () => Promise<ViewerGpu>;
  /**
   * Subscribes to the device's loss; defaults to the shared device's. Returns the unsubscribe. A listener told the
   * device that went ignores the loss of one the viewer has already left.
   */
  readonly onGpuLost?: (listener: (reason: string, device?: GPUDevice) => void) => () => void;
  /** The loader (its worker); defaults to a module Worker (src/loader/loader-worker.ts). */
  readonly loader?: () => SplatLoader;
  /**
   * Where bundled environment names resolve: `${hdriBase}${name}.hdr`; a function is asked at each request (the
   * element's `RelightViewerElement.hdriBase`, which a page may set after the element exists).
   */
  readonly hdriBase?: string | (() => string);
  /** Draw the splats read so far while a file streams in (false: only once it is whole). */
  readonly streamingPreview?: boolean | (() => boolean);
  /**
   * Where nothing lit is on screen yet, light a studio-mode scene with the quick build of its maps first, then the
   * full one (default true; false: the first lit frame waits for the full build).
   */
  readonly environmentPreview?: boolean;
  /**
   * How long after a recovery from a lost device another loss is the second in a row, which stops the view (fatal
   * 'device-lost') instead of reloading again, ms (src/viewer/device-loss.ts; default DEVICE_LOSS_WINDOW_MS, 30 s).
   */
  readonly deviceLossWindowMs?: number;
}

/** A scene's bytes or where to fetch them. */
export type ViewerSource = string | Uint8Array | ArrayBuffer | LoadSource;

/**
 * One relit (or captured-colour) splat view, DOM-free: the loader client, the sort scheduler, the scene on the GPU,
 * the environment and its build loop, the orbit camera and the frame. The element (src/ui) is its DOM and
 * lifecycle; a worker or Node can drive it with their own device and loader. Failures never throw out of the
 * event paths: they end in `error` (and, where the view cannot go on, state 'failed').
 */
export class Viewer {
  private readonly config: Required<Omit<ViewerConfig, 'hdriBase' | 'streamingPreview' | 'deviceLossWindowMs'>> & {
    hdriBase: () => string;
    streamingPreview: () => boolean;
  };
  private readonly listeners = new Map<keyof ViewerEventMap, Set<(detail: never) => void>>();
  private opts: ViewerOptions = DEFAULT_OPTIONS;
  private gpu: ViewerGpu | null = null;
  private loader: SplatLoader | null = null;
  private scheduler: SortScheduler | null = null;
  private view: SceneView | null = null;
  private framing: Framing | null = null;
  private sceneUp: UpAxis = 'y';
  private source: ViewerSource | null = null;
  private environment: CacheHandle<BuiltEnvironment> | null = null;
  private environmentBytes: Uint8Array | null = null;
  private wantedEnvironment: {
    key: string;
    id: string;
    source: EnvironmentSource;
    need: EnvironmentNeed;
    /** A relit scene's sky from another source than its lighting (skyboxImage), or null. */
    skybox: EnvironmentSource | null;
  } | null = null;
  private environmentLoop: Promise<void> | null = null;
  private environmentWaiters: { key: string; resolve: () => void; reject: (e: RelightError) => void }[] = [];
  /** The camera and its goal (null before a scene is framed). */
  private motion: CameraMotion | null = null;
  /** What moved the camera's goal last: camera-change events of its approach carry it. */
  private motionSource: 'user-interaction' | 'none' = 'none';
  /** The view's width / height, for framing in both axes (setViewSize; square until told). */
  private aspect = 1;
  private stateNow: ViewerState = 'idle';
  private request = 0;
  private dirty = true;
  private lastTime = 0;
  private lastInteraction = -Infinity;
  private previewShown = false;
  /** When this load first framed a scene (null before): later scenes keep a camera the visitor moved since. */
  private framedAt: number | null = null;
  private stopLost: (() => void) | null = null;
  /** Devices told lost (told to this viewer or not): one handed over already lost is not drawn on. */
  private readonly lostDevices = new WeakSet<GPUDevice>();
  /** Whether a device loss is recovered from or is the second in a row (src/viewer/device-loss.ts). */
  private readonly lossStreak: DeviceLossStreak;
  /**
   * The load a device loss cut off and the reload that replaced it on a new device: the first load's promise
   * follows the reload's (null before any loss).
   */
  private recovery: { request: number; reload: Promise<void> } | null = null;
  /** The load a second loss in a row stopped, and that failure: its promise rejects with it. */
  private lossFailure: { request: number; error: RelightError } | null = null;
  /** Set by deviceLost just before its reload: that load keeps the camera where the visitor had it. */
  private reloadAfterLoss = false;
  /** The request number of the reload after a loss while it runs (its scene keeps the camera). */
  private recoveringRequest: number | null = null;
  private readyWaiters: { resolve: () => void; reject: (e: RelightError) => void }[] = [];
  private lastFrameMs = 0;
  /** The current load's whole scene is installed (a failed environment alone can then be recovered from). */
  private sceneComplete = false;
  /** What stopped the view, while state is 'failed'. */
  private failure: RelightError | null = null;
  /** A host reads depth back from the frame (hotspots, picking), so `gbuffer="auto"` keeps a layout with depth. */
  private depthNeeded = false;
  private probe: GBufferProbe | null = null;
  /** The key of the environment that failed last (cleared by a new scene or one that builds). */
  private failedEnvironment: string | null = null;
  /** The background of the last frame: drawn on while a sky asked for is still building. */
  private drawnBackground: Background = null;
  /** The device whose `uncapturederror` this viewer listens to, and how to stop; whether this scene reported one. */
  private uncapturedDevice: GPUDevice | null = null;
  private stopUncaptured: (() => void) | null = null;
  private uncapturedReported = false;
  /** The current scene's check for a black or transparent frame (src/viewer/render-suspect.ts). */
  private suspect: RenderSuspectCheck | null = null;

  constructor(config: ViewerConfig = {}) {
    this.config = {
      gpu: config.gpu ?? sharedGpu,
      onGpuLost: config.onGpuLost ?? onGpuLost,
      loader: config.loader ?? (() => new SplatLoader(startLoaderWorker())),
      hdriBase:
        typeof config.hdriBase === 'function'
          ? config.hdriBase
          : () => (config.hdriBase as string | undefined) ?? 'hdri/',
      streamingPreview:
        typeof config.streamingPreview === 'function'
          ? config.streamingPreview
          : () => (config.streamingPreview as boolean | undefined) ?? true,
      environmentPreview: config.environmentPreview ?? true,
    };
    this.lossStreak = new DeviceLossStreak(config.deviceLossWindowMs);
  }

  // ---- events ---------------------------------------------------------------------------------------------

  on<K extends keyof ViewerEventMap>(type: K, listener: ViewerListener<K>): () => void {
    let set = this.listeners.get(type);
    if (!set) this.listeners.set(type, (set = new Set()));
    set.add(listener as (detail: never) => void);
    return () => set.delete(listener as (detail: never) => void);
  }

  private emit<K extends keyof ViewerEventMap>(type: K, detail: ViewerEventMap[K]): void {
    for (const listener of [...(this.listeners.get(type) ?? [])]) {
      // A host's listener that throws is reported as a DOM event listener's would be, and stops nothing here.
      try {
        (listener as ViewerListener<K>)(detail);
      } catch (e) {
        if (typeof globalThis.reportError === 'function') globalThis.reportError(e);
        else console.error(e);
      }
    }
  }

  // ---- state ----------------------------------------------------------------------------------------------

  get state(): ViewerState {
    return this.stateNow;
  }

  private setState(state: ViewerState): void {
    if (state === this.stateNow) return;
    if (state !== 'failed') this.failure = null;
    this.stateNow = state;
    this.emit('state', { state });
  }

  get options(): ViewerOptions {
    return this.opts;
  }

  /** The device this viewer draws with (null before the first load, and after a loss until it recovers). */
  get device(): ViewerGpu | null {
    return this.gpu;
  }

  /** The scene on screen (null before a load): its kind, counts and bounds. */
  get scene(): SceneView['scene'] | null {
    return this.view?.scene ?? null;
  }

  /** The scene's box in the displayed axes (src/viewer/scene-extent.ts); null before a scene is in. */
  get sceneExtent(): SceneExtent | null {
    const scene = this.scene;
    return scene ? sceneExtent(scene.bounds, this.upAxis()) : null;
  }

  /** Whether the whole scene (not a preview) is in and sorted; its environment may still be building. */
  get sorted(): boolean {
    return this.sceneComplete && !!this.view?.hasOrder;
  }

  /** The time the last frame took to record and submit on the CPU, ms. */
  get frameTimeMs(): number {
    return this.lastFrameMs;
  }

  private get isReady(): boolean {
    return this.stateNow === 'ready' && !!this.view?.ready && !this.wantedEnvironment;
  }

  /**
   * Resolves once the current scene can be drawn: on the GPU, sorted, and (when it needs one) its environment
   * built; rejects with the RelightError that stopped it.
   */
  get ready(): Promise<void> {
    if (this.isReady) return Promise.resolve();
    if (this.stateNow === 'failed' && this.failure) return Promise.reject(this.failure);
    return new Promise((resolve, reject) => this.readyWaiters.push({ resolve, reject }));
  }

  private checkReady(): void {
    if (this.isReady) for (const w of this.readyWaiters.splice(0)) w.resolve();
  }

  /** Resolves once no environment is being fetched or built. */
  async settled(): Promise<void> {
    while (this.environmentLoop) await this.environmentLoop;
  }

  /** Something the picture depends on changed: the host should draw at its next frame. */
  private invalidate(): void {
    this.dirty = true;
    this.emit('invalidate', {});
  }

  // ---- options --------------------------------------------------------------------------------------------

  /**
   * Changes some options (checked first: a bad value throws 'bad-option' and changes nothing). Each takes effect
   * at once: a new environment or mode starts its build (the old one stays on screen meanwhile), camera options
   * reframe, the rest redraws.
   */
  setOptions(partial: Partial<ViewerOptions>): void {
    checkOptions(partial);
    const before = this.opts;
    this.opts = { ...before, ...partial };
    const changed = (k: keyof ViewerOptions) => k in partial && partial[k] !== before[k];
    // Naming an environment replaces setEnvironment's bytes, even the name that was set before them.
    const named = 'environmentImage' in partial && (changed('environmentImage') || this.environmentBytes !== null);
    if (named) this.environmentBytes = null;
    if (changed('gbuffer')) this.view?.setGBufferLayout(this.opts.gbuffer);
    if (named || changed('mode') || changed('background') || changed('skyboxImage')) this.requestEnvironment();
    const camera = [
      'cameraOrbit',
      'cameraTarget',
      'fieldOfView',
      'minCameraOrbit',
      'maxCameraOrbit',
      'upAxis',
      'minFieldOfView',
      'maxFieldOfView',
    ] as const;
    if (camera.some(changed)) {
      // A new up axis changes what θ and φ mean: no path between the two framings is worth showing.
      this.resetCamera(changed('upAxis') ? 'jump' : 'smooth');
      this.emit('camera-change', { source: 'none' });
    }
    this.invalidate();
  }

  // ---- loading --------------------------------------------------------------------------------------------

  /**
   * Loads a scene (a URL, or the file's bytes) in place of the current one; resolves once it is on the GPU
   * (sorted and lit: see `ready`), rejects with the RelightError that stopped it ('aborted' when a newer load or
   * dispose() replaced it). `null` unloads.
   */
  async load(source: ViewerSource | null): Promise<void> {
    // Bytes are copied once here: the worker takes each load's copy, and a reload after a device loss needs them.
    this.source = typeof source === 'string' || source === null ? source : ownedBytes(source);
    const request = ++this.request;
    const recovering = this.reloadAfterLoss;
    this.reloadAfterLoss = false;
    this.recoveringRequest = recovering ? request : null;
    // A load the page asks for (its "try again" after a failure, too) starts the count of losses in a row over.
    if (!recovering) this.lossStreak.reset();
    this.sceneComplete = false;
    this.teardownScene();
    if (source === null) {
      this.setState('idle');
      return;
    }
    this.setState('loading');
    this.previewShown = false;
    if (!recovering) this.framedAt = null;
    let budget: SplatBudget | null = null;
    try {
      const gpu = await this.ensureGpu();
      if (request !== this.request) throw new RelightError('aborted', 'a newer load or dispose() replaced this one');
      this.loader ??= this.config.loader();
      const loader = this.loader;
      const from = loadSource(this.source!, fetchCredentials(this.opts.withCredentials));
      budget = splatBudget(this.opts, gpu.device.limits, deviceMemoryGiB());
      const result: LoadResult = await loader.load(from, {
        maxSplats: budget.maxSplats,
        maxShDegree: budget.maxShDegree,
        maxStreamBytes: budget.maxStreamBytes,
        onProgress: (p) => {
          if (request === this.request)
            this.emit('progress', { loadedBytes: p.loadedBytes, totalBytes: p.totalBytes, splats: p.splats });
        },
        // Draw what has arrived while the file streams in; the environment starts building with the first preview.
        ...(this.config.streamingPreview()
          ? {
              onPartial: (partial: LoadResult) => {
                if (request !== this.request || !this.gpu) return;
                try {
                  if (!this.installPreview(partial, request, loader)) return;
                  if (this.stateNow === 'loading') {
                    this.setState('preview');
                    this.requestEnvironment();
                  }
                  this.invalidate();
                } catch (e) {
                  this.fail(e);
                }
              },
            }
          : {}),
      });
      if (request !== this.request || !this.gpu) throw new RelightError('aborted', 'a newer load replaced this one');
      const { scene } = result;
      const fault = await this.installScene(result, request, loader).fault;
      if (request !== this.request) throw new RelightError('aborted', 'a newer load replaced this one');
      if (fault) {
        // The GPU refused the upload: nothing of this scene stays (the poster and the message show instead).
        this.teardownScene();
        throw fault;
      }
      this.sceneComplete = true;
      const check = new RenderSuspectCheck(gpu.device, (detail) => {
        if (this.suspect === check) this.emit('render-suspect', detail);
      });
      this.suspect = check;
      this.setState('ready');
      this.requestEnvironment();
      // The first order may have arrived while the upload's scopes were read: it found the scene not yet ready.
      this.checkReady();
      this.emit('load', {
        splats: scene.count,
        kind: scene.kind,
        format: scene.format,
        upAxis: this.upAxis(),
        upAxisSource: scene.upAxisSource,
        shDegree: scene.shDegree,
        fileShDegree: scene.fileShDegree ?? scene.shDegree,
        budget,
      });
      this.invalidate();
    } catch (e) {
      if (request !== this.request || (isRelightError(e) && e.code === 'aborted')) {
        // A device loss replaced this load with a reload on a new device (which this promise follows), or stopped
        // it for good (the second loss in a row).
        if (this.recovery?.request === request) return this.recovery.reload;
        if (this.lossFailure?.request === request) throw this.lossFailure.error;
        throw isRelightError(e) && e.code === 'aborted'
          ? e
          : new RelightError('aborted', 'a newer load replaced this one');
      }
      const error = this.asError(overBudget(e, budget));
      this.fail(error);
      throw error;
    }
  }

  /**
   * Puts a preview on screen where it fits the device (one that does not is skipped: the whole scene is checked, and
   * refused, when it arrives); a preview the GPU then rejects is taken down again, the load going on. Whether it
   * went on screen.
   */
  private installPreview(partial: LoadResult, request: number, loader: SplatLoader): boolean {
    const { scene } = partial;
    if (sceneFitProblem(scene.kind, scene.count, scene.shDegree, this.gpu!.device.limits)) return false;
    const { view, fault } = this.installScene(partial, request, loader);
    void fault.then((error) => {
      if (error && this.view === view) {
        this.scheduler = null;
        this.view.destroy();
        this.view = null;
        this.invalidate();
      }
    });
    return true;
  }

  /**
   * Puts a scene (a preview of the splats read so far, or the final one) on screen in place of the one before,
   * keeping the environment; the camera is framed on it unless the visitor has moved it since this load first framed
   * a scene.
   */
  private installScene(
    result: LoadResult,
    request: number,
    loader: SplatLoader,
  ): { view: SceneView; fault: Promise<RelightError | null> } {
    const gpu = this.gpu!;
    const { scene } = result;
    // Checked before anything is allocated: a buffer over the device's limits is refused here, with its numbers.
    const problem = sceneFitProblem(scene.kind, scene.count, scene.shDegree, gpu.device.limits);
    if (problem) throw new RelightError('scene-too-large', problem);
    // The upload (buffers, the renderer's bind groups and pipelines) in error scopes: what the GPU makes of it
    // arrives as `fault`.
    const { value: view, fault } = captureGpuErrors(gpu.device, 'scene upload', () => {
      const made = new SceneView(gpu.device, scene, gpu.format, this.opts.gbuffer);
      if (this.depthNeeded) made.setDepthNeeded(true);
      if (this.environment) made.setEnvironment(this.environment.value);
      return made;
    });
    this.uncapturedReported = false;
    this.view?.destroy();
    this.view = view;
    this.framing = framingOf(scene.bounds);
    const previousUp = this.sceneUp;
    this.sceneUp = scene.upAxis;
    // Balanced: a third of the precise sort's time at an order error far below a visible difference (bench/README,
    // sort); where the page's CSP refuses WebAssembly it sorts as precise.
    this.scheduler = new SortScheduler(loader, result.sceneId, scene.count, {
      precision: 'balanced',
      near: SURFEL_NEAR,
      onOrder: (order) => {
        // A sort for a preview that has since been replaced belongs to no view on screen.
        if (request !== this.request || this.view !== view) return;
        view.setOrder(order);
        this.checkReady();
        this.invalidate();
      },
    });
    // Frame the scene unless the visitor has moved the camera since this load first framed one (or the up axis
    // changed under it: a preview's guess from the first rows can differ from the whole file's).
    const upChanged = this.framedAt !== null && scene.upAxis !== previousUp;
    // The reload after a device loss is the same scene: the camera (moving or not) goes on from where it was.
    const kept = request === this.recoveringRequest && this.motion !== null && !upChanged;
    if (!kept && (this.framedAt === null || !(this.lastInteraction > this.framedAt) || upChanged)) {
      this.resetCamera('jump');
      this.framedAt = performance.now();
    }
    // The first sort starts now, visible or not (the aspect ratio does not change the depth order).
    const camera = this.camera(1, 1);
    if (camera) this.scheduler.update(cameraMatrices(camera, 0.01, 1e4).view);
    return { view, fault };
  }

  private async ensureGpu(): Promise<ViewerGpu> {
    if (this.gpu) return this.gpu;
    this.stopLost ??= this.config.onGpuLost((reason, device) => {
      if (device) this.lostDevices.add(device);
      if (device === undefined || this.gpu?.device === device) this.deviceLost(reason);
    });
    // A device lost while it was being handed over is asked for again, once: the provider makes a new one.
    for (let attempt = 0; ; attempt++) {
      const gpu = await this.config.gpu();
      if (!this.lostDevices.has(gpu.device)) {
        this.gpu = gpu;
        this.listenForUncapturedErrors(gpu.device);
        return gpu;
      }
      if (attempt >= 1) throw new RelightError('device-lost', 'the GPU device was lost as soon as it was opened');
    }
  }

  /**
   * Errors no scope caught (a frame's: the stages that allocate have their own scopes) are reported once per scene,
   * not fatal, by each viewer drawing on the device: a shared device cannot tell whose frame it was.
   */
  private listenForUncapturedErrors(device: GPUDevice): void {
    if (this.uncapturedDevice === device) return;
    this.stopUncaptured?.();
    const listener = (event: Event) => {
      const error = (event as GPUUncapturedErrorEvent).error;
      if (this.gpu?.device !== device || !this.drawable || this.uncapturedReported || !error) return;
      this.uncapturedReported = true;
      this.fail(uncapturedGpuFault(error), { keepShowing: true });
    };
    device.addEventListener('uncapturederror', listener);
    this.uncapturedDevice = device;
    this.stopUncaptured = () => {
      device.removeEventListener('uncapturederror', listener);
      this.uncapturedDevice = null;
      this.stopUncaptured = null;
    };
  }

  private teardownScene(): void {
    this.scheduler = null;
    this.suspect = null;
    this.view?.destroy();
    this.view = null;
    this.environment?.release();
    this.environment = null;
    this.wantedEnvironment = null;
    this.failedEnvironment = null;
  }

  // ---- environment ----------------------------------------------------------------------------------------

  /**
   * Switches the environment to a URL, a bundled name, or the bytes of an .hdr; resolves once it is on screen
   * (at once where the scene needs none; when a later switch replaced it, once that one settles), rejects with the
   * typed error that stopped it (the previous one stays on screen).
   */
  async setEnvironment(source: string | Uint8Array | ArrayBuffer): Promise<void> {
    if (typeof source === 'string') {
      this.opts = { ...this.opts, environmentImage: parseOption('environmentImage', source, 'environment') };
      this.environmentBytes = null;
    } else {
      this.environmentBytes = source instanceof Uint8Array ? source : new Uint8Array(source);
    }
    const key = this.requestEnvironment({ retry: true });
    if (key === null || (this.environment?.key === key && !this.wantedEnvironment)) return;
    await new Promise<void>((resolve, reject) => this.environmentWaiters.push({ key, resolve, reject }));
  }

  /**
   * Asks for the environment the options (or setEnvironment's bytes) name, for what the scene needs; its key. One
   * that just failed is asked for again only with `retry` (setEnvironment), not for every option or load step.
   */
  private requestEnvironment({ retry = false } = {}): string | null {
    const view = this.view;
    if (!view || !this.gpu) return null;
    const need: EnvironmentNeed = {
      relit: view.relit,
      mode: this.opts.mode,
      sky: this.opts.background === 'environment' || this.opts.skyboxImage !== null,
    };
    if (!need.relit && !need.sky) {
      // A colour scene on a solid or transparent background needs no environment at all.
      this.wantedEnvironment = null;
      view.setEnvironment(null);
      this.environment?.release();
      this.environment = null;
      this.checkReady();
      this.invalidate();
      return null;
    }
    const lighting: EnvironmentSource = this.environmentBytes
      ? { bytes: this.environmentBytes }
      : {
          url: resolveEnvironmentUrl(this.opts.environmentImage, this.config.hdriBase()),
          credentials: environmentCredentials(this.opts.environmentImage, this.opts.withCredentials),
        };
    const skyboxSource: EnvironmentSource | null =
      this.opts.skyboxImage === null
        ? null
        : {
            url: resolveEnvironmentUrl(this.opts.skyboxImage, this.config.hdriBase()),
            credentials: environmentCredentials(this.opts.skyboxImage, this.opts.withCredentials),
          };
    // A colour scene needs only its sky; a relit one whose skybox is its lighting builds them as one.
    const source = !need.relit && skyboxSource ? skyboxSource : lighting;
    const id = sourceId(source);
    const skyboxId = need.relit && skyboxSource ? sourceId(skyboxSource) : null;
    const skybox = skyboxId !== null && skyboxId !== id ? skyboxSource : null;
    const key = environmentKey(id, need, 'final', skybox ? skyboxId : null);
    if (this.environment?.key === key && !this.wantedEnvironment) return key;
    if (this.wantedEnvironment?.key === key) return key;
    if (key === this.failedEnvironment && !retry && !this.wantedEnvironment) return key;
    this.wantedEnvironment = { key, id, source, need, skybox };
    this.environmentLoop ??= this.runEnvironmentLoop();
    return key;
  }

  /**
   * Builds the wanted environment, one at a time, while the old one stays on screen; requests made meanwhile
   * collapse into the latest (the last one wins; skipped ones are never fetched or built).
   */
  private async runEnvironmentLoop(): Promise<void> {
    await Promise.resolve(); // environmentLoop is set before the loop can end
    try {
      await this.buildWantedEnvironments();
    } catch (e) {
      // Nothing above throws by design; if something does (a GPU call), the view fails and the loop can restart.
      this.wantedEnvironment = null;
      this.fail(e);
    } finally {
      this.environmentLoop = null;
      if (this.wantedEnvironment && this.gpu && this.view) {
        // A request came in the microtasks between the loop's last check and here, while environmentLoop was still
        // set: nothing started it, so a new loop builds it (and settles its waiters, kept for it).
        this.environmentLoop = this.runEnvironmentLoop();
      } else if (this.recoveringRequest !== null && this.recoveringRequest === this.request) {
        // The device was lost: what is waiting is asked for again by the reload, and settles with its build.
      } else {
        // Anything still waiting asked for an environment that a later request replaced: it is settled too.
        for (const w of this.environmentWaiters.splice(0)) w.resolve();
      }
    }
  }

  private async buildWantedEnvironments(): Promise<void> {
    while (this.wantedEnvironment && this.gpu && this.view) {
      const wanted = this.wantedEnvironment;
      const gpu = this.gpu;
      // One decode serves the preview and the full build.
      let image: Promise<HdrImage> | null = null;
      let skybox: Promise<HdrImage | null> | null = null;
      const skyboxId = wanted.skybox ? sourceId(wanted.skybox) : null;
      const build = (quality: EnvironmentQuality) =>
        gpu.environments.acquire(environmentKey(wanted.id, wanted.need, quality, skyboxId), async () =>
          buildEnvironment(
            gpu.device,
            await (image ??= decodeEnvironment(wanted.source)),
            wanted.need,
            quality,
            await (skybox ??= wanted.skybox ? decodeEnvironment(wanted.skybox) : Promise.resolve(null)),
          ),
        );
      const current = () => this.wantedEnvironment === wanted && !!this.view && this.gpu === gpu;
      let handle: CacheHandle<BuiltEnvironment>;
      try {
        if (this.previewFirst(wanted.key, wanted.need)) {
          const preview = await build('preview');
          if (!current()) {
            preview.release();
            continue;
          }
          this.showEnvironment(preview, 'preview');
        }
        handle = await build('final');
      } catch (e) {
        if (this.wantedEnvironment === wanted) {
          this.wantedEnvironment = null;
          this.failedEnvironment = wanted.key;
          const error = environmentError(wanted.source, e);
          // Nothing lit on screen: the neutral studio lights the scene, so the product stays visible. Reported after
          // it is on screen, so the host's message about the lighting stays up.
          if (!this.environment && !('builtin' in wanted.source))
            // A device that refused the environment may refuse the neutral one too: the first error is the one told.
            await this.showNeutralEnvironment(gpu, wanted.need).catch(() => undefined);
          this.settleEnvironment(wanted.key, error);
          // Never fatal: the scene stays, under the environment before, the neutral one, or the next one asked for.
          this.fail(error, { keepShowing: true });
        }
        continue;
      }
      if (!current()) {
        handle.release();
        continue;
      }
      this.wantedEnvironment = null;
      this.failedEnvironment = null;
      this.showEnvironment(handle, 'final');
      // The preview has served its purpose: its slot in the cache is better spent on a full environment.
      if (hasPreviewBuild(wanted.need))
        gpu.environments.discard(environmentKey(wanted.id, wanted.need, 'preview', skyboxId));
      this.settleEnvironment(wanted.key, null);
    }
  }

  /**
   * Whether to draw the quick build first: only where nothing lit is on screen (a slow device would show a blank
   * stage for the whole build; a switch keeps the old maps meanwhile) and the full build is not cached.
   */
  private previewFirst(key: string, need: EnvironmentNeed): boolean {
    return (
      this.config.environmentPreview &&
      hasPreviewBuild(need) &&
      !this.environment?.value.maps &&
      !this.gpu!.environments.has(key)
    );
  }

  /** Puts a built environment on screen in place of the one before (whose reference is given back). */
  private showEnvironment(handle: CacheHandle<BuiltEnvironment>, quality: EnvironmentQuality): void {
    const previous = this.environment;
    this.environment = handle;
    this.view!.setEnvironment(handle.value);
    previous?.release();
    // A first environment that failed stopped the view; one that builds brings the loaded scene back.
    if (this.stateNow === 'failed' && this.sceneComplete) this.setState('ready');
    this.checkReady();
    this.invalidate();
    this.emit('environment-change', { key: handle.key, quality });
  }

  /**
   * Lights the scene with the built-in neutral studio, unless something else came on screen or was asked for
   * meanwhile. Its quick build is all it needs: the map is smooth, with nothing for the full build to sharpen.
   */
  private async showNeutralEnvironment(gpu: ViewerGpu, need: EnvironmentNeed): Promise<void> {
    // Its only build, under its final key: the quick options where the need has them.
    const build: EnvironmentQuality = hasPreviewBuild(need) ? 'preview' : 'final';
    const key = environmentKey(sourceId(NEUTRAL_ENVIRONMENT), need);
    const handle = await gpu.environments.acquire(key, async () =>
      buildEnvironment(gpu.device, await decodeEnvironment(NEUTRAL_ENVIRONMENT), need, build),
    );
    if (this.environment || this.wantedEnvironment || !this.view || this.gpu !== gpu) handle.release();
    else this.showEnvironment(handle, 'final');
  }

  private settleEnvironment(key: string, error: RelightError | null): void {
    const waiting = this.environmentWaiters;
    this.environmentWaiters = waiting.filter((w) => w.key !== key);
    for (const w of waiting) if (w.key === key) error ? w.reject(error) : w.resolve();
  }

  // ---- camera ----------------------------------------------------------------------------------------------

  /** The current vertical field of view, degrees (on its way to the goal, as model-viewer's getFieldOfView). */
  getFieldOfView(): number {
    return this.motion?.current.fovDeg ?? this.optionFieldOfView();
  }

  /** The narrowest field of view a zoom reaches, degrees: min-field-of-view, or the field of view if narrower. */
  getMinimumFieldOfView(): number {
    const { min } = this.fieldOfViewLimits();
    return Math.min(min ?? DEFAULT_MIN_FIELD_OF_VIEW_DEG, this.optionFieldOfView());
  }

  /** The widest field of view, degrees: the un-zoomed one (field-of-view inside max-field-of-view), zooming out widens back to. */
  getMaximumFieldOfView(): number {
    return this.optionFieldOfView();
  }

  /** min-/max-field-of-view (null: auto). */
  private fieldOfViewLimits(): { min: number | null; max: number | null } {
    return {
      min: parseFieldOfViewOrAuto(this.opts.minFieldOfView, 'min-field-of-view'),
      max: parseFieldOfViewOrAuto(this.opts.maxFieldOfView, 'max-field-of-view'),
    };
  }

  /** The field of view the options ask for, inside min-/max-field-of-view: the un-zoomed one. */
  private optionFieldOfView(): number {
    const { min, max } = this.fieldOfViewLimits();
    return clampFieldOfView(parseFieldOfView(this.opts.fieldOfView), min, max);
  }

  private upAxis(): UpAxis {
    const up = this.opts.upAxis;
    return up === 'auto' ? this.sceneUp : up;
  }

  private limits(): OrbitLimits {
    const framing = this.framing!;
    const fov = this.optionFieldOfView();
    const base = defaultLimits(framing, fov, this.aspect);
    const read = (text: string, name: string, fallback: Orbit): Orbit =>
      resolveOrbit(parseOrbit(text, name), fallback, framing, fov, this.aspect);
    return {
      min: read(this.opts.minCameraOrbit, 'min-camera-orbit', base.min),
      max: read(this.opts.maxCameraOrbit, 'max-camera-orbit', base.max),
    };
  }

  /**
   * The camera's goal from the options and the scene's framing (percentages of the distance that fits the bounds in
   * both axes at the current aspect); 'smooth' approaches it, 'jump' goes there at once.
   */
  private resetCamera(how: 'smooth' | 'jump'): void {
    if (!this.framing) return;
    try {
      const fov = this.optionFieldOfView();
      const spec = parseOrbit(this.opts.cameraOrbit);
      const fallback = resolveOrbit(
        parseOrbit(DEFAULT_OPTIONS.cameraOrbit),
        { theta: 0, phi: 0, radius: 0 },
        this.framing,
        fov,
        this.aspect,
      );
      const orbit = clampOrbit(resolveOrbit(spec, fallback, this.framing, fov, this.aspect), this.limits());
      const t = parseTarget(this.opts.cameraTarget);
      const pose: CameraPose = { ...orbit, target: t === 'auto' ? this.framing.center : t, fovDeg: fov };
      if (!this.motion) this.motion = new CameraMotion(pose);
      else if (how === 'jump' || this.opts.interpolationDecay <= 0) this.motion.setDirect(pose);
      else this.motion.setGoal(pose);
      this.motionSource = 'none';
      this.invalidate();
    } catch (e) {
      this.fail(e);
    }
  }

  /**
   * Re-frames the camera from the scene's bounds and the options (after a resize or an up-axis change, say), jumping
   * there: model-viewer's updateFraming().
   */
  updateFraming(): void {
    this.resetCamera('jump');
    if (this.motion) this.emit('camera-change', { source: 'none' });
  }

  /** The camera takes its goal at once (model-viewer's jumpCameraToGoal). */
  jumpCameraToGoal(): void {
    if (!this.motion?.moving) return;
    this.motion.jump();
    this.invalidate();
    this.emit('camera-change', { source: this.motionSource });
  }

  /**
   * The view's size in pixels: the framing fits the bounds in both axes of it. A change re-frames at once while the
   * visitor has not moved the camera since this load framed it (a phone turned to portrait keeps the object whole).
   */
  setViewSize(width: number, height: number): void {
    const aspect = width > 0 && height > 0 ? width / height : 1;
    if (aspect === this.aspect) return;
    this.aspect = aspect;
    const moved = this.framedAt !== null && this.lastInteraction > this.framedAt;
    if (this.motion && !moved) this.resetCamera('jump');
  }

  /** The current orbit (θ, φ in radians, distance in world units) and its model-viewer spelling. */
  getCameraOrbit(): Orbit & { toString(): string } {
    const p = this.motion?.current;
    const o: Orbit = p
      ? { theta: p.theta, phi: p.phi, radius: p.radius }
      : { theta: 0, phi: (75 * Math.PI) / 180, radius: 1 };
    return { ...o, toString: () => formatOrbit(o) };
  }

  /** Where the camera is headed (the orbit a keyboard step aims at), null before a scene is framed. */
  get cameraGoal(): Orbit | null {
    const g = this.motion?.goal;
    return g ? { theta: g.theta, phi: g.phi, radius: g.radius } : null;
  }

  /** The current target (world units) and its camera-target spelling, as model-viewer's getCameraTarget(). */
  getCameraTarget(): { x: number; y: number; z: number; toString(): string } {
    const t: Vec3 = this.motion?.current.target ?? this.framing?.center ?? [0, 0, 0];
    return { x: t[0], y: t[1], z: t[2], toString: () => formatTarget(t) };
  }

  /** The pinhole camera for a target of this size (null before a scene is framed). */
  camera(width: number, height: number): PinholeCamera | null {
    if (!this.motion) return null;
    const p = this.motion.current;
    return orbitCamera(p, p.target, this.upAxis(), p.fovDeg, width, height);
  }

  /** An interaction began: auto-rotate pauses, and later scenes of this load keep the camera. */
  interacted(time = performance.now()): void {
    this.lastInteraction = time;
  }

  /**
   * A visitor turns and zooms the orbit (radians, scaled by orbit-sensitivity; a distance factor, ignored under
   * disable-zoom), inside the limits. `direct` (a drag, a pinch) moves the camera with the finger; otherwise (keys,
   * the wheel) the goal moves and the camera follows with interpolation-decay. Zooming in past the nearest distance
   * narrows the field of view down to min-field-of-view; zooming out widens it back first.
   */
  moveOrbit(change: { theta?: number; phi?: number; radiusFactor?: number }, direct = false): void {
    if (!this.motion || !this.framing) return;
    try {
      const goal = this.motion.goal;
      const sensitivity = this.opts.orbitSensitivity;
      // zoom-sensitivity scales the zoom in log terms: a factor f becomes f^s.
      const factor = this.opts.disableZoom ? 1 : (change.radiusFactor ?? 1) ** this.opts.zoomSensitivity;
      const limits = this.limits();
      let fovDeg = goal.fovDeg;
      let radius = goal.radius * factor;
      const tanHalf = (deg: number) => Math.tan((deg * Math.PI) / 360);
      const fromTanHalf = (t: number) => (Math.atan(t) * 360) / Math.PI;
      if (factor < 1 && radius < limits.min.radius) {
        const rest = radius / limits.min.radius;
        radius = limits.min.radius;
        const { min } = this.fieldOfViewLimits();
        fovDeg = Math.max(Math.min(fovDeg, min ?? DEFAULT_MIN_FIELD_OF_VIEW_DEG), fromTanHalf(tanHalf(fovDeg) * rest));
      } else if (factor > 1 && fovDeg < this.optionFieldOfView()) {
        const base = this.optionFieldOfView();
        const wanted = tanHalf(fovDeg) * factor;
        fovDeg = fromTanHalf(Math.min(wanted, tanHalf(base)));
        radius = goal.radius * Math.max(1, wanted / tanHalf(base));
      }
      const orbit = clampOrbit(
        {
          theta: goal.theta + (change.theta ?? 0) * sensitivity,
          phi: goal.phi + (change.phi ?? 0) * sensitivity,
          radius,
        },
        limits,
      );
      this.moveCamera({ ...goal, ...orbit, fovDeg }, direct, 'user-interaction');
    } catch (e) {
      this.fail(e);
    }
  }

  /** Moves the target by (dx, dy) pixels of a view `viewHeight` pixels tall (right, down), with the finger; not under disable-pan. */
  pan(dx: number, dy: number, viewHeight: number): void {
    if (!this.motion || this.opts.disablePan) return;
    const camera = this.camera(1, 1)!;
    const m = cameraMatrices(camera, 0.01, 1e4);
    const current = this.motion.current;
    // World units per pixel at the target's distance.
    const perPixel =
      (this.opts.panSensitivity * 2 * current.radius * Math.tan((current.fovDeg * Math.PI) / 360)) /
      Math.max(1, viewHeight);
    const right = [m.view[0], m.view[4], m.view[8]],
      up = [m.view[1], m.view[5], m.view[9]];
    const goal = this.motion.goal;
    const target = [0, 1, 2].map((k) => goal.target[k] - perPixel * (dx * right[k] - dy * up[k])) as unknown as Vec3;
    this.moveCamera({ ...goal, target }, true, 'user-interaction');
  }

  /**
   * Turns the camera by `dTheta` radians with no visitor behind it (the interaction prompt's wiggle): outside
   * orbit-sensitivity, inside the limits, and told as a camera-change from 'none'.
   */
  nudgeOrbit(dTheta: number): void {
    if (!this.motion || !this.framing) return;
    const goal = this.motion.goal;
    const orbit = clampOrbit({ theta: goal.theta + dTheta, phi: goal.phi, radius: goal.radius }, this.limits());
    this.moveCamera({ ...goal, ...orbit }, true, 'none');
  }

  private moveCamera(goal: CameraPose, direct: boolean, source: 'user-interaction' | 'none'): void {
    const motion = this.motion!;
    if (direct || this.opts.interpolationDecay <= 0) motion.shiftTo(goal);
    else motion.setGoal(goal);
    this.motionSource = source;
    this.invalidate();
    this.emit('camera-change', { source });
  }

  /** Auto-rotate's turn and the camera's approach to its goal over `dtMs`; whether the camera moved. */
  private advanceCamera(time: number, dtMs: number): boolean {
    const motion = this.motion;
    if (!motion) return false;
    let moved = false;
    // As on model-viewer, auto-rotate waits its delay after the scene arrives and after every interaction.
    const idleSince = Math.max(this.lastInteraction, this.framedAt ?? -Infinity);
    if (this.opts.autoRotate && time - idleSince > this.opts.autoRotateDelay && dtMs > 0) {
      const turn = (dtMs / 1000) * parseRotationPerSecond(this.opts.rotationPerSecond);
      const goal = motion.goal;
      motion.shiftTo({ ...goal, theta: goal.theta + turn });
      moved = true;
    }
    if (motion.step(dtMs, this.opts.interpolationDecay)) {
      moved = true;
      this.emit('camera-change', { source: this.motionSource });
    }
    return moved;
  }

  /** Whether the camera is still on its way to its goal. */
  get cameraMoving(): boolean {
    return !!this.motion?.moving;
  }

  /**
   * Tap-to-recentre (src/ui/tap-recentre.ts): the orbit turns about `point` from now on, or (null) about the
   * cameraTarget option's point again; the orbit's angles and distance stay.
   */
  recentre(point: Vec3 | null): void {
    if (!this.motion || !this.framing) return;
    try {
      const option = parseTarget(this.opts.cameraTarget);
      const target = point ?? (option === 'auto' ? this.framing.center : option);
      // The target glides there (interpolation-decay), as a camera-target change does.
      this.moveCamera({ ...this.motion.goal, target }, false, 'user-interaction');
    } catch (e) {
      this.fail(e);
    }
  }

  // ---- frames ---------------------------------------------------------------------------------------------

  /** Whether a frame can be drawn now: a scene (or its preview) with an order and what it needs. */
  get drawable(): boolean {
    return !!this.view?.ready && (this.stateNow === 'ready' || this.stateNow === 'preview');
  }

  /**
   * Advances time (auto-rotate, `autoRotate` false where the page asks for reduced motion) and keeps the sort
   * following the camera; returns whether a frame should be drawn (something changed, or `force`).
   */
  tick(time: number, force = false): boolean {
    const dt = this.lastTime ? Math.min(0.1, (time - this.lastTime) / 1000) : 0;
    this.lastTime = time;
    if (!this.view || (this.stateNow !== 'ready' && this.stateNow !== 'preview')) return false;
    if (this.advanceCamera(time, dt * 1000)) this.dirty = true;
    const camera = this.camera(1, 1);
    if (!camera) return false;
    this.scheduler?.update(cameraMatrices(camera, 0.01, 1e4).view);
    if (force) this.dirty = true;
    return this.dirty && this.view.ready;
  }

  /**
   * Whether the view keeps moving on its own, auto-rotating or on its way to a camera goal (the host should keep
   * asking for frames while it is visible).
   */
  get animating(): boolean {
    return (this.opts.autoRotate || this.cameraMoving) && (this.stateNow === 'ready' || this.stateNow === 'preview');
  }

  /**
   * Draws the view into `target` (a canvas's current texture, or any render-attachment texture of the device's
   * format); returns whether it drew (false before the scene, its order or its environment are in).
   */
  render(target: GPUTexture): boolean {
    const view = this.view;
    if (!view || !view.ready || !this.motion || !this.framing) return false;
    try {
      const camera = this.camera(target.width, target.height)!;
      const o = this.opts;
      const t0 = performance.now();
      const drew = view.render({
        camera,
        orientation: { up: this.upAxis(), yaw: (o.environmentRotationDeg * Math.PI) / 180 },
        settings: {
          view: o.debugView,
          background: this.frameBackground(),
          depthFar: 2 * (this.motion.current.radius + this.framing.sphereRadius),
          exposureEv: o.exposure > 0 ? Math.log2(o.exposure) : -30,
          toneMap: o.toneMapping,
          materialOverride: o.materialOverride,
        },
        output: target,
      });
      this.lastFrameMs = performance.now() - t0;
      this.dirty = false;
      // Lit frames of the whole scene count towards its one check; the check itself never waits on the GPU.
      if (drew && this.isReady && this.environment) this.suspect?.afterFrame(target, view.drawnGBuffer);
      if (this.stateNow === 'preview' && !this.previewShown) {
        this.previewShown = true;
        this.emit('preview', { splats: view.scene.count });
      }
      return true;
    } catch (e) {
      this.fail(e);
      return false;
    }
  }

  /**
   * The background to draw: the sky once the environment on screen has one; until then (a sky chosen after the scene
   * was lit builds first) the background drawn before, so the product stays on screen meanwhile.
   */
  private frameBackground(): Background {
    const asked = this.opts.skyboxImage !== null ? 'environment' : this.opts.background;
    if (asked === 'environment' && !this.environment?.value.sky)
      return this.drawnBackground === 'environment' ? null : this.drawnBackground;
    this.drawnBackground = asked;
    return asked;
  }

  /**
   * A frame as RGBA8 pixels (row-major, top row first), drawn now at `width` × `height` once the scene and its
   * environment are in; for tests, thumbnails and Node.
   */
  async snapshot(width: number, height: number): Promise<{ width: number; height: number; data: Uint8Array }> {
    // A device lost during the read: once more on the new device, after the recovery (a second loss rejects ready).
    for (let attempt = 0; ; attempt++) {
      await this.ready;
      await this.settled();
      // No device here: lost between the two (the next ready waits for the recovery).
      const gpu = this.gpu;
      if (gpu) {
        try {
          const frame = await this.snapshotOn(gpu, width, height);
          if (this.gpu === gpu) return frame;
        } catch (e) {
          if (!(await lostDuring(gpu.device, e))) throw e;
        }
      }
      if (attempt >= 2) throw readCutOff('snapshot');
    }
  }

  private async snapshotOn(
    gpu: ViewerGpu,
    width: number,
    height: number,
  ): Promise<{ width: number; height: number; data: Uint8Array }> {
    this.setViewSize(width, height);
    const texture = gpu.device.createTexture({
      label: 'viewer snapshot',
      size: [width, height],
      format: gpu.format,
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    try {
      this.dirty = true;
      if (!this.render(texture)) throw new RelightError('internal', 'the snapshot frame could not be drawn');
      const { readRgba8Texture } = await import('../gpu/read-rgba8-texture.ts');
      return { width, height, data: await readRgba8Texture(gpu.device, texture) };
    } finally {
      texture.destroy();
      this.dirty = true;
    }
  }

  // ---- reading the frame back (hotspots, picking: src/viewer/hotspot-geometry.ts) ---------------------------

  /** Whether a host reads depth back (hotspot occlusion, picking): `gbuffer="auto"` then draws the precise layout. */
  setDepthNeeded(needed: boolean): void {
    if (needed === this.depthNeeded) return;
    this.depthNeeded = needed;
    this.view?.setDepthNeeded(needed);
    this.invalidate();
  }

  /**
   * Reads the last frame's G-buffer at the pixels `pixels` names for the camera that frame was drawn with; resolves
   * with that camera and one sample per pixel (a frame or more later: it never waits on the GPU inside a frame), or
   * null where no relit G-buffer has been drawn (a colour scene keeps no depth or normal).
   */
  async readFrame(
    pixels: (camera: PinholeCamera) => readonly ProbePixel[],
  ): Promise<{ camera: PinholeCamera; depthFar: number; samples: GBufferPixel[] } | null> {
    const drawn = this.view?.drawnGBuffer;
    const gpu = this.gpu;
    // Lost, the view coming back on a new device: the host reads again once it drew a frame there.
    if (!gpu && this.recoveringRequest === this.request) throw readCutOff('reading the frame');
    if (!drawn || !gpu) return null;
    if (this.probe?.device !== gpu.device) this.probe = new GBufferProbe(gpu.device);
    let samples: GBufferPixel[];
    try {
      samples = await this.probe.read(drawn, pixels(drawn.camera));
    } catch (e) {
      throw (await lostDuring(gpu.device, e)) ? readCutOff('reading the frame') : e;
    }
    // Read on a device lost meanwhile: its values are not the frame's.
    if (this.gpu !== gpu) throw readCutOff('reading the frame');
    return { camera: drawn.camera, depthFar: drawn.depthFar, samples };
  }

  /**
   * The surface under image point (x, y) of the last frame drawn (its pixels, x right, y down): the camera ray's
   * point at the G-buffer's expected depth and the blended normal, in scene units; null where no splat covers the
   * pixel (α < MIN_COVERAGE) or nothing is drawn yet. Rejects with 'render-unsupported' where the frame keeps no
   * depth: a colour scene, or `gbuffer="compact"`.
   */
  async positionAndNormalFromPoint(x: number, y: number): Promise<{ position: Vec3; normal: Vec3 } | null> {
    if (!Number.isFinite(x) || !Number.isFinite(y))
      throw new RelightError('bad-option', `positionAndNormalFromPoint: x and y must be finite, got ${x}, ${y}`);
    if (this.view && !this.view.relit)
      throw new RelightError('render-unsupported', 'picking needs a relit scene: a colour scene keeps no depth');
    const read = await this.readFrame(() => [{ x, y }]);
    if (!read) return null;
    const [pixel] = read.samples;
    if (pixel.depthSum === null)
      throw new RelightError('render-unsupported', 'picking needs a G-buffer with depth: gbuffer="compact" keeps none');
    return surfaceAt(read.camera, x, y, pixel);
  }

  // ---- failure --------------------------------------------------------------------------------------------

  private asError(e: unknown): RelightError {
    return isRelightError(e) ? e : new RelightError('internal', e instanceof Error ? e.message : String(e));
  }

  private fail(e: unknown, options: { keepShowing?: boolean } = {}): void {
    const error = this.asError(e);
    const fatal = error.code !== 'bad-attribute' && error.code !== 'bad-option' && !options.keepShowing;
    if (fatal) {
      this.setState('failed');
      this.failure = error;
    }
    if (options.keepShowing) this.checkReady();
    else if (fatal) for (const w of this.readyWaiters.splice(0)) w.reject(error);
    this.emit('error', { code: error.code, message: error.message, fatal });
  }

  /** Stops the view with a host's own failure (the element's canvas gave no WebGPU context): state 'failed'. */
  abort(error: RelightError): void {
    this.fail(error);
  }

  /**
   * The device is gone, and everything on it with it. The first loss reloads the scene on a new device (the
   * environment and camera follow); a second in a row (src/viewer/device-loss.ts) stops the view with a fatal
   * 'device-lost'. Nothing of the old device is kept: its scene, environment reference and read-back probe go.
   */
  private deviceLost(reason: string): void {
    if (!this.gpu) return;
    this.gpu = null;
    this.scheduler = null;
    this.view?.destroy(); // freed with the device already; destroy() lets go of the JS side at once
    this.view = null;
    this.probe = null;
    this.suspect = null; // its probe and staging belong to the old device
    this.stopUncaptured?.();
    this.environment?.release(); // back to the old device's cache, which empties itself after the loss
    this.environment = null;
    this.wantedEnvironment = null;
    const cutOff = this.request;
    if (this.lossStreak.lost(performance.now()) === 'fatal') {
      const error = new RelightError('device-lost', `the GPU device was lost again, soon after a recovery (${reason})`);
      this.lossFailure = { request: cutOff, error };
      this.recoveringRequest = null;
      this.request++; // stops the load in flight: its promise rejects with `error`
      this.loader?.cancel();
      this.sceneComplete = false;
      this.settleAllEnvironments(error);
      this.fail(error);
      return;
    }
    // Nothing on screen (unloaded): nothing to bring back or tell; the next load asks for a new device.
    if (this.source === null) {
      this.lossStreak.reset();
      return;
    }
    this.emit('error', { code: 'device-lost', message: reason, fatal: false });
    this.emit('recovering', { reason });
    this.reloadAfterLoss = true;
    const reload = this.load(this.source);
    this.recovery = { request: cutOff, reload };
    const request = this.request;
    reload.then(
      () => {
        this.lossStreak.recovered(performance.now());
        if (this.recoveringRequest === request) this.recoveringRequest = null;
      },
      (e: unknown) => {
        // A newer load took over (its environment requests settle the waiters); any other failure settles them now.
        if (this.recoveringRequest !== request) return;
        this.recoveringRequest = null;
        this.settleAllEnvironments(this.asError(e));
      },
    );
  }

  /** Settles every setEnvironment() still waiting: rejected with `error`. */
  private settleAllEnvironments(error: RelightError): void {
    for (const w of this.environmentWaiters.splice(0)) w.reject(error);
  }

  /**
   * Releases the scene, its environment and the loader's worker (a load in flight rejects with 'aborted'); a later
   * load() starts again.
   */
  dispose(): void {
    this.request++;
    this.teardownScene();
    this.stopLost?.();
    this.stopLost = null;
    this.stopUncaptured?.();
    this.gpu = null; // the next load asks for the device again, and listens for its loss again
    this.source = null;
    this.loader?.dispose();
    this.loader = null;
    for (const w of this.readyWaiters.splice(0)) w.reject(new RelightError('aborted', 'the viewer was disposed'));
    this.setState('idle');
  }
}

/**
 * A reader's refusal of more splats than the budget: 'scene-too-large' where the budget was below the readers' own
 * hostile-file guard (DEFAULT_MAX_SPLATS), naming where the budget came from.
 */
function overBudget(e: unknown, budget: SplatBudget | null): unknown {
  if (!budget || budget.maxSplats >= DEFAULT_MAX_SPLATS || !isRelightError(e)) return e;
  if (e.code !== 'ply-too-many-splats' && e.code !== 'format-too-many-splats') return e;
  const from = budget.maxSplatsSource === 'page' ? "the page's max-splats" : "this device's default budget";
  return new RelightError('scene-too-large', `${e.message} (${from} is ${budget.maxSplats} splats)`);
}

/** The bytes of a source as the viewer's own Uint8Array (the caller's buffer is never transferred away). */
function ownedBytes(source: Exclude<ViewerSource, string>): ViewerSource {
  if (source instanceof Uint8Array) return source.slice();
  if (source instanceof ArrayBuffer) return new Uint8Array(source.slice(0));
  return 'bytes' in source ? new Uint8Array(source.bytes.slice(0)) : source;
}

/** What the loader is asked for; bytes are copied per load, since the worker takes them. */
function loadSource(source: ViewerSource, credentials: RequestCredentials): LoadSource {
  if (typeof source === 'string') return { url: source, credentials };
  if (source instanceof Uint8Array) return { bytes: source.slice().buffer };
  if (source instanceof ArrayBuffer) return { bytes: source.slice(0) };
  return 'bytes' in source ? { bytes: source.bytes.slice(0) } : { credentials, ...source };
}
