import {
  DEFAULT_OPTIONS,
  OPTION_ATTRIBUTES,
  RelightError,
  type TextOption,
  type ViewerOptions,
} from '../viewer/index.ts';
import { ELEMENT_ATTRIBUTES } from './element-attributes.ts';

/**
 * One property per attribute, reflected both ways, derived from the two attribute tables (OPTION_ATTRIBUTES in
 * src/viewer/options.ts, ELEMENT_ATTRIBUTES in element-attributes.ts), so a new row gets its property and its type
 * with no other edit. Names are the attribute's in camelCase, as model-viewer's are (`environment-image` →
 * `environmentImage`); types are model-viewer's: text for strings and camera terms, numbers, booleans.
 *
 * The attribute is the one state: a setter writes it and the element's attributeChangedCallback parses it, so a
 * bad value set through a property is told and ignored exactly as the same attribute value would be.
 */
export type PropertyKind = 'string' | 'number' | 'boolean';

type OptionAttributes = typeof OPTION_ATTRIBUTES;
type ElementAttributes = typeof ELEMENT_ATTRIBUTES;

/** `min-camera-orbit` → `minCameraOrbit`. */
export type CamelCase<S extends string> = S extends `${infer Head}-${infer Tail}`
  ? `${Head}${Capitalize<CamelCase<Tail>>}`
  : S;

/** An option's property kind, from its value's type (background, a colour or null, is set as text). */
type OptionKind<V> = [V] extends [number] ? 'number' : [V] extends [boolean] ? 'boolean' : 'string';

/** Every attribute the element observes → its property's kind. */
export type AttributeKinds = {
  readonly [K in TextOption as OptionAttributes[K]]: OptionKind<ViewerOptions[K]>;
} & { readonly [A in keyof ElementAttributes]: ElementAttributes[A]['kind'] };

/**
 * A text property's value: an option whose default is text reads as that default without its attribute; the others
 * (src, poster, background) read as null.
 */
type OptionValue<V> = [V] extends [number]
  ? number
  : [V] extends [boolean]
    ? boolean
    : [V] extends [string]
      ? string
      : string | null;
type ElementValue<K extends PropertyKind> = K extends 'number'
  ? number | null
  : K extends 'boolean'
    ? boolean
    : string | null;

/** The element's attribute properties, as RelightViewerElement declares them. */
export type AttributeProperties = {
  -readonly [K in TextOption as CamelCase<OptionAttributes[K]>]: OptionValue<ViewerOptions[K]>;
} & { -readonly [A in keyof ElementAttributes as CamelCase<A>]: ElementValue<ElementAttributes[A]['kind']> };

export interface AttributeProperty {
  readonly attribute: string;
  readonly property: string;
  readonly kind: PropertyKind;
  /** The Viewer option the attribute sets, if it is one. */
  readonly option?: TextOption;
}

/** A property's TypeScript type as text (the manifest's), the same as AttributeProperties gives it. */
export function propertyTypeText(p: AttributeProperty): string {
  if (p.kind === 'boolean') return 'boolean';
  if (p.kind === 'number') return p.option ? 'number' : 'number | null';
  return p.option && typeof DEFAULT_OPTIONS[p.option] === 'string' ? 'string' : 'string | null';
}

function camelCase(attribute: string): string {
  return attribute.replace(/-([a-z0-9])/g, (_, c: string) => c.toUpperCase());
}

function optionKind(option: TextOption): PropertyKind {
  const value: unknown = DEFAULT_OPTIONS[option];
  return typeof value === 'number' ? 'number' : typeof value === 'boolean' ? 'boolean' : 'string';
}

/** Every attribute property, options first, in the tables' order. */
export const ATTRIBUTE_PROPERTIES: readonly AttributeProperty[] = [
  ...(Object.entries(OPTION_ATTRIBUTES) as [TextOption, string][]).map(([option, attribute]) => ({
    attribute,
    property: camelCase(attribute),
    kind: optionKind(option),
    option,
  })),
  ...(Object.entries(ELEMENT_ATTRIBUTES) as [string, { kind: PropertyKind }][]).map(([attribute, row]) => ({
    attribute,
    property: camelCase(attribute),
    kind: row.kind,
  })),
];

/**
 * The value a number option has in the view now (the last one that parsed, or the default), which the element
 * answers: a number attribute that did not parse reads as the value still in use, not as NaN.
 */
export const OPTION_IN_USE = Symbol('optionInUse');

export interface PropertyHost extends HTMLElement {
  [OPTION_IN_USE](option: TextOption): unknown;
}

function get(host: PropertyHost, p: AttributeProperty): unknown {
  if (p.kind === 'boolean') return host.hasAttribute(p.attribute);
  if (p.kind === 'number') {
    if (p.option) return host[OPTION_IN_USE](p.option);
    const n = Number(host.getAttribute(p.attribute) ?? Number.NaN);
    return Number.isFinite(n) ? n : null;
  }
  const text = host.getAttribute(p.attribute);
  if (text !== null) return text;
  const fallback: unknown = p.option ? DEFAULT_OPTIONS[p.option] : null;
  return typeof fallback === 'string' ? fallback : null;
}

function set(host: PropertyHost, p: AttributeProperty, value: unknown): void {
  if (p.kind === 'boolean') host.toggleAttribute(p.attribute, Boolean(value));
  else if (value === null || value === undefined) host.removeAttribute(p.attribute);
  else host.setAttribute(p.attribute, String(value));
}

/** Defines every attribute property on the element's prototype; a name HTMLElement already has is a bug here. */
export function defineAttributeProperties(prototype: PropertyHost): void {
  for (const p of ATTRIBUTE_PROPERTIES) {
    if (p.property in prototype) {
      throw new RelightError('internal', `the property for attribute ${p.attribute} would hide ${p.property}`);
    }
    Object.defineProperty(prototype, p.property, {
      configurable: true,
      enumerable: true,
      get(this: PropertyHost) {
        return get(this, p);
      },
      set(this: PropertyHost, value: unknown) {
        set(this, p, value);
      },
    });
  }
}

/**
 * A property a page set before the element was defined is an own field that hides the accessor: move it onto the
 * attribute (https://web.dev/articles/custom-elements-best-practices#make-properties-lazy).
 */
export function upgradeAttributeProperties(host: PropertyHost): void {
  for (const p of ATTRIBUTE_PROPERTIES) {
    if (!Object.hasOwn(host, p.property)) continue;
    const value: unknown = (host as unknown as Record<string, unknown>)[p.property];
    delete (host as unknown as Record<string, unknown>)[p.property];
    set(host, p, value);
  }
}
