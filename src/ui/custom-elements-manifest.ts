import { OPTION_ATTRIBUTES, type TextOption } from '../viewer/index.ts';
import {
  ELEMENT_ATTRIBUTES,
  ELEMENT_EVENTS,
  ELEMENT_MEMBERS,
  ELEMENT_SLOTS,
  OPTION_ATTRIBUTE_DESCRIPTIONS,
} from './element-attributes.ts';
import { ATTRIBUTE_PROPERTIES, propertyTypeText } from './element-properties.ts';

/** The element's module in the package, as consumers import it. */
const MODULE = 'dist/relight-viewer-element.js';

/**
 * custom-elements.json (https://github.com/webcomponents/custom-elements-manifest, schema 2.1) from the element's
 * vocabulary, so editors and framework tooling know `<relight-viewer>`'s attributes, events and members.
 */
export function customElementsManifest(): unknown {
  const descriptions: Readonly<Record<string, string>> = {
    ...Object.fromEntries(
      (Object.entries(OPTION_ATTRIBUTES) as [TextOption, string][]).map(([option, name]) => [
        name,
        OPTION_ATTRIBUTE_DESCRIPTIONS[option],
      ]),
    ),
    ...Object.fromEntries(Object.entries(ELEMENT_ATTRIBUTES).map(([name, row]) => [name, row.description])),
  };
  const attributes = ATTRIBUTE_PROPERTIES.map((p) => ({
    name: p.attribute,
    description: descriptions[p.attribute],
    type: { text: p.kind },
    fieldName: p.property,
  }));
  // Each attribute's property, reflected both ways (src/ui/element-properties.ts).
  const properties = ATTRIBUTE_PROPERTIES.map((p) => ({
    kind: 'field',
    name: p.property,
    description: descriptions[p.attribute],
    type: { text: propertyTypeText(p) },
    attribute: p.attribute,
    reflects: true,
  }));
  const declaration = {
    kind: 'class',
    name: 'RelightViewerElement',
    tagName: 'relight-viewer',
    customElement: true,
    description: 'A relit Gaussian-splat capture on a product page, in the manner of <model-viewer>.',
    superclass: { name: 'HTMLElement' },
    attributes,
    events: Object.entries(ELEMENT_EVENTS).map(([name, description]) => ({
      name,
      description,
      type: { text: 'CustomEvent' },
    })),
    members: [
      ...properties,
      ...Object.entries(ELEMENT_MEMBERS).map(([name, m]) => ({
        kind: m.kind,
        name,
        description: m.description,
        type: { text: m.type },
      })),
    ],
    slots: Object.entries(ELEMENT_SLOTS).map(([name, description]) => ({ name, description })),
  };
  const reference = { name: 'RelightViewerElement', module: MODULE };
  return {
    schemaVersion: '2.1.0',
    modules: [
      {
        kind: 'javascript-module',
        path: MODULE,
        declarations: [declaration],
        exports: [
          { kind: 'js', name: 'RelightViewerElement', declaration: reference },
          { kind: 'custom-element-definition', name: 'relight-viewer', declaration: reference },
        ],
      },
    ],
  };
}
