import { OPTION_ATTRIBUTES, type TextOption } from '../viewer/index.ts';

/**
 * One of the element's own attributes: the kind of its property (src/ui/element-properties.ts derives the
 * property, its accessors and its type from it) and what it does.
 */
export interface ElementAttribute {
  readonly kind: 'string' | 'number' | 'boolean';
  readonly description: string;
}

/**
 * The element's vocabulary as data (no DOM): its own attributes beside the Viewer's options, and its events. The
 * element observes these names, and `scripts/write-custom-elements.ts` writes custom-elements.json from them.
 */
export const ELEMENT_ATTRIBUTES = {
  src: {
    kind: 'string',
    description:
      'The splat file: PLY (3DGS, 2DGS, Ref-Gaussian), compressed PLY, SPZ, .splat, SOG or glTF, detected from its bytes.',
  },
  'camera-controls': {
    kind: 'boolean',
    description:
      'Boolean: orbit with a pointer or touch, zoom with the wheel or a pinch, pan with two fingers, orbit with the arrow keys.',
  },
  loading: {
    kind: 'string',
    description:
      'eager (load at once), lazy or auto (load when the element comes within 200 px of the viewport). Default auto.',
  },
  poster: {
    kind: 'string',
    description: 'An image shown until the first frame is drawn, and again if the view fails.',
  },
  alt: { kind: 'string', description: 'The accessible name of the 3D view.' },
  reveal: {
    kind: 'string',
    description:
      'auto (the poster goes once the first frame is drawn) or manual (it stays until dismissPoster()). Default auto.',
  },
  'touch-action': {
    kind: 'string',
    description:
      "pan-y (default: a vertical one-finger drag scrolls the page), pan-x (a horizontal one scrolls it) or none (every drag orbits): the host's CSS touch-action.",
  },
  'interaction-prompt': {
    kind: 'string',
    description:
      'auto (default: with camera-controls, a hand labelled "Drag to turn" after the threshold, until the first interaction or resetInteractionPrompt()) or none. Replace it with slot="interaction-prompt".',
  },
  'interaction-prompt-threshold': {
    kind: 'number',
    description: 'ms after the scene loads, with no interaction, before the prompt shows. Default 3000.',
  },
  'disable-tap': {
    kind: 'boolean',
    description:
      'Boolean: with camera-controls, a tap or click no longer recentres the camera (by default one on the object makes the point under it the target, one off it returns to camera-target; disable-pan turns this off too).',
  },
  'interaction-prompt-style': {
    kind: 'string',
    description:
      "wiggle (default: every 5 s the hand sways left, right and back and the object turns with it, ±11.25°, as model-viewer's) or basic (the hand shows still). Neither moves under prefers-reduced-motion.",
  },
} as const satisfies Readonly<Record<string, ElementAttribute>>;

/** What each option's attribute sets (the option's own TSDoc, src/viewer/options.ts, says more). */
export const OPTION_ATTRIBUTE_DESCRIPTIONS: Readonly<Record<TextOption, string>> = {
  environmentImage:
    'A bundled environment (apartment, city, forest, night, park, studio, sunset, warehouse) or the URL of an .hdr, .exr, gain-map (UltraHDR) JPEG, or JPEG/PNG/WebP/AVIF photo (format read from the bytes). Default studio.',
  environmentRotationDeg: 'Turn of the environment about the up axis, in degrees. Default 0.',
  exposure: 'Linear exposure factor (2 = one stop brighter). Default 1.',
  toneMapping:
    'neutral (Khronos PBR Neutral; commerce and auto are its aliases, as on model-viewer), aces, agx, reinhard or linear (a clamp). Default neutral.',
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
  withCredentials:
    "Boolean: fetch the scene and the environment with the page's cookies and credentials also from another origin (credentials: 'include'; the server must allow it with CORS).",
  interpolationDecay:
    'ms: how quickly camera changes (attributes, keys, the wheel) settle, critically damped; 0 jumps. Drags follow the finger. Default 50.',
  minFieldOfView: 'The narrowest field of view a zoom reaches past the nearest distance. Default 25deg.',
  maxFieldOfView: 'The widest field of view; auto is the field of view itself. Default auto.',
  disableZoom: 'Boolean: no zoom by wheel, pinch or keys; the wheel scrolls the page.',
  disablePan: 'Boolean: no pan by a two-finger drag.',
  orbitSensitivity: 'Factor on the turn per pixel of drag and per arrow key. Default 1.',
  autoRotateDelay: 'ms after the load and after each interaction before auto-rotate turns. Default 3000.',
  rotationPerSecond:
    'Auto-rotate speed: an angle per second (deg or rad), a percentage of the default, or auto (π/32 rad ≈ 5.6°/s). Default auto.',
  skyboxImage:
    'An environment (bundled name or URL) drawn behind the object in place of background; it also lights the scene unless environment-image is set. Default none.',
  zoomSensitivity:
    'Factor on the zoom of each wheel notch, pinch and +/− key (2 zooms twice as far in log terms; 0 stops zooming). Default 1.',
  panSensitivity: 'Factor on the pan per pixel of a two-finger drag (0 stops panning). Default 1.',
  maxSplats:
    "auto (default: from the device's buffer limits and navigator.deviceMemory) or the most splats a scene may have; a larger one is refused with the error code scene-too-large.",
  maxShDegree:
    "auto (default: 3, fewer where the device's buffers need it) or the highest spherical-harmonics degree kept, 0 to 3; higher bands are dropped on load.",
};

/** Every attribute the element observes: the options' and its own. */
export const OBSERVED_ATTRIBUTES: readonly string[] = [
  ...Object.values(OPTION_ATTRIBUTES),
  ...Object.keys(ELEMENT_ATTRIBUTES),
];

export const ELEMENT_EVENTS = {
  load: "The scene is on the GPU: { url, splats, kind, format, upAxis, upAxisSource, shDegree, fileShDegree, budget } (url as model-viewer's; budget: { maxSplats, maxShDegree, maxStreamBytes, maxSplatsSource }, the SH bands dropped for it are fileShDegree − shDegree).",
  progress:
    "Loading: { totalProgress } (model-viewer's: 0 to 1, never falling within a load, 1 when it ends), with the bytes and splats read so far { loadedBytes, totalBytes, splats }.",
  preview: 'The first frame drawn from the splats read so far while the file streams in: { splats }.',
  error:
    "A failure, never thrown at the page: { type, code, message }; type is model-viewer's (loadfailure, webglcontextlost) or ours (webgpuunavailable, invalidsetting, renderfailure), code the RelightErrorCode.",
  'environment-change':
    "A new environment is on screen: { key, quality } ('preview': the studio profile's quick build first, 'final': the full maps).",
  'camera-change': 'The camera moved: { source: "user-interaction" | "none" }.',
  'hotspot-visibility':
    'Dispatched on a slotted hotspot element (not the viewer) when it is hidden or shown again: { visible }.',
  'render-scale':
    'The dynamic render scale changed: { reason: "slow-frames" | "headroom" | "minimum-changed" | "settled" | "animating", scale, pixelRatio, reportedDpr, renderedDpr, minimumDpr, pixelWidth, pixelHeight }.',
  'model-visibility':
    "modelIsVisible changed: { visible } (model-viewer's): the element is in the viewport and its scene is drawn.",
  preload:
    'The whole scene is read and sorted but not yet shown (off-screen, or its lighting still building): { url }, once per load.',
  'interact-stopped':
    'An interact() ended: { source: "automatic" } when its fingers ran their course, "user-interaction" when a visitor took over (or the element was removed).',
  'render-suspect':
    'A warning, once per scene: a lit frame came out entirely black or transparent where the relit scene covers the view (a GPU or browser fault): { reason: "black" | "transparent", covered, sampled }.',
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
    type: '(options?: { mimeType?: string; qualityArgument?: number; idealAspect?: boolean }) => Promise<Blob>',
    description:
      "model-viewer's toBlob: an image of a freshly drawn frame, cropped to the scene's own aspect with idealAspect (the older toBlob(type, quality) still works).",
  },
  toDataURL: {
    kind: 'method',
    type: '(type?: string, quality?: number) => string',
    description: 'A data: URL of the frame on the canvas (PNG unless type), as HTMLCanvasElement.toDataURL.',
  },
  positionAndNormalFromPoint: {
    kind: 'method',
    type: '(x: number, y: number) => Promise<{ position: Vector3D; normal: Vector3D; uv: null } | null>',
    description:
      "The surface under a point (CSS pixels from the element's top left), picked from the G-buffer's depth and normal; null on the background.",
  },
  dismissPoster: {
    kind: 'method',
    type: '() => void',
    description: 'With reveal="manual", takes the poster down once a frame is drawn.',
  },
  modelIsVisible: {
    kind: 'field',
    type: 'boolean',
    description: "model-viewer's: the element is in the viewport and its scene is drawn (read-only).",
  },
  getDimensions: {
    kind: 'method',
    type: '() => { x: number; y: number; z: number; toString(): string }',
    description:
      "The scene's bounding box size in scene units, along the displayed axes (x right, y up, z front), strays left out.",
  },
  getBoundingBoxCenter: {
    kind: 'method',
    type: '() => { x: number; y: number; z: number; toString(): string }',
    description: "The centre of the scene's bounding box, in the displayed axes.",
  },
  getIdealAspect: {
    kind: 'method',
    type: '() => number | null',
    description: "The scene's width over its height, the aspect toBlob({ idealAspect: true }) crops to.",
  },
  getCameraTarget: {
    kind: 'method',
    type: '() => { x: number; y: number; z: number; toString(): string }',
    description: 'The current camera target (world units) and its camera-target spelling.',
  },
  getFieldOfView: {
    kind: 'method',
    type: '() => number',
    description: 'The current vertical field of view, degrees.',
  },
  jumpCameraToGoal: {
    kind: 'method',
    type: '() => void',
    description: 'Ends a camera transition at once: the camera takes its goal.',
  },
  updateFraming: {
    kind: 'method',
    type: '() => void',
    description: "Re-frames the camera from the scene's bounds and the element's size.",
  },
  showPoster: {
    kind: 'method',
    type: '() => void',
    description: 'Puts the poster (slotted or built in) back up over the view, until dismissPoster().',
  },
  queryHotspot: {
    kind: 'method',
    type: '(name: string) => { position: Vector3D; normal: Vector3D; canvasPosition: Vector3D; facingCamera: boolean } | null',
    description:
      "model-viewer's HotspotData for the slot name: canvasPosition in CSS pixels from the element's top left (z: view depth, m); null for an unknown name or before a scene is framed.",
  },
  updateHotspot: {
    kind: 'method',
    type: '(config: { name: string; position?: string; normal?: string }) => void',
    description:
      'Moves a hotspot: rewrites its children\'s data-position / data-normal ("x y z" in m, cm or mm); throws bad-attribute for a vector that does not parse.',
  },
  getMinimumFieldOfView: {
    kind: 'method',
    type: '() => number',
    description:
      'The narrowest field of view a zoom reaches, degrees (min-field-of-view, or the field of view if narrower).',
  },
  getMaximumFieldOfView: {
    kind: 'method',
    type: '() => number',
    description: 'The widest field of view, degrees: the un-zoomed one (field-of-view inside max-field-of-view).',
  },
  zoom: {
    kind: 'method',
    type: '(keyPresses: number) => void',
    description:
      'Zooms as that many + key presses would (negative: - presses), with camera-controls and without disable-zoom.',
  },
  interact: {
    kind: 'method',
    type: '(duration: number, finger0: Finger, finger1?: Finger) => void',
    description:
      "model-viewer's scripted interaction: fingers ({ x: Path, y: Path }, fractions of the view's width and height) move along keyframe paths for duration ms and drive the controls as a visitor's would; ends with interact-stopped.",
  },
  resetInteractionPrompt: {
    kind: 'method',
    type: '() => void',
    description: 'The interaction prompt shows again after its threshold, as if nobody had interacted.',
  },
  reload: {
    kind: 'method',
    type: '() => Promise<void>',
    description:
      'Loads src again, a page\'s "try again" after the view stopped (a second GPU device loss in a row, a failed fetch); resolves once ready.',
  },
} as const;

/** The element's slots (model-viewer's names), for the manifest. */
export const ELEMENT_SLOTS = {
  '': 'Default slot: content over the canvas (pointer events reach the page).',
  poster: 'Replaces the built-in poster img; shown until the first frame is drawn and revealed (reveal).',
  'progress-bar': 'Replaces the built-in progress bar (listen to progress for the numbers).',
  'hotspot-*':
    'A child with slot="hotspot-<name>", data-position and data-normal ("x y z" in m, cm or mm) is placed over the object each frame; dimmed, with data-<data-visibility-attribute> removed, where it faces away or the rendered splats hide it.',
} as const;
