// The page of tests/browser/element-scene-api.test.ts: the element defined, and the order of its events recorded per
// element, so the test can read which came first.
import type { RelightViewerElement } from '../../../src/ui/index.ts';

declare global {
  interface Window {
    sceneApi: {
      defined: Promise<void>;
      /** A viewer of the spheres scene (reference mode, no sky), appended after `spacers` 4000 px spacers. */
      make(attributes: Record<string, string>, spacers?: number): RelightViewerElement;
      /** Every event of interest an element fired, in order: "type" or "model-visibility:true". */
      events: Map<Element, string[]>;
    };
  }
}

const RECORDED = ['load', 'preload', 'model-visibility', 'error'] as const;

window.sceneApi = {
  defined: import('../../../src/ui/index.ts').then(() => undefined),
  events: new Map(),
  make(attributes, spacers = 0) {
    for (let i = 0; i < spacers; i++) {
      const spacer = document.createElement('div');
      spacer.className = 'spacer';
      document.body.append(spacer);
    }
    const el = document.createElement('relight-viewer');
    el.setAttribute('mode', 'reference');
    el.setAttribute('background', '#336699');
    for (const [name, value] of Object.entries(attributes)) el.setAttribute(name, value);
    const seen: string[] = [];
    window.sceneApi.events.set(el, seen);
    for (const type of RECORDED) {
      el.addEventListener(type, (e) => {
        const detail = (e as CustomEvent<{ visible?: boolean; code?: string }>).detail;
        seen.push(
          type === 'model-visibility' ? `${type}:${detail.visible}` : type === 'error' ? `error:${detail.code}` : type,
        );
      });
    }
    document.body.append(el);
    return el;
  },
};
