// The product-page demo (index.html): a shop's product page around one <relight-viewer>. The product list sets the
// scene, title, price, description and hotspots (demo/catalogue.ts); the environment thumbnails (committed WebPs
// from scripts/make-hdri-thumbnails.ts) switch the lighting and follow switches made through the API; a photo
// picked or dropped lights the product; the Developer panel holds the viewer's settings, scene files, progress and
// frame time. All DOM code of the demo lives here; the element does the rest.
import '../src/ui/index.ts';
import {
  BUNDLED_HDRIS,
  type RelightViewerElement,
  type RelightViewerErrorDetail,
  type RelightViewerProgressDetail,
} from '../src/ui/index.ts';
import { DEBUG_VIEWS } from '../src/viewer/index.ts';
import { PRODUCTS, type Product } from './catalogue.ts';

const $ = <T extends HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`demo: #${id} missing from index.html`);
  return el as T;
};

const viewer = $<RelightViewerElement>('viewer');
const ui = {
  drop: $<HTMLElement>('drop-overlay'),
  title: $<HTMLElement>('title'),
  price: $<HTMLElement>('price'),
  description: $<HTMLElement>('description'),
  picker: $<HTMLElement>('env-picker'),
  photoInput: $<HTMLInputElement>('photo-input'),
  photoStatus: $<HTMLElement>('photo-status'),
  products: $<HTMLElement>('products'),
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
  file: $<HTMLInputElement>('file-input'),
  progress: $<HTMLProgressElement>('progress'),
  progressText: $<HTMLElement>('progress-text'),
  error: $<HTMLElement>('error'),
  errorCode: $<HTMLElement>('error-code'),
  errorMessage: $<HTMLElement>('error-message'),
  stats: $<HTMLElement>('stats'),
};

const SHOP = 'Atelier Rouge';

// ---- products: title, price, description and hotspots follow the scene ---------------------------------------

function setRadio(group: HTMLElement, matches: (b: HTMLButtonElement) => boolean): void {
  for (const b of group.querySelectorAll('button')) b.setAttribute('aria-checked', String(matches(b)));
}

/** The hotspots of the product, as the element's `hotspot-*` slots (data-position / data-normal in scene units). */
function showHotspots(product: Product): void {
  for (const old of viewer.querySelectorAll('[slot^="hotspot-"]')) old.remove();
  for (const h of product.hotspots) {
    const button = document.createElement('button');
    button.type = 'button';
    button.className = 'hotspot';
    button.slot = `hotspot-${h.id}`;
    button.dataset.position = h.position.join(' ');
    button.dataset.normal = h.normal.join(' ');
    button.textContent = h.label;
    viewer.append(button);
  }
}

function showProduct(product: Product): void {
  ui.title.textContent = product.title;
  ui.price.textContent = product.price;
  ui.description.textContent = product.description;
  document.title = `${product.title} · ${SHOP} (relight-viewer demo)`;
  viewer.setAttribute('alt', product.alt);
  showHotspots(product);
  setRadio(ui.products, (b) => b.dataset.src === product.src);
  if (viewer.getAttribute('src') !== product.src) viewer.setAttribute('src', product.src);
}

for (const product of PRODUCTS) {
  const button = document.createElement('button');
  button.type = 'button';
  button.setAttribute('role', 'radio');
  button.dataset.src = product.src;
  const name = document.createElement('span');
  name.textContent = product.title;
  const price = document.createElement('span');
  price.className = 'muted';
  price.textContent = product.price;
  button.append(name, price);
  button.addEventListener('click', () => showProduct(product));
  ui.products.append(button);
}
showProduct(PRODUCTS.find((p) => p.src === viewer.getAttribute('src')) ?? PRODUCTS[0]);

// ---- environments: thumbnails, and the picker follows the viewer -------------------------------------------

for (const name of BUNDLED_HDRIS) {
  const button = document.createElement('button');
  button.type = 'button';
  button.setAttribute('role', 'radio');
  button.dataset.env = name;
  const image = document.createElement('img');
  image.src = `hdri/thumbnails/${name}.webp`;
  image.width = 96;
  image.height = 48;
  image.alt = '';
  const label = document.createElement('span');
  label.textContent = name;
  button.append(image, label);
  button.addEventListener('click', () => {
    ui.photoStatus.textContent = '';
    void viewer.setEnvironment(name);
  });
  ui.picker.append(button);
}

/** Checks the thumbnail of the environment on screen; none while the product is lit by the visitor's photo. */
function followEnvironment(key: string | null): void {
  const fromBytes = key?.startsWith('bytes:') ?? false;
  const name = viewer.getAttribute('environment-image');
  setRadio(ui.picker, (b) => !fromBytes && b.dataset.env === name);
}
followEnvironment(null);
viewer.addEventListener('environment-change', (e) => followEnvironment(e.detail.key));

// ---- "light it with your own photo": file picker and drop -----------------------------------------------------

const ENVIRONMENT_FILE = /\.(hdr|exr|jpe?g|png|webp|avif)$/i;

/** What the visitor reads when the photo cannot light the product (the code goes to the Developer panel). */
const PHOTO_REFUSED = 'This photo could not be used as lighting. Try another one, ideally a 360° panorama.';

async function lightWithPhoto(file: File): Promise<void> {
  ui.photoStatus.classList.remove('refused');
  ui.photoStatus.textContent = `Lighting the product with ${file.name}…`;
  try {
    await viewer.setEnvironment(new Uint8Array(await file.arrayBuffer()));
    ui.photoStatus.textContent = `Lit by your photo, ${file.name}.`;
  } catch (e) {
    ui.photoStatus.classList.add('refused');
    ui.photoStatus.textContent = PHOTO_REFUSED;
    showError(e);
  }
}

ui.photoInput.addEventListener('change', () => {
  const file = ui.photoInput.files?.[0];
  if (file) void lightWithPhoto(file);
  ui.photoInput.value = '';
});

function openFiles(files: Iterable<File>): void {
  for (const file of files) {
    if (ENVIRONMENT_FILE.test(file.name)) void lightWithPhoto(file);
    // Any other file is taken for a scene: the loader recognises every splat format by its bytes, and a blob URL of
    // the file streams through the same worker path as a URL.
    else viewer.setAttribute('src', URL.createObjectURL(file));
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

// ---- Developer panel ----------------------------------------------------------------------------------------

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

function showError(e: unknown): void {
  const code = typeof e === 'object' && e !== null && 'code' in e ? String(e.code) : 'error';
  ui.errorCode.textContent = code;
  ui.errorMessage.textContent = e instanceof Error ? e.message : String(e);
  ui.error.hidden = false;
}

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
  if (!(ui.stats.closest('details') as HTMLDetailsElement).open) return;
  ui.stats.textContent = `last frame: ${viewer.frameTimeMs.toFixed(2)} ms to record (CPU) · camera ${viewer.getCameraOrbit().toString()}`;
}, 500);
