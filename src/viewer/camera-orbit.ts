import { RelightError } from '../errors.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { PinholeCamera } from '../render/camera.ts';

/**
 * The orbit camera of the element, in `<model-viewer>`'s terms: `camera-orbit` = "θ φ r" (azimuth about the scene's
 * up axis, 0 = the front, positive turns the camera to its right round the object; polar angle from the up axis;
 * distance), `camera-target` = "x y z", `field-of-view` = vertical angle. Angles take `deg` or `rad`, lengths `m`,
 * `cm` or `mm`; `r` also takes `%` of the framing distance (the one at which the scene's bounding sphere just fits
 * the view, so "105%" frames with a margin); `auto` keeps the default of that term.
 */
export interface Orbit {
  /** Radians. */
  readonly theta: number;
  /** Radians, in (0, π). */
  readonly phi: number;
  /** World units. */
  readonly radius: number;
}

export type Vec3 = readonly [number, number, number];

/** One term of an orbit as written: a number in base units (radians, metres), a percentage of the framing distance, or auto. */
export type OrbitTerm = { readonly value: number; readonly percent?: boolean } | 'auto';

export interface OrbitSpec {
  readonly theta: OrbitTerm;
  readonly phi: OrbitTerm;
  readonly radius: OrbitTerm;
}

export const DEFAULT_ORBIT = '0deg 75deg 105%';
export const DEFAULT_FIELD_OF_VIEW_DEG = 30;
/** Polar angles are kept this far from the poles (the view direction would be parallel to up). */
const POLE_MARGIN = 1e-3;

const ANGLE_UNITS: Record<string, number> = { deg: Math.PI / 180, rad: 1, '': Math.PI / 180 };
const LENGTH_UNITS: Record<string, number> = { m: 1, cm: 0.01, mm: 0.001, '': 1 };

function badAttribute(name: string, text: string, expected: string): never {
  throw new RelightError('bad-attribute', `${name}="${text}": expected ${expected}`);
}

function parseTerm(
  token: string,
  units: Record<string, number>,
  allowPercent: boolean,
  name: string,
  text: string,
  expected: string,
): OrbitTerm {
  if (token === 'auto') return 'auto';
  const m = /^([+-]?(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?)([a-z%]*)$/i.exec(token);
  if (!m) badAttribute(name, text, expected);
  const value = Number(m[1]);
  const unit = m[2].toLowerCase();
  if (!Number.isFinite(value)) badAttribute(name, text, expected);
  if (unit === '%') {
    if (!allowPercent) badAttribute(name, text, expected);
    return { value: value / 100, percent: true };
  }
  if (!(unit in units)) badAttribute(name, text, expected);
  return { value: value * units[unit] };
}

/** Parses "θ φ r" (each term may be auto); throws RelightError 'bad-attribute'. */
export function parseOrbit(text: string, name = 'camera-orbit'): OrbitSpec {
  const expected = 'three terms "θ φ r", angles in deg or rad, the distance in m, cm, mm or % (or auto)';
  const tokens = text.trim().split(/\s+/);
  if (tokens.length !== 3) badAttribute(name, text, expected);
  return {
    theta: parseTerm(tokens[0], ANGLE_UNITS, false, name, text, expected),
    phi: parseTerm(tokens[1], ANGLE_UNITS, false, name, text, expected),
    radius: parseTerm(tokens[2], LENGTH_UNITS, true, name, text, expected),
  };
}

/** Parses "x y z" in m, cm or mm, or "auto" (the scene's centre); throws 'bad-attribute'. */
export function parseTarget(text: string): Vec3 | 'auto' {
  const expected = '"x y z" in m, cm or mm, or auto';
  if (text.trim() === 'auto') return 'auto';
  const tokens = text.trim().split(/\s+/);
  if (tokens.length !== 3) badAttribute('camera-target', text, expected);
  const v = tokens.map((t) => parseTerm(t, LENGTH_UNITS, false, 'camera-target', text, expected));
  if (v.some((t) => t === 'auto')) badAttribute('camera-target', text, expected);
  return v.map((t) => (t as { value: number }).value) as unknown as Vec3;
}

/** Parses a vertical field of view ("45deg", "0.8rad", "auto" = 30°) into degrees in (1, 120); throws 'bad-attribute'. */
export function parseFieldOfView(text: string, name = 'field-of-view'): number {
  return parseFieldOfViewOrAuto(text, name) ?? DEFAULT_FIELD_OF_VIEW_DEG;
}

/** Like parseFieldOfView, but "auto" is null (min-/max-field-of-view, whose auto depends on the other settings). */
export function parseFieldOfViewOrAuto(text: string, name: string): number | null {
  const expected = 'an angle from 1deg to 120deg, or auto';
  const term = parseTerm(text.trim(), ANGLE_UNITS, false, name, text, expected);
  if (term === 'auto') return null;
  const deg = (term.value * 180) / Math.PI;
  if (!(deg >= 1 && deg <= 120)) badAttribute(name, text, expected);
  return deg;
}

/** model-viewer's min-field-of-view default; its max-field-of-view's auto is the field of view itself. */
export const DEFAULT_MIN_FIELD_OF_VIEW_DEG = 25;

/** The field of view held in [min, max] (min wins where they cross, as a zoom limit should). */
export function clampFieldOfView(fovDeg: number, minDeg: number | null, maxDeg: number | null): number {
  const lo = minDeg ?? DEFAULT_MIN_FIELD_OF_VIEW_DEG;
  const hi = Math.max(lo, maxDeg ?? fovDeg);
  return Math.min(hi, Math.max(lo, fovDeg));
}

/** model-viewer's auto-rotate speed, π/32 rad/s (5.625°/s). */
export const DEFAULT_ROTATION_PER_SECOND = Math.PI / 32;

/** Parses rotation-per-second ("30deg", "0.5rad", "-100%" of the default, auto) into radians per second. */
export function parseRotationPerSecond(text: string, name = 'rotation-per-second'): number {
  const expected = 'an angle per second in deg or rad, a percentage of the default (π/32 rad), or auto';
  const term = parseTerm(text.trim(), ANGLE_UNITS, true, name, text, expected);
  if (term === 'auto') return DEFAULT_ROTATION_PER_SECOND;
  return term.percent ? term.value * DEFAULT_ROTATION_PER_SECOND : term.value;
}

/** The scene's framing: the centre of its bounds and the radius of their bounding sphere. */
export interface Framing {
  readonly center: Vec3;
  readonly sphereRadius: number;
}

export function framingOf(bounds: { readonly min: Vec3; readonly max: Vec3 }): Framing {
  const center: Vec3 = [0, 1, 2].map((a) => (bounds.min[a] + bounds.max[a]) / 2) as unknown as Vec3;
  const sphereRadius = Math.max(1e-6, Math.hypot(...[0, 1, 2].map((a) => bounds.max[a] - bounds.min[a])) / 2);
  return { center, sphereRadius };
}

/**
 * The distance at which a sphere of `sphereRadius` just fits the view (100 %) in both axes: the vertical field of
 * view, and the horizontal one a view `aspect` (width / height) wide spans. Landscape and square views fit the
 * vertical one; portrait views step back until the sphere fits their narrower width.
 */
export function framingDistance(sphereRadius: number, fovDeg: number, aspect = 1): number {
  const half = (fovDeg * Math.PI) / 360;
  const horizontalHalf = Math.atan(Math.tan(half) * aspect);
  return sphereRadius / Math.sin(Math.min(half, horizontalHalf));
}

/** Resolves a spec against the defaults and the framing; `auto` terms take `fallback`'s values. */
export function resolveOrbit(spec: OrbitSpec, fallback: Orbit, framing: Framing, fovDeg: number, aspect = 1): Orbit {
  const pick = (t: OrbitTerm, d: number, scale = 1): number =>
    t === 'auto' ? d : t.percent ? t.value * scale : t.value;
  return {
    theta: pick(spec.theta, fallback.theta),
    phi: pick(spec.phi, fallback.phi),
    radius: pick(spec.radius, fallback.radius, framingDistance(framing.sphereRadius, fovDeg, aspect)),
  };
}

export interface OrbitLimits {
  readonly min: Orbit;
  readonly max: Orbit;
}

/**
 * model-viewer's default polar limits, 22.5° and 157.5° (π/8 off each pole): a product is never seen straight from
 * above or below, where the turn about the up axis spins the picture instead of the object.
 */
export const DEFAULT_MIN_POLAR = Math.PI / 8;
export const DEFAULT_MAX_POLAR = Math.PI - Math.PI / 8;

/**
 * Our defaults: any azimuth, polar 22.5–157.5° (model-viewer's), distance from 5 % up to 4× the framing distance
 * (model-viewer's auto distances stop at 2.2 bounding radii and at the default orbit's; a splat capture is looked
 * at closer, and from further out, than a mesh product).
 */
export function defaultLimits(framing: Framing, fovDeg: number, aspect = 1): OrbitLimits {
  const d = framingDistance(framing.sphereRadius, fovDeg, aspect);
  return {
    min: { theta: -Infinity, phi: DEFAULT_MIN_POLAR, radius: 0.05 * d },
    max: { theta: Infinity, phi: DEFAULT_MAX_POLAR, radius: 4 * d },
  };
}

/** The orbit held inside the limits (the polar angle also off the poles, the distance positive). */
export function clampOrbit(o: Orbit, limits: OrbitLimits): Orbit {
  const clamp = (x: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, x));
  return {
    theta: clamp(o.theta, limits.min.theta, limits.max.theta),
    phi: clamp(clamp(o.phi, limits.min.phi, limits.max.phi), POLE_MARGIN, Math.PI - POLE_MARGIN),
    radius: Math.max(1e-6, clamp(o.radius, limits.min.radius, limits.max.radius)),
  };
}

/** Right-handed (right, up, front) per up axis: front = right × up is where θ = 0 looks from. */
const BASES: Record<UpAxis, { right: Vec3; up: Vec3; front: Vec3 }> = {
  y: { right: [1, 0, 0], up: [0, 1, 0], front: [0, 0, 1] },
  '-y': { right: [1, 0, 0], up: [0, -1, 0], front: [0, 0, -1] },
  z: { right: [1, 0, 0], up: [0, 0, 1], front: [0, -1, 0] },
};

/** The pinhole camera of an orbit about `target` in a scene whose up axis is `up`. */
export function orbitCamera(
  o: Orbit,
  target: Vec3,
  up: UpAxis,
  fovDeg: number,
  width: number,
  height: number,
): PinholeCamera {
  const b = BASES[up];
  const s = Math.sin(o.phi),
    c = Math.cos(o.phi),
    st = Math.sin(o.theta),
    ct = Math.cos(o.theta);
  const eye = [0, 1, 2].map(
    (k) => target[k] + o.radius * (s * (st * b.right[k] + ct * b.front[k]) + c * b.up[k]),
  ) as unknown as Vec3;
  return { eye, target, up: b.up, fovyDeg: fovDeg, width, height };
}

/** Formats a target like model-viewer's getCameraTarget().toString(): "xm ym zm". */
export function formatTarget(t: Vec3): string {
  return t.map((v) => `${v.toPrecision(4)}m`).join(' ');
}

/** Formats an orbit like model-viewer's getCameraOrbit().toString(): "θdeg φdeg rm". */
export function formatOrbit(o: Orbit): string {
  const deg = (r: number) => `${((r * 180) / Math.PI).toFixed(2)}deg`;
  return `${deg(o.theta)} ${deg(o.phi)} ${o.radius.toPrecision(4)}m`;
}

/** The displayed axes (right, up, front: model-viewer's x, y, z) of a scene whose up axis is `up`, in its own axes. */
export function displayedAxes(up: UpAxis): { readonly right: Vec3; readonly up: Vec3; readonly front: Vec3 } {
  return BASES[up];
}
