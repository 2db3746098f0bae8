import { OPTION_ATTRIBUTES, type TextOption } from '../viewer/index.ts';

/**
 * The element's vocabulary as data (no DOM): its own attributes beside the Viewer's options, and its events. The
 * element observes these names, and `scripts/write-custom-elements.ts` writes custom-elements.json from them.
 */
export const ELEMENT_ATTRIBUTES = {
  src: 'The splat file: PLY (3DGS, 2DGS, Ref-Gaussian), compressed PLY, SPZ, .splat, SOG or glTF, detected from its bytes.',
  'camera-controls':
    'Boolean: orbit with a pointer or touch, zoom with the wheel or a pinch, pan with two fingers, orbit with the arrow keys.',
  loading:
    'eager (load at once), lazy or auto (load when the element comes within 200 px of the viewport). Default auto.',
  poster: 'An image shown until the first frame is drawn, and again if the view fails.',
  alt: 'The accessible name of the 3D view.',
} as const;

/** What each option's attribute sets (the option's own TSDoc, src/viewer/options.ts, says more). */
export const OPTION_ATTRIBUTE_DESCRIPTIONS: Readonly<Record<TextOption, string>> = {
  environmentImage:
    'A bundled environment (apartment, city, forest, night, park, studio, sunset, warehouse) or the URL of an .hdr. Default studio.',
  environmentRotationDeg: 'Turn of the environment about the up axis, in degrees. Default 0.',
  exposure: 'Linear exposure factor (2 = one stop brighter). Default 1.',
  toneMapping: 'neutral (Khronos PBR Neutral) or aces. Default neutral.',
  background:
    'environment (the sky behind the object), transparent, or a colour (#rrggbb, #rgb, rgb(r, g, b), white, black). Default transparent.',
  mode: 'studio (prefiltered maps) or reference (per-pixel importance sampling). Default studio.',
  debugView: 'shaded, base, normal, roughness, reflectance, albedo, env, alpha or depth. Default shaded.',
  gbuffer:
    'The relit G-buffer: auto (compact where the scene and view allow), precise (24 B/pixel) or compact (16 B/pixel). Default auto.',
  upAxis: "auto (the format's axes, else a guess), y, -y or z. Default auto.",
  cameraOrbit:
    'model-viewer\'s camera-orbit: "θ φ r", angles in deg or rad, the distance in m, cm, mm or % of the framing distance. Default "0deg 75deg 105%".',
  cameraTarget: '"x y z" in m, cm or mm, or auto (the framing centre). Default auto.',
  fieldOfView: 'The vertical field of view (e.g. 30deg), or auto. Default auto.',
  minCameraOrbit: "Lower orbit limits, in camera-orbit's form (auto terms keep the defaults).",
  maxCameraOrbit: "Upper orbit limits, in camera-orbit's form (auto terms keep the defaults).",
  autoRotate: 'Boolean: turn the camera while nobody interacts (not under prefers-reduced-motion).',
  skyboxImage:
    'An environment (bundled name or URL) drawn behind the object in place of background; it also lights the scene unless environment-image is set. Default none.',
};

/** Every attribute the element observes: the options' and its own. */
export const OBSERVED_ATTRIBUTES: readonly string[] = [
  ...Object.values(OPTION_ATTRIBUTES),
  ...Object.keys(ELEMENT_ATTRIBUTES),
];

export const ELEMENT_EVENTS = {
  load: 'The scene is on the GPU: { splats, kind, format, upAxis, upAxisSource }.',
  progress: 'Bytes and splats read so far: { loadedBytes, totalBytes, splats }.',
  preview: 'The first frame drawn from the splats read so far while the file streams in: { splats }.',
  error: 'A failure, never thrown at the page: { code, message }.',
  'environment-change':
    "A new environment is on screen: { key, quality } ('preview': the studio profile's quick build first, 'final': the full maps).",
  'camera-change': 'The camera moved: { source: "user-interaction" | "none" }.',
} as const;

/** The element's properties and methods, for the manifest (their TSDoc in relight-viewer.ts says more). */
export const ELEMENT_MEMBERS = {
  ready: {
    kind: 'field',
    type: 'Promise<void>',
    description: 'Resolves once the current src is on the GPU, sorted and lit; rejects with the error that stopped it.',
  },
  materialOverride: {
    kind: 'field',
    type: '{ reflectance: number; roughness: number } | null',
    description: 'Uniform reflectance and roughness for every splat, or null for the trained material.',
  },
  frameTimeMs: { kind: 'field', type: 'number', description: 'CPU time of the last frame, ms.' },
  setEnvironment: {
    kind: 'method',
    type: '(source: string | Uint8Array | ArrayBuffer) => Promise<void>',
    description: 'Switches the environment; resolves once it is on screen, rejects with its typed error.',
  },
  getCameraOrbit: {
    kind: 'method',
    type: '() => { theta: number; phi: number; radius: number; toString(): string }',
    description: 'The current orbit and its camera-orbit spelling.',
  },
  renderFrame: {
    kind: 'method',
    type: '() => Promise<void>',
    description: 'Draws a frame now, once the scene and environment are in (screenshots).',
  },
  toBlob: {
    kind: 'method',
    type: '(type?: string, quality?: number) => Promise<Blob>',
    description: 'A PNG (or type) of a freshly drawn frame.',
  },
} as const;
