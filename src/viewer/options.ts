import { RelightError } from '../errors.ts';
import { DEBUG_VIEWS, type Background, type DebugView } from '../render/shade-pass.ts';
import { TONE_MAPS, type ToneMap } from '../render/tonemap.ts';
import { GBUFFER_LAYOUT_CHOICES, type GBufferLayoutChoice } from '../render/gbuffer-choice.ts';
import { checkMaterialOverride, type MaterialOverride } from '../render/shade-uniform.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { ShadingMode } from '../ibl/environment.ts';
import {
  DEFAULT_ORBIT,
  parseFieldOfView,
  parseFieldOfViewOrAuto,
  parseOrbit,
  parseRotationPerSecond,
  parseTarget,
} from './camera-orbit.ts';

/**
 * Every setting of a view, one name and one unit each, shared by the element (one attribute per option, in
 * model-viewer's spelling: `OPTION_ATTRIBUTES`), the CLI's `render` and the demo. Camera options keep their
 * model-viewer text form ("0deg 75deg 105%"), since percentages and `auto` resolve against the loaded scene.
 */
export interface ViewerOptions {
  /** A bundled environment's name (BUNDLED_HDRIS) or the URL of an environment: .hdr, .exr, gain-map JPEG, JPEG, PNG, WebP, AVIF (by its bytes). */
  readonly environmentImage: string;
  /** Turn of the environment about the scene's up axis, degrees. */
  readonly environmentRotationDeg: number;
  /** Linear exposure factor: 1 shows the environment's radiance as it is, 2 one stop brighter. */
  readonly exposure: number;
  /**
   * The display curve (src/render/tonemap.ts): neutral (Khronos PBR Neutral; model-viewer's `commerce` and `auto`
   * are accepted as its aliases), aces, agx, reinhard or linear (a clamp).
   */
  readonly toneMapping: ToneMap;
  /** 'environment' (the sky drawn behind), null (transparent) or a display-sRGB colour. */
  readonly background: Background;
  /** 'studio' (the element's default, prefiltered maps) or 'reference' (per-pixel importance sampling). */
  readonly mode: ShadingMode;
  readonly debugView: DebugView;
  /** The relit G-buffer's layout: auto (compact where the scene and view allow), precise or compact. */
  readonly gbuffer: GBufferLayoutChoice;
  /** The scene's up axis, or 'auto': what the format says, else the loader's guess. */
  readonly upAxis: UpAxis | 'auto';
  /** model-viewer's camera-orbit: "θ φ r" (deg/rad; m/cm/mm or % of the framing distance; auto). */
  readonly cameraOrbit: string;
  /** "x y z" in metres, or "auto" (the scene's framing centre). */
  readonly cameraTarget: string;
  /** Vertical field of view ("30deg"), or "auto". */
  readonly fieldOfView: string;
  /** Orbit limits, in camera-orbit's form; "auto" terms keep the defaults (clampOrbit). */
  readonly minCameraOrbit: string;
  readonly maxCameraOrbit: string;
  /** Turns the camera about the target while nobody interacts. */
  readonly autoRotate: boolean;
  /** Uniform reflectance and roughness for every splat ("use trained material" off), or null. */
  readonly materialOverride: MaterialOverride | null;
  /** model-viewer's with-credentials: the scene and environment fetches send cookies cross-origin ('include'). */
  readonly withCredentials: boolean;
  /** ms: how fast camera changes (attributes, keys, the wheel) settle (model-viewer's default 50; 0 jumps). */
  readonly interpolationDecay: number;
  /** The narrowest field of view a zoom reaches ("25deg", model-viewer's default), or "auto". */
  readonly minFieldOfView: string;
  /** The widest field of view ("auto": the field of view itself). */
  readonly maxFieldOfView: string;
  /** Visitors cannot zoom (wheel, pinch, keys); the wheel then scrolls the page. */
  readonly disableZoom: boolean;
  /** Visitors cannot pan (two-finger drag). */
  readonly disablePan: boolean;
  /** Factor on the orbit per pixel of drag and per key step (model-viewer's default 1). */
  readonly orbitSensitivity: number;
  /** ms after the load and after each interaction before auto-rotate turns (model-viewer's default 3000). */
  readonly autoRotateDelay: number;
  /** Auto-rotate speed: an angle per second, a percentage of π/32 rad, or "auto" (π/32 rad/s, model-viewer's). */
  readonly rotationPerSecond: string;
  /**
   * An environment drawn behind the object in place of `background` (a bundled name or a URL), or null. It is only
   * the background here: the lighting stays `environmentImage`. The element and the CLI light with it too when
   * environment-image is not given, as model-viewer does (`lightingImage`).
   */
  readonly skyboxImage: string | null;
  /** Factor on the zoom of each wheel notch, pinch and key step, as an exponent of its distance factor (model-viewer's default 1). */
  readonly zoomSensitivity: number;
  /** Factor on the pan per pixel of a two-finger drag (model-viewer's default 1). */
  readonly panSensitivity: number;
  /**
   * The most splats a scene may have: a larger one is refused ('scene-too-large'). null: the device's default
   * (src/viewer/splat-budget.ts defaultMaxSplats, from its buffer limits and navigator.deviceMemory).
   */
  readonly maxSplats: number | null;
  /** The highest SH degree kept (0 to 3); higher bands are dropped on load. null: 3, less where the device's buffers need it. */
  readonly maxShDegree: number | null;
}

export const DEFAULT_OPTIONS: ViewerOptions = {
  environmentImage: 'studio',
  environmentRotationDeg: 0,
  exposure: 1,
  toneMapping: 'neutral',
  background: null,
  mode: 'studio',
  debugView: 'shaded',
  gbuffer: 'auto',
  upAxis: 'auto',
  cameraOrbit: DEFAULT_ORBIT,
  cameraTarget: 'auto',
  fieldOfView: 'auto',
  minCameraOrbit: 'auto auto auto',
  maxCameraOrbit: 'auto auto auto',
  autoRotate: false,
  materialOverride: null,
  withCredentials: false,
  interpolationDecay: 50,
  minFieldOfView: '25deg',
  maxFieldOfView: 'auto',
  disableZoom: false,
  disablePan: false,
  orbitSensitivity: 1,
  autoRotateDelay: 3000,
  rotationPerSecond: 'auto',
  skyboxImage: null,
  zoomSensitivity: 1,
  panSensitivity: 1,
  maxSplats: null,
  maxShDegree: null,
};

/** The options an attribute (or a CLI flag) sets from text. */
export type TextOption = Exclude<keyof ViewerOptions, 'materialOverride'>;

/** The element's attribute for each option set from text. */
export const OPTION_ATTRIBUTES = {
  environmentImage: 'environment-image',
  environmentRotationDeg: 'environment-rotation',
  exposure: 'exposure',
  toneMapping: 'tone-mapping',
  background: 'background',
  mode: 'mode',
  debugView: 'debug-view',
  gbuffer: 'gbuffer',
  upAxis: 'up-axis',
  cameraOrbit: 'camera-orbit',
  cameraTarget: 'camera-target',
  fieldOfView: 'field-of-view',
  minCameraOrbit: 'min-camera-orbit',
  maxCameraOrbit: 'max-camera-orbit',
  autoRotate: 'auto-rotate',
  withCredentials: 'with-credentials',
  interpolationDecay: 'interpolation-decay',
  minFieldOfView: 'min-field-of-view',
  maxFieldOfView: 'max-field-of-view',
  disableZoom: 'disable-zoom',
  disablePan: 'disable-pan',
  orbitSensitivity: 'orbit-sensitivity',
  autoRotateDelay: 'auto-rotate-delay',
  rotationPerSecond: 'rotation-per-second',
  skyboxImage: 'skybox-image',
  zoomSensitivity: 'zoom-sensitivity',
  panSensitivity: 'pan-sensitivity',
  maxSplats: 'max-splats',
  maxShDegree: 'max-sh-degree',
} as const satisfies Readonly<Record<TextOption, string>>;

function bad(name: string, value: string, expected: string): never {
  throw new RelightError('bad-attribute', `${name}="${value}": expected ${expected}`);
}

const NAMED: Record<string, [number, number, number]> = { white: [1, 1, 1], black: [0, 0, 0] };

/** `environment` | `transparent` | a CSS colour (#rgb, #rrggbb, rgb(r, g, b), white, black) → display sRGB in [0, 1]. */
export function parseBackground(value: string, name = 'background'): Background {
  const v = value.trim().toLowerCase();
  if (v === 'environment') return 'environment';
  if (v === 'transparent') return null;
  if (v in NAMED) return NAMED[v];
  let m = /^#([0-9a-f]{3}|[0-9a-f]{6})$/.exec(v);
  if (m) {
    const hex = m[1].length === 3 ? [...m[1]].map((c) => c + c).join('') : m[1];
    return [0, 2, 4].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255) as [number, number, number];
  }
  m = /^rgb\(\s*(\d{1,3})\s*,\s*(\d{1,3})\s*,\s*(\d{1,3})\s*\)$/.exec(v);
  if (m && m.slice(1).every((c) => Number(c) <= 255))
    return m.slice(1).map((c) => Number(c) / 255) as [number, number, number];
  return bad(name, value, 'environment, transparent or a colour (#rrggbb, #rgb, rgb(r, g, b), white, black)');
}

function oneOf<T extends string>(name: string, value: string, allowed: readonly T[]): T {
  if ((allowed as readonly string[]).includes(value)) return value as T;
  return bad(name, value, allowed.length === 2 ? allowed.join(' or ') : allowed.join(', '));
}

/** A finite number in [min, max] (a trailing "deg" allowed, for angles). */
export function parseNumber(name: string, value: string, min: number, max: number): number {
  const n = Number(value.trim().replace(/deg$/, ''));
  if (value.trim() === '' || !Number.isFinite(n) || n < min || n > max)
    bad(name, value, `a number from ${min} to ${max}`);
  return n;
}

/** An integer in [min, max], or null for "auto" (the default's spelling). */
function parseIntegerOrAuto(name: string, value: string, min: number, max: number): number | null {
  if (value.trim() === 'auto') return null;
  const n = parseNumber(name, value, min, max);
  return Number.isInteger(n) ? n : bad(name, value, `auto or an integer from ${min} to ${max}`);
}

const UP_AXES = ['auto', 'y', '-y', 'z'] as const;

/**
 * One option from its text form (an attribute's value, a CLI flag's argument); throws 'bad-attribute' naming
 * `name` (the attribute or flag) for a value the option does not take. `null` (an absent attribute) is the default.
 */
export function parseOption<K extends TextOption>(
  key: K,
  text: string | null,
  name: string = OPTION_ATTRIBUTES[key],
): ViewerOptions[K] {
  if (text === null) return DEFAULT_OPTIONS[key];
  const parsed: { [P in TextOption]: () => ViewerOptions[P] } = {
    environmentImage: () => (text.trim() === '' ? bad(name, text, 'a bundled environment name or a URL') : text),
    environmentRotationDeg: () => parseNumber(name, text, -1e6, 1e6),
    exposure: () => parseNumber(name, text, 0, 1e6),
    toneMapping: () => oneOf(name, text, TONE_MAPS),
    background: () => parseBackground(text, name),
    mode: () => oneOf<ShadingMode>(name, text, ['studio', 'reference']),
    debugView: () => oneOf(name, text, DEBUG_VIEWS),
    gbuffer: () => oneOf(name, text, GBUFFER_LAYOUT_CHOICES),
    upAxis: () => oneOf(name, text, UP_AXES),
    cameraOrbit: () => (parseOrbit(text, name), text),
    cameraTarget: () => (parseTarget(text), text),
    fieldOfView: () => (parseFieldOfView(text), text),
    minCameraOrbit: () => (parseOrbit(text, name), text),
    maxCameraOrbit: () => (parseOrbit(text, name), text),
    // A boolean attribute: present (any value) is on.
    autoRotate: () => true,
    withCredentials: () => true,
    interpolationDecay: () => parseNumber(name, text, 0, 1e6),
    minFieldOfView: () => (parseFieldOfViewOrAuto(text, name), text),
    maxFieldOfView: () => (parseFieldOfViewOrAuto(text, name), text),
    disableZoom: () => true,
    disablePan: () => true,
    orbitSensitivity: () => parseNumber(name, text, 0, 100),
    autoRotateDelay: () => parseNumber(name, text, 0, 1e9),
    rotationPerSecond: () => (parseRotationPerSecond(text, name), text),
    skyboxImage: () => (text.trim() === '' ? null : text),
    zoomSensitivity: () => parseNumber(name, text, 0, 100),
    panSensitivity: () => parseNumber(name, text, 0, 100),
    maxSplats: () => parseIntegerOrAuto(name, text, 1, Number.MAX_SAFE_INTEGER),
    maxShDegree: () => parseIntegerOrAuto(name, text, 0, 3),
  };
  return parsed[key]() as ViewerOptions[K];
}

/** Checks a partial set of options given as values (setOptions, the CLI); throws 'bad-option' naming the first bad one. */
export function checkOptions(partial: Partial<ViewerOptions>): void {
  for (const [key, value] of Object.entries(partial) as [keyof ViewerOptions, unknown][]) {
    if (!Object.hasOwn(DEFAULT_OPTIONS, key)) throw new RelightError('bad-option', `unknown viewer option "${key}"`);
    if (key === 'materialOverride') {
      if (value !== null) checkMaterialOverride(value as MaterialOverride);
      continue;
    }
    if (key === 'autoRotate') {
      if (typeof value !== 'boolean') throw new RelightError('bad-option', `autoRotate must be a boolean`);
      continue;
    }
    if (key === 'skyboxImage') {
      if (value !== null && (typeof value !== 'string' || value.trim() === ''))
        throw new RelightError('bad-option', `skyboxImage must be a bundled environment name, a URL or null`);
      continue;
    }
    if (key === 'maxSplats' || key === 'maxShDegree') {
      const max = key === 'maxSplats' ? Number.MAX_SAFE_INTEGER : 3;
      const min = key === 'maxSplats' ? 1 : 0;
      if (value !== null && !(Number.isInteger(value) && (value as number) >= min && (value as number) <= max))
        throw new RelightError('bad-option', `${key} must be null or an integer from ${min} to ${max}`);
      continue;
    }
    if (key === 'background') {
      const ok =
        value === null ||
        value === 'environment' ||
        (Array.isArray(value) && value.length === 3 && value.every((c) => typeof c === 'number' && c >= 0 && c <= 1));
      if (!ok) throw new RelightError('bad-option', `background must be 'environment', null or [r, g, b] in [0, 1]`);
      continue;
    }
    const want = typeof DEFAULT_OPTIONS[key];
    if (typeof value !== want) throw new RelightError('bad-option', `${key} must be a ${want}, not ${String(value)}`);
    try {
      parseOption(key, String(value), key);
    } catch (e) {
      throw new RelightError('bad-option', e instanceof Error ? e.message : String(e));
    }
  }
}

/**
 * The environment that lights the scene, from the texts given for environment-image and skybox-image (null: not
 * given): model-viewer's rule, a skybox lights the scene too unless environment-image names another.
 */
export function lightingImage(environmentImage: string | null, skyboxImage: string | null): string | null {
  return environmentImage ?? (skyboxImage !== null && skyboxImage.trim() !== '' ? skyboxImage : null);
}
