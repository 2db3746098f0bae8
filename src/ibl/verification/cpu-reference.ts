/**
 * Float64 CPU versions of the reference profile's GPU precompute, for tests and error measurements: the split-sum
 * DFG (shaders/ibl/brdf-lut.wgsl) and Ref-Gaussian's EnvLight chain (shaders/ibl/*-cube*.wgsl). They follow the
 * reference's formulas directly (brute force, no culling), so they also check the GPU's shortcuts.
 */
import type { HdrImage } from '../rgbe/rgbe-image.ts';
import { cubeTexelDirection, nvdiffrecTexelArea, type CubeFace } from '../cube-faces.ts';
import { equirectUv } from '../equirect.ts';
import { radicalInverse } from '../hammersley.ts';

// --- BRDF LUT ---------------------------------------------------------------------------------------------------

/** Height-correlated Smith visibility V = G₂/(4 n·v n·l), α² = roughness⁴. */
export function smithGgxCorrelatedVisibility(nov: number, nol: number, alphaSq: number): number {
  const gv = nol * Math.sqrt(nov * nov * (1 - alphaSq) + alphaSq);
  const gl = nov * Math.sqrt(nol * nol * (1 - alphaSq) + alphaSq);
  return 0.5 / (gv + gl);
}

/**
 * Split-sum DFG (A, B) at (n·v, roughness) with `samples` Hammersley points, the estimator of
 * shaders/ibl/brdf-lut.wgsl in float64. With many samples it approaches the integral
 * A = ∫ (1 − Fc) D V (n·l) dl, B = ∫ Fc D V (n·l) dl, Fc = (1 − v·h)^5 (slowly at grazing n·v, where the
 * integrand peaks at n·h → 0).
 */
export function splitSumDfg(nov: number, roughness: number, samples: number): [a: number, b: number] {
  const alphaSq = roughness ** 4;
  const vx = Math.sqrt(Math.max(1 - nov * nov, 0));
  let a = 0,
    b = 0;
  for (let i = 0; i < samples; i++) {
    const phi = (2 * Math.PI * i) / samples;
    const u = radicalInverse(i);
    const denom = 1 - u + alphaSq * u; // GGX CDF: cos²θ = (1 − u)/(1 + (α² − 1)u)
    const hz = Math.sqrt((1 - u) / denom);
    const hx = Math.sqrt((alphaSq * u) / denom) * Math.cos(phi);
    const voh = vx * hx + nov * hz;
    const nol = 2 * voh * hz - nov;
    if (nol <= 0 || voh <= 0) continue;
    const g = (smithGgxCorrelatedVisibility(nov, nol, alphaSq) * 4 * nol * voh) / hz;
    const fc = (1 - voh) ** 5;
    a += (1 - fc) * g;
    b += fc * g;
  }
  return [a / samples, b / samples];
}

// --- Environment (EnvLight) ---------------------------------------------------------------------------------------

/** Exact sRGB OETF, Ref-Gaussian's `linear_to_srgb`. */
export function srgbOetf(x: number): number {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * Math.max(x, 0.0031308) ** (1 / 2.4) - 0.055;
}

export function logit(p: number): number {
  return Math.log(p / (1 - p));
}

export function sigmoid(x: number): number {
  return 1 / (1 + Math.exp(-x));
}

/** EnvLight.load's per-texel encoding: logit(clamp(srgb(x), 0.001, 0.999)); NaN counts as 0. */
export function referenceEnvLogit(linear: number): number {
  const s = linear > 0 ? srgbOetf(linear) : 0;
  return logit(Math.min(0.999, Math.max(0.001, s)));
}

/** A cube of `channels` floats per texel, faces in order, rows top to bottom: index ((face·n + y)·n + x)·channels. */
export interface CpuCube {
  readonly size: number;
  readonly data: Float64Array;
}

/**
 * latlong_to_cubemap on the logit image: per cube texel, nvdiffrast `filter_mode='linear'` with its default
 * `boundary_mode='wrap'` in u and v (row −1 is the bottom row), applied to the per-texel logits.
 */
export function equirectToLogitCube(image: HdrImage, size: number): CpuCube {
  const { width: w, height: h, data: src } = image;
  const data = new Float64Array(6 * size * size * 3);
  const tap = (row: number, col: number, c: number): number => {
    const r = ((row % h) + h) % h,
      k = ((col % w) + w) % w;
    return referenceEnvLogit(src[(r * w + k) * 3 + c]);
  };
  for (let face = 0; face < 6; face++) {
    for (let y = 0; y < size; y++) {
      for (let x = 0; x < size; x++) {
        const [u, v] = equirectUv(cubeTexelDirection(face as CubeFace, x, y, size));
        const px = u * w - 0.5,
          py = v * h - 0.5;
        const x0 = Math.floor(px),
          y0 = Math.floor(py);
        const fx = px - x0,
          fy = py - y0;
        for (let c = 0; c < 3; c++) {
          const top = tap(y0, x0, c) * (1 - fx) + tap(y0, x0 + 1, c) * fx;
          const bottom = tap(y0 + 1, x0, c) * (1 - fx) + tap(y0 + 1, x0 + 1, c) * fx;
          data[((face * size + y) * size + x) * 3 + c] = top * (1 - fy) + bottom * fy;
        }
      }
    }
  }
  return { size, data };
}

/** cubemap_mip: 2×2 average per face (in whatever space the cube is, here logits). */
export function downsampleCube(cube: CpuCube): CpuCube {
  const n = cube.size / 2;
  const data = new Float64Array(6 * n * n * 3);
  const at = (f: number, y: number, x: number, c: number) => cube.data[((f * cube.size + y) * cube.size + x) * 3 + c];
  for (let f = 0; f < 6; f++) {
    for (let y = 0; y < n; y++) {
      for (let x = 0; x < n; x++) {
        for (let c = 0; c < 3; c++) {
          data[((f * n + y) * n + x) * 3 + c] =
            0.25 *
            (at(f, 2 * y, 2 * x, c) +
              at(f, 2 * y, 2 * x + 1, c) +
              at(f, 2 * y + 1, 2 * x, c) +
              at(f, 2 * y + 1, 2 * x + 1, c));
        }
      }
    }
  }
  return { size: n, data };
}

/** D_GGX with α² = roughness⁴, as nvdiffrec's ndfGGX (n·h clamped to [0, 1]). */
export function ggxNdf(alphaSq: number, cosTheta: number): number {
  const c = Math.min(1, Math.max(0, cosTheta));
  const d = (c * alphaSq - c) * c + 1;
  return alphaSq / (d * d * Math.PI);
}

/** Unit directions (3 per texel) and nvdiffrec texel areas of every texel of an N×N cube, in cube index order. */
export interface CubeTexelTable {
  readonly size: number;
  readonly directions: Float64Array;
  readonly areas: Float64Array;
}

const tables = new Map<number, CubeTexelTable>();

export function cubeTexelTable(size: number): CubeTexelTable {
  let t = tables.get(size);
  if (!t) {
    const directions = new Float64Array(6 * size * size * 3);
    const areas = new Float64Array(6 * size * size);
    for (let f = 0; f < 6; f++) {
      for (let y = 0; y < size; y++) {
        for (let x = 0; x < size; x++) {
          const i = (f * size + y) * size + x;
          directions.set(cubeTexelDirection(f as CubeFace, x, y, size), i * 3);
          areas[i] = nvdiffrecTexelArea(x, y, size);
        }
      }
    }
    t = { size, directions, areas };
    tables.set(size, t);
  }
  return t;
}

/**
 * SpecularCubemapFwdKernel for one output texel (N = V = R = its direction), brute force over every texel l of
 * the same cube with n·l ≥ coneCosine: Σ w L / Σ w, w = max(n·l, 0) D(α², n·h) area(l)/4, h = normalize(l + n).
 */
export function ggxFilterTexel(
  cube: CpuCube,
  face: CubeFace,
  x: number,
  y: number,
  roughness: number,
  coneCosine: number,
): [number, number, number] {
  const n = cube.size;
  const { directions: dirs, areas } = cubeTexelTable(n);
  const alphaSq = roughness ** 4;
  const o = ((face * n + y) * n + x) * 3;
  const nx = dirs[o],
    ny = dirs[o + 1],
    nz = dirs[o + 2];
  let r = 0,
    g = 0,
    b = 0,
    wsum = 0;
  for (let i = 0, k = 0; i < 6 * n * n; i++, k += 3) {
    const lx = dirs[k],
      ly = dirs[k + 1],
      lz = dirs[k + 2];
    const nl = lx * nx + ly * ny + lz * nz;
    if (nl < coneCosine) continue;
    const hx = lx + nx,
      hy = ly + ny,
      hz = lz + nz;
    const nh = (hx * nx + hy * ny + hz * nz) / Math.hypot(hx, hy, hz);
    const w = (Math.max(nl, 0) * ggxNdf(alphaSq, nh) * areas[i]) / 4;
    r += w * cube.data[k];
    g += w * cube.data[k + 1];
    b += w * cube.data[k + 2];
    wsum += w;
  }
  return [r / wsum, g / wsum, b / wsum];
}

/** ggxFilterTexel for every texel of the cube. */
export function ggxFilterCube(cube: CpuCube, roughness: number, coneCosine: number): CpuCube {
  const n = cube.size;
  const data = new Float64Array(cube.data.length);
  for (let f = 0; f < 6; f++) {
    for (let y = 0; y < n; y++) {
      for (let x = 0; x < n; x++)
        data.set(ggxFilterTexel(cube, f as CubeFace, x, y, roughness, coneCosine), ((f * n + y) * n + x) * 3);
    }
  }
  return { size: n, data };
}

export interface CpuEnvLevel {
  readonly roughness: number;
  readonly coneCosine: number;
}

/**
 * The whole EnvLight chain in float64: logit cube of `baseSize`, 2×2 pooled base mips, each level filtered with
 * its (roughness, cone cosine). Returns the filtered logit cubes, level 0 first.
 */
export function referenceEnvironmentCpu(image: HdrImage, baseSize: number, levels: readonly CpuEnvLevel[]): CpuCube[] {
  const base: CpuCube[] = [equirectToLogitCube(image, baseSize)];
  while (base.length < levels.length) base.push(downsampleCube(base[base.length - 1]));
  return base.map((cube, k) => ggxFilterCube(cube, levels[k].roughness, levels[k].coneCosine));
}
