// `import type {} from 'relight-viewer/react'` in a React 19 app types <relight-viewer> in JSX: its attributes as
// strings (boolean ones as booleans) and a ref to RelightViewerElement, whose properties (el.exposure = 1.5) are
// typed on the element itself. Types only; nothing here runs.
import type { DetailedHTMLProps, HTMLAttributes } from 'react';
import type { AttributeKinds } from './element-properties.ts';
import type { RelightViewerElement } from './relight-viewer.ts';

/** The boolean attributes, from the attribute tables (src/ui/element-properties.ts). */
type BooleanAttribute = {
  [A in keyof AttributeKinds]: AttributeKinds[A] extends 'boolean' ? A : never;
}[keyof AttributeKinds];
type TextAttribute = Exclude<keyof AttributeKinds, BooleanAttribute>;

/** The props of `<relight-viewer>` in JSX. */
export type RelightViewerProps = DetailedHTMLProps<HTMLAttributes<RelightViewerElement>, RelightViewerElement> & {
  readonly [A in TextAttribute]?: string;
} & { readonly [A in BooleanAttribute]?: boolean };

declare module 'react' {
  // eslint-disable-next-line @typescript-eslint/no-namespace
  namespace JSX {
    interface IntrinsicElements {
      'relight-viewer': RelightViewerProps;
    }
  }
}
