// Type-level check of the element's attribute properties, run by `npm run typecheck`: every attribute of both tables
// has a property of its kind on RelightViewerElement (a row added to a table is checked here with no edit), and a
// mistyped assignment is an error.
import type { AttributeKinds, CamelCase } from '../../src/ui/element-properties.ts';
import type { RelightViewerElement } from '../../src/ui/relight-viewer.ts';

type ValueOf<K> = K extends 'number' ? number | null : K extends 'boolean' ? boolean : string | null;

/** Fails to compile if an attribute has no property, or one whose type is not its kind's. */
type EveryAttributeHasItsProperty = {
  [A in keyof AttributeKinds]: RelightViewerElement[CamelCase<A & string>] extends ValueOf<AttributeKinds[A]>
    ? true
    : never;
};
export const everyAttribute: EveryAttributeHasItsProperty = {} as { [A in keyof AttributeKinds]: true };

export function assignments(el: RelightViewerElement): void {
  el.exposure = 1.5;
  el.environmentRotation = 90;
  el.environmentImage = 'studio';
  el.cameraOrbit = '30deg 70deg 105%';
  el.cameraTarget = 'auto';
  el.fieldOfView = '30deg';
  el.minCameraOrbit = 'auto 10deg auto';
  el.toneMapping = 'aces';
  el.background = null;
  el.autoRotate = true;
  el.cameraControls = false;
  el.src = 'product.ply';
  el.poster = null;
  el.alt = 'A chair';
  el.loading = 'lazy';
  const exposure: number = el.exposure;
  const orbit: string = el.cameraOrbit;
  const src: string | null = el.src;
  void [exposure, orbit, src];
  // @ts-expect-error: exposure is a number
  el.exposure = '1.5';
  // @ts-expect-error: camera-controls is a boolean
  el.cameraControls = 'true';
  // @ts-expect-error: camera terms are text
  el.cameraOrbit = 30;
  // @ts-expect-error: no such property
  el.exposer = 1;
}
