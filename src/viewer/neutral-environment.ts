import type { HdrImage } from '../ibl/rgbe/rgbe-image.ts';

/** Size of the built-in equirect: smooth enough that 64 × 32 holds every feature it has. */
const WIDTH = 64;
const HEIGHT = 32;

/**
 * A neutral grey studio as a linear equirect (row 0 = +Y): a soft overhead light fading to a darker floor, the same
 * in every channel, so nothing is tinted. The Viewer lights a scene with it when the environment the page named
 * cannot be loaded and no other one is on screen, so the product stays visible (issue 17, defect 2).
 */
export function neutralEnvironmentImage(): HdrImage {
  const data = new Float32Array(WIDTH * HEIGHT * 3);
  for (let row = 0; row < HEIGHT; row++) {
    // Elevation of the row's centre: +1 at the top (zenith), −1 at the bottom.
    const up = Math.cos(((row + 0.5) / HEIGHT) * Math.PI);
    const radiance = up >= 0 ? 0.6 + 0.9 * up * up : 0.6 - 0.35 * Math.sqrt(-up);
    for (let col = 0; col < WIDTH; col++) data.fill(radiance, (row * WIDTH + col) * 3, (row * WIDTH + col) * 3 + 3);
  }
  return { width: WIDTH, height: HEIGHT, data };
}
