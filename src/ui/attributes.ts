import { RelightError } from '../errors.ts';
import { DEBUG_VIEWS, type Background, type DebugView } from '../render/shade-pass.ts';
import { TONE_MAPS, type ToneMap } from '../render/tonemap.ts';
import { GBUFFER_LAYOUT_CHOICES, type GBufferLayoutChoice } from '../render/gbuffer-choice.ts';
import type { UpAxis } from '../format/up-axis.ts';
import type { ShadingMode } from '../ibl/environment.ts';

/** Parsers of the element's non-camera attributes (camera ones: src/viewer/camera-orbit.ts). Each throws 'bad-attribute'. */
function bad(name: string, value: string, expected: string): never {
  throw new RelightError('bad-attribute', `${name}="${value}": expected ${expected}`);
}

const NAMED: Record<string, [number, number, number]> = { white: [1, 1, 1], black: [0, 0, 0] };

/** `environment` | `transparent` | a CSS colour (#rgb, #rrggbb, rgb(r, g, b), white, black) → display sRGB in [0, 1]. */
export function parseBackground(value: string): Background {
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
  if (m && m.slice(1).every((c) => Number(c) <= 255)) return m.slice(1).map((c) => Number(c) / 255) as [number, number, number];
  return bad('background', value, 'environment, transparent or a colour (#rrggbb, #rgb, rgb(r, g, b), white, black)');
}

export function parseMode(value: string): ShadingMode {
  if (value === 'studio' || value === 'reference') return value;
  return bad('mode', value, 'studio or reference');
}

export function parseDebugView(value: string): DebugView {
  if ((DEBUG_VIEWS as readonly string[]).includes(value)) return value as DebugView;
  return bad('debug-view', value, DEBUG_VIEWS.join(', '));
}

export function parseUpAxis(value: string): UpAxis | 'auto' {
  if (value === 'auto' || value === 'y' || value === '-y' || value === 'z') return value;
  return bad('up-axis', value, 'auto, y, -y or z');
}

export function parseToneMap(value: string): ToneMap {
  if ((TONE_MAPS as readonly string[]).includes(value)) return value as ToneMap;
  return bad('tone-mapping', value, TONE_MAPS.join(' or '));
}

/** A finite number in [min, max]. */
export function parseNumber(name: string, value: string, min: number, max: number): number {
  const n = Number(value.trim().replace(/deg$/, ''));
  if (value.trim() === '' || !Number.isFinite(n) || n < min || n > max) bad(name, value, `a number from ${min} to ${max}`);
  return n;
}

export function parseGBufferLayout(value: string): GBufferLayoutChoice {
  if ((GBUFFER_LAYOUT_CHOICES as readonly string[]).includes(value)) return value as GBufferLayoutChoice;
  return bad('gbuffer', value, GBUFFER_LAYOUT_CHOICES.join(' or '));
}

export function parseLoading(value: string): 'eager' | 'lazy' | 'auto' {
  if (value === 'eager' || value === 'lazy' || value === 'auto') return value;
  return bad('loading', value, 'eager, lazy or auto');
}
