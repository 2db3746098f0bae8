// Loader demo (index.html): scene picker / drag-and-drop → loader worker → SplatBuffers → depth sort on view
// change → point preview. No relighting: that renderer comes later. All DOM code lives in demo/.
//
// Rendering is on demand: a frame is drawn only when the camera, the canvas size, a setting or the sorted
// order changed (no rAF loop while idle).
import {
  RelightError,
  SortScheduler,
  SplatBuffers,
  SplatLoader,
  bytesPerSplat,
  isRelightError,
  startLoaderWorker,
  type DrawOrder,
  type LoadProgress,
  type LoadResult,
  type LoadSource,
  type SortPrecision,
} from '../src/index.ts';
import { PointPreviewPass } from '../src/render/point-preview-pass.ts';
import { OrbitCamera, type UpDirection } from './orbit-camera.ts';

// ---------------------------------------------------------------------------------------------------------
// DOM

const $ = <T extends HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`demo: #${id} missing from index.html`);
  return el as T;
};

const ui = {
  canvas: $<HTMLCanvasElement>('canvas'),
  viewport: $<HTMLElement>('viewport'),
  viewportMessage: $<HTMLElement>('viewport-message'),
  dropOverlay: $<HTMLElement>('drop-overlay'),
  sceneSelect: $<HTMLSelectElement>('scene-select'),
  fileInput: $<HTMLInputElement>('file-input'),
  progress: $<HTMLProgressElement>('progress'),
  progressText: $<HTMLElement>('progress-text'),
  error: $<HTMLElement>('error'),
  errorCode: $<HTMLElement>('error-code'),
  errorMessage: $<HTMLElement>('error-message'),
  sceneName: $<HTMLElement>('scene-name'),
  summary: $<HTMLTableElement>('summary'),
  sortStats: $<HTMLTableElement>('sort-stats'),
  pointSize: $<HTMLInputElement>('point-size'),
  pointSizeValue: $<HTMLOutputElement>('point-size-value'),
  cameraUp: $<HTMLSelectElement>('camera-up'),
  renderStats: $<HTMLElement>('render-stats'),
};

const mb = (bytes: number): string => (bytes / 1e6).toFixed(bytes < 1e7 ? 2 : 1);
const num = (t: number): string => t.toFixed(t < 10 ? 1 : 0);
const ms = (t: number): string => `${num(t)} ms`;
const int = (n: number): string => n.toLocaleString('en-US');

function fillTable(table: HTMLTableElement, rows: readonly (readonly [string, string])[]): void {
  const body = document.createElement('tbody');
  for (const [key, value] of rows) {
    const tr = body.insertRow();
    tr.insertCell().textContent = key;
    tr.insertCell().textContent = value;
  }
  table.replaceChildren(body);
}

function showError(e: unknown): void {
  const code = isRelightError(e) ? e.code : 'internal';
  const message = e instanceof Error ? e.message : String(e);
  ui.errorCode.textContent = code;
  ui.errorMessage.textContent = message;
  ui.error.hidden = false;
  console.warn(`[demo] ${code}: ${message}`);
}

function clearError(): void {
  ui.error.hidden = true;
}

function showProgress(p: LoadProgress): void {
  ui.progress.value = p.totalBytes ? p.loadedBytes / p.totalBytes : 0;
  if (!p.totalBytes) ui.progress.removeAttribute('value'); // indeterminate without a length
  const bytes = p.totalBytes ? `${mb(p.loadedBytes)} / ${mb(p.totalBytes)} MB` : `${mb(p.loadedBytes)} MB`;
  ui.progressText.textContent = `${bytes} · ${int(p.splats)} splats`;
}

// Safety net: nothing below is meant to throw past its own try/catch, but if something does, it lands
// in the error box rather than as an uncaught error.
window.addEventListener('unhandledrejection', (event) => {
  event.preventDefault();
  showError(event.reason);
});
window.addEventListener('error', (event) => {
  event.preventDefault();
  showError(event.error ?? event.message);
});

// ---------------------------------------------------------------------------------------------------------
// Loader with sort timing

interface SortTiming {
  workerMs: number;
  roundTripMs: number;
  visible: number;
}

/** SplatLoader that records each sort's timing. */
class TimedLoader extends SplatLoader {
  lastSort: SortTiming | null = null;
  sortsCompleted = 0;

  override sort(...args: Parameters<SplatLoader['sort']>): ReturnType<SplatLoader['sort']> {
    const t0 = performance.now();
    return super.sort(...args).then((result) => {
      this.sortsCompleted++;
      this.lastSort = { workerMs: result.milliseconds, roundTripMs: performance.now() - t0, visible: result.visible };
      return result;
    });
  }
}

// ---------------------------------------------------------------------------------------------------------
// State

interface Gpu {
  device: GPUDevice;
  context: GPUCanvasContext;
  format: GPUTextureFormat;
}

interface ActiveScene {
  readonly name: string;
  readonly result: LoadResult;
  readonly loadMs: number;
  readonly buffers: SplatBuffers | null;
  readonly pass: PointPreviewPass | null;
  scheduler: SortScheduler;
}

const camera = new OrbitCamera();
let loader: TimedLoader | null = null;
let gpu: Gpu | null = null;
let active: ActiveScene | null = null;
let precision: SortPrecision = 'precise';
let defaultUp: UpDirection = '+z';
/** Increases with every load request; a finished load that is no longer the latest is dropped. */
let generation = 0;
let renders = 0;
let frameRequested = false;

// ---------------------------------------------------------------------------------------------------------
// GPU

async function initGpu(): Promise<Gpu | null> {
  if (!navigator.gpu) {
    showViewportMessage('WebGPU is not available in this browser: the loader still runs, the preview cannot.');
    return null;
  }
  try {
    const adapter = await navigator.gpu.requestAdapter();
    if (!adapter) throw new Error('no WebGPU adapter');
    // Safari-like device: no optional features, default limits.
    const device = await adapter.requestDevice({ label: 'relight demo' });
    device.addEventListener('uncapturederror', (event) => showError(new Error((event as GPUUncapturedErrorEvent).error.message)));
    void device.lost.then((info) => {
      if (info.reason === 'destroyed') return;
      gpu = null;
      showError(new RelightError('device-lost', `GPU device lost: ${info.message}`));
      showViewportMessage('The GPU device was lost; reload the page.');
    });
    const context = ui.canvas.getContext('webgpu');
    if (!context) throw new Error('canvas.getContext("webgpu") returned null');
    const format = navigator.gpu.getPreferredCanvasFormat();
    context.configure({ device, format, alphaMode: 'opaque' });
    return { device, context, format };
  } catch (e) {
    showViewportMessage(`WebGPU failed to start (${e instanceof Error ? e.message : String(e)}): no preview.`);
    return null;
  }
}

function showViewportMessage(text: string): void {
  ui.viewportMessage.textContent = text;
  ui.viewportMessage.hidden = false;
}

// ---------------------------------------------------------------------------------------------------------
// Rendering

function requestRender(): void {
  if (frameRequested) return;
  frameRequested = true;
  requestAnimationFrame(() => {
    frameRequested = false;
    render();
  });
}

function render(): void {
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  const width = Math.max(1, Math.round(ui.canvas.clientWidth * dpr));
  const height = Math.max(1, Math.round(ui.canvas.clientHeight * dpr));
  if (ui.canvas.width !== width || ui.canvas.height !== height) {
    ui.canvas.width = width;
    ui.canvas.height = height;
  }
  camera.aspect = width / height;
  camera.update();
  // The view drives the sort; the scheduler ignores views that keep the depth order.
  active?.scheduler.update(camera.view);
  if (!gpu) return;
  renders++;
  const encoder = gpu.device.createCommandEncoder({ label: 'demo frame' });
  const target = gpu.context.getCurrentTexture().createView();
  if (active?.pass) {
    active.pass.pointSize = Number(ui.pointSize.value) * dpr;
    active.pass.encode(encoder, target, camera.viewProjection, { width, height });
  } else {
    encoder.beginRenderPass({ colorAttachments: [{ view: target, clearValue: { r: 0.09, g: 0.095, b: 0.105, a: 1 }, loadOp: 'clear', storeOp: 'store' }] }).end();
  }
  gpu.device.queue.submit([encoder.finish()]);
  ui.renderStats.textContent = `${int(renders)} frames rendered (only on change) · ${width}×${height} px`;
}

// ---------------------------------------------------------------------------------------------------------
// Loading

/** Default camera up for the loader's axis guess. The guess names an axis, not a sign: Z-up data
 * (Blender, Ref-Gaussian synthetic sets) is +Z up; Y-up is taken as +Y for Ref-Gaussian (OpenGL-style
 * synthetic scenes) and as −Y for plain 3DGS/2DGS, which come from COLMAP (image y points down). */
function upFor(result: LoadResult): UpDirection {
  if (result.scene.upAxis === 'z') return '+z';
  return result.scene.kind === 'ref-gaussian' ? '+y' : '-y';
}

function cameraUp(): UpDirection {
  const v = ui.cameraUp.value;
  return v === '+y' || v === '-y' || v === '+z' || v === '-z' ? v : defaultUp;
}

const upLabel = (up: UpDirection): string => up.replace('-', '−').toUpperCase();

function newScheduler(result: LoadResult): SortScheduler {
  const scheduler: SortScheduler = new SortScheduler(loader!, result.sceneId, result.scene.count, {
    precision,
    near: camera.near,
    onOrder: (order) => onOrder(scheduler, order),
  });
  return scheduler;
}

function onOrder(scheduler: SortScheduler, order: DrawOrder): void {
  if (!active || active.scheduler !== scheduler) return; // from a replaced scene or precision
  // The order buffer goes back to the worker on the next sort, so upload it now.
  active.buffers?.setOrder(order.indices, order.visible);
  showSortStats();
  requestRender();
}

function showSortStats(): void {
  const t = loader?.lastSort;
  if (!t) return;
  fillTable(ui.sortStats, [
    ['last sort', `${ms(t.workerMs)} worker · ${ms(t.roundTripMs)} round trip`],
    ['visible', `${int(t.visible)} splats · ${int(loader!.sortsCompleted)} sort${loader!.sortsCompleted === 1 ? '' : 's'} so far`],
  ]);
}

function showSummary(scene: ActiveScene): void {
  const { scene: s, timings } = scene.result;
  const perSplat = bytesPerSplat(s.kind, s.shDegree);
  fillTable(ui.summary, [
    ['kind', s.kind],
    ['splats', int(s.count)],
    ['SH degree', `${s.shDegree} (uploaded)`],
    ['material', s.kind === 'ref-gaussian' ? 'yes (reflectance, roughness, F0)' : 'no'],
    ['up axis', `${s.upAxis} (guess) · camera up ${upLabel(cameraUp())}`],
    ['dropped', `${int(s.dropped.nan)} non-finite · ${int(s.dropped.zeroQuaternion)} zero quaternion`],
    ['saturated logits', int(s.saturatedLogits)],
    ['GPU per splat', `${perSplat} B`],
    ['GPU memory', scene.buffers ? `${mb(scene.buffers.byteSize)} MB` : `${mb(perSplat * s.count)} MB (not uploaded)`],
    ['file size', `${mb(s.sourceBytes)} MB`],
    ['worker steps', `parse ${num(timings.fetchAndParseMs)} · pack ${num(timings.packMs)} · reorder ${ms(timings.reorderMs)}`],
    ['load total', `${ms(scene.loadMs)} (incl. transfer)`],
  ]);
  ui.sceneName.textContent = scene.name;
}

async function load(name: string, source: LoadSource | (() => Promise<LoadSource>)): Promise<void> {
  const gen = ++generation;
  clearError();
  if (!loader) return;
  ui.progress.value = 0;
  ui.progressText.textContent = `loading ${name}…`;
  const t0 = performance.now();
  let result: LoadResult;
  try {
    const src = typeof source === 'function' ? await source() : source;
    if (gen !== generation) return;
    result = await loader.load(src, { onProgress: (p) => gen === generation && showProgress(p) });
  } catch (e) {
    // A newer load cancels this one (code 'aborted'): that is the user's own doing, not an error.
    if (gen === generation) {
      showError(e);
      ui.progressText.textContent = 'failed';
    }
    return;
  }
  if (gen !== generation) return;
  const loadMs = performance.now() - t0;
  showProgress({ loadedBytes: result.scene.sourceBytes, totalBytes: result.scene.sourceBytes, splats: result.scene.count });

  active?.pass?.destroy();
  active?.buffers?.destroy();
  active = null;
  let buffers: SplatBuffers | null = null;
  let pass: PointPreviewPass | null = null;
  if (gpu) {
    try {
      buffers = new SplatBuffers(gpu.device, result.scene);
      pass = await PointPreviewPass.create(gpu.device, gpu.format, buffers);
    } catch (e) {
      showError(e);
      buffers?.destroy();
      buffers = null;
    }
  }
  if (gen !== generation) {
    pass?.destroy();
    buffers?.destroy();
    return;
  }
  defaultUp = upFor(result);
  camera.frame(result.scene.bounds.min, result.scene.bounds.max, cameraUp());
  active = { name, result, loadMs, buffers, pass, scheduler: newScheduler(result) };
  showSummary(active);
  requestRender();
}

function loadUrl(path: string): void {
  const label = path.replace(/^.*\//, '');
  // Absolute URL: a relative one would resolve against the worker's script URL, not this page.
  void load(label, { url: new URL(path, document.baseURI).href });
}

function loadFile(file: File): void {
  void load(file.name, async () => ({ bytes: await file.arrayBuffer() }));
}

// ---------------------------------------------------------------------------------------------------------
// Input

function bindInput(): void {
  ui.sceneSelect.addEventListener('change', () => loadUrl(ui.sceneSelect.value));
  ui.fileInput.addEventListener('change', () => {
    const file = ui.fileInput.files?.[0];
    if (file) loadFile(file);
    ui.fileInput.value = '';
  });

  // Drag and drop anywhere on the page.
  let dragDepth = 0;
  window.addEventListener('dragenter', (e) => {
    if (!e.dataTransfer?.types.includes('Files')) return;
    dragDepth++;
    ui.dropOverlay.hidden = false;
  });
  window.addEventListener('dragleave', () => {
    dragDepth = Math.max(0, dragDepth - 1);
    if (dragDepth === 0) ui.dropOverlay.hidden = true;
  });
  window.addEventListener('dragover', (e) => {
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
  });
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    dragDepth = 0;
    ui.dropOverlay.hidden = true;
    const file = e.dataTransfer?.files[0];
    if (file) loadFile(file);
  });

  // Orbit: drag; zoom: wheel; reset: double-click.
  let drag: { id: number; x: number; y: number } | null = null;
  ui.canvas.addEventListener('pointerdown', (e) => {
    if (drag) return;
    drag = { id: e.pointerId, x: e.clientX, y: e.clientY };
    ui.canvas.setPointerCapture(e.pointerId);
    ui.canvas.classList.add('dragging');
  });
  ui.canvas.addEventListener('pointermove', (e) => {
    if (!drag || e.pointerId !== drag.id) return;
    const scale = (2 * Math.PI) / Math.max(300, ui.canvas.clientWidth);
    camera.orbit(-(e.clientX - drag.x) * scale, (e.clientY - drag.y) * scale);
    drag.x = e.clientX;
    drag.y = e.clientY;
    requestRender();
  });
  const endDrag = (e: PointerEvent): void => {
    if (!drag || e.pointerId !== drag.id) return;
    drag = null;
    ui.canvas.classList.remove('dragging');
  };
  ui.canvas.addEventListener('pointerup', endDrag);
  ui.canvas.addEventListener('pointercancel', endDrag);
  ui.canvas.addEventListener(
    'wheel',
    (e) => {
      e.preventDefault();
      const lines = e.deltaMode === WheelEvent.DOM_DELTA_LINE ? 16 : e.deltaMode === WheelEvent.DOM_DELTA_PAGE ? 400 : 1;
      camera.zoom(Math.exp(e.deltaY * lines * 0.0015));
      requestRender();
    },
    { passive: false },
  );
  ui.canvas.addEventListener('dblclick', () => {
    if (!active) return;
    camera.frame(active.result.scene.bounds.min, active.result.scene.bounds.max, cameraUp());
    requestRender();
  });

  for (const radio of document.querySelectorAll<HTMLInputElement>('input[name="precision"]')) {
    radio.addEventListener('change', () => {
      if (!radio.checked) return;
      precision = radio.value === 'fast' ? 'fast' : 'precise';
      void switchPrecision();
    });
  }
  ui.pointSize.addEventListener('input', () => {
    ui.pointSizeValue.textContent = `${ui.pointSize.value} px`;
    requestRender();
  });
  ui.cameraUp.addEventListener('change', () => {
    camera.up = cameraUp();
    if (active) showSummary(active);
    requestRender();
  });
  new ResizeObserver(() => requestRender()).observe(ui.canvas);
}

/** A scheduler has one precision: replace it, and sort again for the current view. */
async function switchPrecision(): Promise<void> {
  const scene = active;
  if (!scene || !loader) return;
  if (active !== scene) return;
  scene.scheduler = newScheduler(scene.result);
  requestRender();
}

// ---------------------------------------------------------------------------------------------------------
// Start

async function main(): Promise<void> {
  bindInput();
  try {
    loader = new TimedLoader(startLoaderWorker());
  } catch (e) {
    showError(e);
    return;
  }
  gpu = await initGpu();
  requestRender();

  // Mark built-in scenes that are not on the server (npm start generates them; guitar needs ../shared).
  void Promise.all(
    [...ui.sceneSelect.options].map(async (option) => {
      try {
        const res = await fetch(option.value, { method: 'HEAD' });
        if (!res.ok) throw new Error(String(res.status));
      } catch {
        option.textContent += ' — not found';
      }
    }),
  );

  const requested = new URLSearchParams(location.search).get('scene');
  const initial = [...ui.sceneSelect.options].find((o) => o.value === `scenes/${requested}.ply`) ?? ui.sceneSelect.options[0]!;
  ui.sceneSelect.value = initial.value;
  loadUrl(initial.value);
}

void main().catch(showError);
