// Type-level check of src/ui/react.ts, run by `npm run typecheck`: a React 19 app may write <relight-viewer> with
// the element's attributes, and a misspelt or mistyped one is an error.
import type {} from '../../src/ui/react.ts';
import type { RelightViewerElement } from '../../src/ui/relight-viewer.ts';

/** The ref's element has the attribute properties, typed. */
export function setExposure(ref: { current: RelightViewerElement | null }): void {
  if (ref.current) ref.current.exposure = 1.5;
}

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
      {/* @ts-expect-error: camera-controls is a boolean attribute */}
      <relight-viewer camera-controls="yes" />
    </>
  );
}
