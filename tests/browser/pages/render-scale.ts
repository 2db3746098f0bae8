// Page script for tests/browser/element-render-scale.test.ts: the element, and a throttle that makes every frame
// slow by busy-waiting in a requestAnimationFrame callback of its own (it runs in the same frame as the element's,
// so the interval between the element's frames grows by as much).
import '../../../src/ui/index.ts';

let burnMs = 0;

function burn(): void {
  if (burnMs <= 0) return;
  const end = performance.now() + burnMs;
  while (performance.now() < end) {
    // busy-wait: the frame is slow
  }
  requestAnimationFrame(burn);
}

declare global {
  interface Window {
    throttleFrames(ms: number): void;
  }
}

window.throttleFrames = (ms: number) => {
  const wasOn = burnMs > 0;
  burnMs = ms;
  if (!wasOn && ms > 0) requestAnimationFrame(burn);
};
