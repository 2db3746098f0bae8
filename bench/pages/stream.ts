// The stream bench's page: one <relight-viewer> and a call that loads a URL and reports when its first frame and its
// whole scene appeared (bench/stream.bench.ts).
import '../../src/ui/index.ts';
import { RelightViewerElement } from '../../src/ui/relight-viewer.ts';

export interface StreamRun {
  /** ms from setting `src` to the first frame drawn: a preview's, or the whole scene's when there is none. */
  readonly firstFrameMs: number;
  /** ms to the whole scene's first frame (`ready`, then a drawn frame). */
  readonly fullFrameMs: number;
  /** Splats in the first frame drawn. */
  readonly firstFrameSplats: number;
  readonly splats: number;
}

export interface StreamBenchApi {
  run(url: string, preview: boolean): Promise<StreamRun>;
}

const viewer = document.getElementById('viewer') as RelightViewerElement;

async function run(url: string, preview: boolean): Promise<StreamRun> {
  RelightViewerElement.streamingPreview = preview;
  viewer.removeAttribute('src');
  const t0 = performance.now();
  let first: { t: number; splats: number } | null = null;
  const onPreview = (e: Event) => {
    first ??= { t: performance.now() - t0, splats: (e as CustomEvent<{ splats: number }>).detail.splats };
  };
  viewer.addEventListener('preview', onPreview);
  const loaded = new Promise<number>((resolve, reject) => {
    viewer.addEventListener('load', (e) => resolve((e as CustomEvent<{ splats: number }>).detail.splats), {
      once: true,
    });
    viewer.addEventListener('error', (e) => reject(new Error(JSON.stringify((e as CustomEvent).detail))), {
      once: true,
    });
  });
  viewer.setAttribute('src', url);
  const splats = await loaded;
  await viewer.ready;
  await viewer.renderFrame();
  const fullFrameMs = performance.now() - t0;
  viewer.removeEventListener('preview', onPreview);
  const f = first as { t: number; splats: number } | null;
  return { firstFrameMs: f ? f.t : fullFrameMs, fullFrameMs, firstFrameSplats: f ? f.splats : splats, splats };
}

(window as unknown as { streamBench: StreamBenchApi }).streamBench = { run };
