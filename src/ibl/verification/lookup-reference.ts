import type { HdrImage } from '../rgbe/rgbe-image.ts';
import type { Vec3 } from '../cube-faces.ts';
import { equirectPixelDirection } from '../equirect.ts';
import { prefilteredRadiance, prefilterUsesPixelSum, sampleEquirectBilinear } from './prefilter-reference.ts';

/** Core-quadrature nodes (θ × φ) of the coarser reference estimate; the finer one takes twice as many in each. */
export const LOOKUP_REFERENCE_NODES: readonly [number, number] = [128, 256];

/** How a lookup reference value was made, and how far its two estimates (N and 4N points) lie apart. */
export interface LookupReference {
  /** Finer estimate per direction, rgb, float64: what the lookup is scored against. */
  readonly radiance: readonly Vec3[];
  /**
   * 'mirror': the bilinear source value (exact); 'hybrid': the lobe's core by quadrature over the bilinear map (N
   * and 4N nodes) plus an exact pixel sum outside it; 'sum': the sum over every pixel, on the map (N pixels) and on
   * the map's bilinear interpolant sampled at 2× in each axis (4N).
   */
  readonly method: 'mirror' | 'hybrid' | 'sum';
  /** Relative RMSE between the N and 4N estimates over the directions (0 for the mirror). */
  readonly convergence: number;
}

/** The bilinear interpolant of `image` sampled at 2× its resolution (pixel centres), for the 4N pixel sum. */
export function upsampleEquirect2x(image: HdrImage): HdrImage {
  const width = 2 * image.width,
    height = 2 * image.height;
  const data = new Float32Array(width * height * 3);
  for (let r = 0; r < height; r++)
    for (let c = 0; c < width; c++)
      data.set(sampleEquirectBilinear(image, equirectPixelDirection(r, c, width, height)), 3 * (r * width + c));
  return { width, height, data };
}

function relDiff(a: readonly Vec3[], b: readonly Vec3[]): number {
  let num = 0,
    den = 0;
  a.forEach((x, i) => {
    for (let c = 0; c < 3; c++) {
      num += (x[c] - b[i][c]) ** 2;
      den += b[i][c] ** 2;
    }
  });
  return den > 0 ? Math.sqrt(num / den) : Math.sqrt(num);
}

/**
 * Float64 continuous-GGX reference of the studio lookup at one roughness over `directions` (n = v = R, α = r²,
 * over the bilinearly interpolated equirect: prefilter-reference.ts), taken twice at N and 4N points so the report
 * shows how far it has converged. `upsampled` is upsampleEquirect2x(image), made once by the caller.
 */
export function lookupReference(
  image: HdrImage,
  upsampled: HdrImage,
  directions: readonly Vec3[],
  roughness: number,
): LookupReference {
  if (roughness <= 0) {
    return {
      radiance: directions.map((d) => sampleEquirectBilinear(image, d)),
      method: 'mirror',
      convergence: 0,
    };
  }
  const [nt, np] = LOOKUP_REFERENCE_NODES;
  if (prefilterUsesPixelSum(roughness, image.height)) {
    const coarse = directions.map((d) => prefilteredRadiance(image, d, roughness, { method: 'sum' }));
    const fine = directions.map((d) => prefilteredRadiance(upsampled, d, roughness, { method: 'sum' }));
    return { radiance: fine, method: 'sum', convergence: relDiff(coarse, fine) };
  }
  const coarse = directions.map((d) => prefilteredRadiance(image, d, roughness, { thetaSteps: nt, phiSteps: np }));
  const fine = directions.map((d) =>
    prefilteredRadiance(image, d, roughness, { thetaSteps: 2 * nt, phiSteps: 2 * np }),
  );
  return { radiance: fine, method: 'hybrid', convergence: relDiff(coarse, fine) };
}

/** `count` directions spread evenly over the sphere (a spherical Fibonacci set, turned off the cube's axes). */
export function sphereDirections(count: number): Vec3[] {
  const golden = Math.PI * (3 - Math.sqrt(5));
  return Array.from({ length: count }, (_, i): Vec3 => {
    const y = 1 - (2 * (i + 0.5)) / count;
    const s = Math.sqrt(1 - y * y);
    const phi = golden * i + 0.3;
    return [s * Math.cos(phi), y, s * Math.sin(phi)];
  });
}
