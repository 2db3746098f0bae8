// The page of tests/browser/element-api.test.ts: the element and the tables it derives its properties from, on
// window for the test to walk. A property is set on #early before the element is defined.
import { ATTRIBUTE_PROPERTIES, type AttributeProperty } from '../../../src/ui/element-properties.ts';
import { DEFAULT_OPTIONS } from '../../../src/viewer/index.ts';

(document.getElementById('early') as unknown as { exposure: number }).exposure = 2.5;

declare global {
  interface Window {
    elementApi: {
      properties: readonly AttributeProperty[];
      defaults: Readonly<Record<string, unknown>>;
      defined: Promise<void>;
    };
  }
}

window.elementApi = {
  properties: ATTRIBUTE_PROPERTIES,
  defaults: DEFAULT_OPTIONS as unknown as Record<string, unknown>,
  defined: import('../../../src/ui/index.ts').then(() => undefined),
};
