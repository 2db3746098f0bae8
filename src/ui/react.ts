// `import type {} from 'relight-viewer/react'` in a React 19 app types <relight-viewer> in JSX: its attributes as
// strings (boolean ones as booleans) and a ref to RelightViewerElement. Types only; nothing here runs.
import type { DetailedHTMLProps, HTMLAttributes } from 'react';
import type { OPTION_ATTRIBUTES } from '../viewer/index.ts';
import type { ELEMENT_ATTRIBUTES } from './element-attributes.ts';
import type { RelightViewerElement } from './relight-viewer.ts';

type BooleanAttribute = 'auto-rotate' | 'camera-controls';
type TextAttribute = Exclude<
  (typeof OPTION_ATTRIBUTES)[keyof typeof OPTION_ATTRIBUTES] | keyof typeof ELEMENT_ATTRIBUTES,
  BooleanAttribute
>;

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
