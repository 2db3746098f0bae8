// The grid demo (grid.html): twelve <relight-viewer>s sharing one GPUDevice and the environment cache; the ones
// below the first rows load lazily. ?count=N changes the number, ?mode= the shading mode (the end-to-end tests use both).
import '../src/ui/index.ts';
import { BUNDLED_HDRIS } from '../src/ui/index.ts';

const SCENES = ['scenes/product.ply', 'scenes/spheres.ply', 'scenes/chrome-sphere.ply'];
const count = Math.max(1, Math.min(48, Number(new URLSearchParams(location.search).get('count') ?? 12) || 12));
// ?mode=reference: the reference profile builds in a fraction of the studio one's time on a software rasteriser.
const mode = new URLSearchParams(location.search).get('mode');
const grid = document.getElementById('grid')!;
for (let i = 0; i < count; i++) {
  const figure = document.createElement('figure');
  const viewer = document.createElement('relight-viewer');
  viewer.setAttribute('src', SCENES[i % SCENES.length]);
  viewer.setAttribute('environment-image', BUNDLED_HDRIS[i % 4]);
  viewer.setAttribute('background', 'white');
  if (mode) viewer.setAttribute('mode', mode);
  viewer.setAttribute('camera-controls', '');
  // Twelve wiggling prompts at once would be noise: the product page (index.html) shows one.
  viewer.setAttribute('interaction-prompt', 'none');
  viewer.setAttribute('camera-orbit', `${30 * i}deg 70deg 105%`);
  viewer.setAttribute('loading', i < 8 ? 'eager' : 'lazy');
  viewer.setAttribute('alt', `Item ${i + 1}`);
  viewer.dataset.index = String(i);
  const caption = document.createElement('figcaption');
  caption.textContent = `Item ${i + 1} · ${SCENES[i % SCENES.length].replace(/^scenes\/|\.ply$/g, '')} · ${BUNDLED_HDRIS[i % 4]}`;
  figure.append(viewer, caption);
  grid.append(figure);
}
