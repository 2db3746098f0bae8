// The product-page demo (index.html): one <relight-viewer> with an environment picker (thumbnails drawn from the
// bundled HDRIs), rotation and exposure sliders, mode, debug view and material override, drag-and-drop of a splat file (any supported format)
// scene or an .hdr environment, a progress bar and a frame-time readout. All DOM code of the demo lives here; the
// element does the rest.
import '../src/ui/index.ts';
import {
  BUNDLED_HDRIS,
  type RelightViewerElement,
  type RelightViewerErrorDetail,
  type RelightViewerProgressDetail,
} from '../src/ui/index.ts';
import { DEBUG_VIEWS, decodeRgbe } from '../src/viewer/index.ts';

const $ = <T extends HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`demo: #${id} missing from index.html`);
  return el as T;
};

const viewer = $<RelightViewerElement>('viewer');
const ui = {
  stage: $<HTMLElement>('stage'),
  drop: $<HTMLElement>('drop-overlay'),
  picker: $<HTMLElement>('env-picker'),
  rotation: $<HTMLInputElement>('rotation'),
  rotationValue: $<HTMLOutputElement>('rotation-value'),
  exposure: $<HTMLInputElement>('exposure'),
  exposureValue: $<HTMLOutputElement>('exposure-value'),
  background: $<HTMLSelectElement>('background'),
  mode: $<HTMLSelectElement>('mode'),
  debugView: $<HTMLSelectElement>('debug-view'),
  trained: $<HTMLInputElement>('trained'),
  roughness: $<HTMLInputElement>('roughness'),
  reflectance: $<HTMLInputElement>('reflectance'),
  scene: $<HTMLSelectElement>('scene-select'),
  file: $<HTMLInputElement>('file-input'),
  progress: $<HTMLProgressElement>('progress'),
  progressText: $<HTMLElement>('progress-text'),
  error: $<HTMLElement>('error'),
  errorCode: $<HTMLElement>('error-code'),
  errorMessage: $<HTMLElement>('error-message'),
  stats: $<HTMLElement>('stats'),
};

// ---- environment picker with thumbnails --------------------------------------------------------------------

/** A small tone-mapped (Reinhard, sRGB) preview of an equirect, drawn once per HDRI. */
async function thumbnail(name: string, canvas: HTMLCanvasElement): Promise<void> {
  const bytes = new Uint8Array(await (await fetch(`hdri/${name}.hdr`)).arrayBuffer());
  const image = decodeRgbe(bytes);
  const w = canvas.width,
    h = canvas.height;
  const out = new ImageData(w, h);
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const sx = Math.floor(((x + 0.5) / w) * image.width),
        sy = Math.floor(((y + 0.5) / h) * image.height);
      for (let c = 0; c < 3; c++) {
        const v = image.data[(sy * image.width + sx) * 3 + c];
        const t = v / (1 + v);
        out.data[(y * w + x) * 4 + c] = Math.round(255 * (t <= 0.0031308 ? 12.92 * t : 1.055 * t ** (1 / 2.4) - 0.055));
      }
      out.data[(y * w + x) * 4 + 3] = 255;
    }
  }
  canvas.getContext('2d')!.putImageData(out, 0, 0);
}

function selectEnvironment(name: string | null): void {
  for (const b of ui.picker.querySelectorAll('button')) b.setAttribute('aria-checked', String(b.dataset.env === name));
}

for (const name of BUNDLED_HDRIS) {
  const button = document.createElement('button');
  button.type = 'button';
  button.setAttribute('role', 'radio');
  button.dataset.env = name;
  button.title = name;
  const canvas = document.createElement('canvas');
  canvas.width = 96;
  canvas.height = 48;
  const label = document.createElement('span');
  label.textContent = name;
  button.append(canvas, label);
  button.addEventListener('click', () => {
    selectEnvironment(name);
    void viewer.setEnvironment(name);
  });
  ui.picker.append(button);
  void thumbnail(name, canvas).catch(() => undefined);
}
selectEnvironment(viewer.getAttribute('environment-image'));

// ---- settings -----------------------------------------------------------------------------------------------

for (const view of DEBUG_VIEWS) ui.debugView.add(new Option(view, view));

ui.rotation.addEventListener('input', () => {
  viewer.setAttribute('environment-rotation', ui.rotation.value);
  ui.rotationValue.textContent = `${ui.rotation.value}°`;
});
ui.exposure.addEventListener('input', () => {
  viewer.setAttribute('exposure', String(2 ** Number(ui.exposure.value)));
  ui.exposureValue.textContent = `${Number(ui.exposure.value).toFixed(1)} EV`;
});
ui.background.addEventListener('change', () => viewer.setAttribute('background', ui.background.value));
ui.mode.addEventListener('change', () => viewer.setAttribute('mode', ui.mode.value));
ui.debugView.addEventListener('change', () => viewer.setAttribute('debug-view', ui.debugView.value));

function applyMaterial(): void {
  const trained = ui.trained.checked;
  ui.roughness.disabled = ui.reflectance.disabled = trained;
  viewer.materialOverride = trained
    ? null
    : { roughness: Number(ui.roughness.value), reflectance: Number(ui.reflectance.value) };
}
for (const input of [ui.trained, ui.roughness, ui.reflectance]) input.addEventListener('input', applyMaterial);

ui.scene.addEventListener('change', () => viewer.setAttribute('src', ui.scene.value));

// ---- files: picker and drag-and-drop -----------------------------------------------------------------------

function openFiles(files: Iterable<File>): void {
  for (const file of files) {
    const name = file.name.toLowerCase();
    if (name.endsWith('.hdr')) {
      selectEnvironment(null);
      void file.arrayBuffer().then((b) => viewer.setEnvironment(b));
    } else {
      // Any other file is taken for a scene: the loader recognises PLY, compressed PLY, SPZ, .splat, SOG and glTF by
      // their bytes. The element loads URLs: a blob URL of the dropped file streams through the same worker path.
      viewer.setAttribute('src', URL.createObjectURL(file));
    }
  }
}
ui.file.addEventListener('change', () => ui.file.files && openFiles(ui.file.files));
window.addEventListener('dragover', (e: DragEvent) => {
  e.preventDefault();
  ui.drop.hidden = false;
});
window.addEventListener('dragleave', (e: DragEvent) => {
  if (e.relatedTarget === null) ui.drop.hidden = true;
});
window.addEventListener('drop', (e: DragEvent) => {
  e.preventDefault();
  ui.drop.hidden = true;
  if (e.dataTransfer?.files) openFiles(e.dataTransfer.files);
});

// ---- progress, errors, frame time --------------------------------------------------------------------------

viewer.addEventListener('progress', (e) => {
  const p: RelightViewerProgressDetail = e.detail;
  if (p.totalBytes) ui.progress.value = p.loadedBytes / p.totalBytes;
  else ui.progress.removeAttribute('value');
  ui.progressText.textContent = `${(p.loadedBytes / 1e6).toFixed(2)}${p.totalBytes ? ` / ${(p.totalBytes / 1e6).toFixed(2)}` : ''} MB`;
  ui.error.hidden = true;
});
viewer.addEventListener('load', (e) => {
  const d = e.detail;
  ui.progress.value = 1;
  ui.progressText.textContent = `${d.splats.toLocaleString('en')} splats (${d.kind})`;
});
viewer.addEventListener('error', (e) => {
  const d: RelightViewerErrorDetail = e.detail;
  ui.errorCode.textContent = d.code;
  ui.errorMessage.textContent = d.message;
  ui.error.hidden = false;
});
setInterval(() => {
  ui.stats.textContent = `last frame: ${viewer.frameTimeMs.toFixed(2)} ms to record (CPU) · camera ${viewer.getCameraOrbit().toString()}`;
}, 500);
