// Type-level check of src/ui/react.ts, run by `npm run typecheck`: a React 19 app may write <relight-viewer> with
// the element's attributes, and a misspelt or mistyped one is an error.
import type {} from '../../src/ui/react.ts';
import type { RelightViewerElement } from '../../src/ui/relight-viewer.ts';

export function Product(props: {
  readonly onLoad: () => void;
  readonly ref: { current: RelightViewerElement | null };
}) {
  return (
    <>
      <relight-viewer
        src="product.glb"
        environment-image="studio"
        exposure="1.5"
        camera-orbit="30deg 70deg 105%"
        camera-controls
        auto-rotate
        background="#ffffff"
        loading="lazy"
        alt="A chair"
        ref={props.ref}
      />
      {/* @ts-expect-error: no such attribute */}
      <relight-viewer srcc="product.glb" />
      {/* @ts-expect-error: attributes are text */}
      <relight-viewer exposure={1.5} />
    </>
  );
}
