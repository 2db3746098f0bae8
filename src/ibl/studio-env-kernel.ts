import { radicalInverse } from './hammersley.ts';

/** One level's kernel parameters (studioEnvKernel). */
export interface StudioKernelOptions {
  /** Perceptual roughness, α = roughness². Must be > 0 (level 0 is a copy). */
  readonly roughness: number;
  readonly samples: number;
  /** Face size of the source chain's base level (dim0). */
  readonly sourceSize: number;
  readonly lodBias: number;
}

/**
 * The GGX sample kernel of one studio level, computed once in float64 and uploaded (ibl.md §1, Filament's
 * roughnessFilter / IBLPrefilterContext): with N = V = R = +Z, Hammersley point i gives the half vector h
 * (φ = 2π i/N, cos²θ = (1 − u)/((1 − u) + α² u)), l = reflect(−n, h) = (2(n·h)h.x, 2(n·h)h.y, 2(n·h)² − 1);
 * points with n·l ≤ 0 are dropped (not replaced). Filtered importance sampling (Křivánek & Colbert 2008): with
 * pdf(l) = D(n·h)/4, a sample stands for Ωs = 1/(N·pdf) sr and a base-level texel for Ωp = 4π/(6·dim0²), so it
 * reads the source mip lod = ½·log2(Ωs/Ωp) + lodBias, clamped to [0, maxLod]. The shader rotates the kernel about
 * n by a per-texel random angle, so the structured aliasing of a fixed point set becomes noise.
 *
 * Entries: vec4f(l.x, l.y, l.z = n·l (the weight), lod), sorted by weight ascending (Filament: better f32 sums).
 */
export function studioEnvKernel(options: StudioKernelOptions): Float32Array {
  const { roughness, samples: n, sourceSize, lodBias } = options;
  const alphaSq = roughness ** 4;
  const maxLod = Math.log2(sourceSize);
  const omegaP = (4 * Math.PI) / (6 * sourceSize * sourceSize);
  const entries: [number, number, number, number][] = [];
  for (let i = 0; i < n; i++) {
    const u = radicalInverse(i);
    const phi = (2 * Math.PI * i) / n;
    const rest = 1 - u;
    const denom = rest + alphaSq * u;
    const cosH = Math.sqrt(rest / denom);
    const sinH = Math.sqrt((alphaSq * u) / denom);
    const nol = 2 * cosH * cosH - 1;
    if (nol <= 0) continue;
    // D(n·h) = α² / (π (sin²θ + cos²θ α²)²), the cancellation-free form of shaders/common/ggx.wgsl.
    const d = sinH * sinH + cosH * cosH * alphaSq;
    const ndf = alphaSq / (Math.PI * d * d);
    const omegaS = 4 / (n * ndf);
    const lod = Math.min(maxLod, Math.max(0, 0.5 * Math.log2(omegaS / omegaP) + lodBias));
    entries.push([2 * cosH * sinH * Math.cos(phi), 2 * cosH * sinH * Math.sin(phi), nol, lod]);
  }
  entries.sort((a, b) => a[2] - b[2]);
  const out = new Float32Array(Math.max(1, entries.length) * 4);
  entries.forEach((e, i) => out.set(e, i * 4));
  return out;
}
