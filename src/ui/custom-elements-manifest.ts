import { OPTION_ATTRIBUTES, type TextOption } from '../viewer/index.ts';
import {
  ELEMENT_ATTRIBUTES,
  ELEMENT_EVENTS,
  ELEMENT_MEMBERS,
  ELEMENT_SLOTS,
  OPTION_ATTRIBUTE_DESCRIPTIONS,
} from './element-attributes.ts';

/** The element's module in the package, as consumers import it. */
const MODULE = 'dist/relight-viewer-element.js';

/**
 * custom-elements.json (https://github.com/webcomponents/custom-elements-manifest, schema 2.1) from the element's
 * vocabulary, so editors and framework tooling know `<relight-viewer>`'s attributes, events and members.
 */
export function customElementsManifest(): unknown {
  const attributes = [
    ...(Object.entries(OPTION_ATTRIBUTES) as [TextOption, string][]).map(([option, name]) => ({
      name,
      description: OPTION_ATTRIBUTE_DESCRIPTIONS[option],
      type: { text: option === 'autoRotate' ? 'boolean' : 'string' },
    })),
    ...Object.entries(ELEMENT_ATTRIBUTES).map(([name, description]) => ({
      name,
      description,
      type: { text: name === 'camera-controls' ? 'boolean' : 'string' },
    })),
  ];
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
    members: Object.entries(ELEMENT_MEMBERS).map(([name, m]) => ({
      kind: m.kind,
      name,
      description: m.description,
      type: { text: m.type },
    })),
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
