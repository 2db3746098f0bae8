import type { HdrImage } from '../rgbe/rgbe-image.ts';
import type { Vec3 } from '../cube-faces.ts';
import { equirectPixelDirection, equirectUv } from '../equirect.ts';

/** Quadrature and pixel-sum settings of prefilteredRadiance. */
export interface PrefilterReferenceOptions {
  /** Quadrature steps in θ (from R) and φ (about R). */
  readonly thetaSteps?: number;
  readonly phiSteps?: number;
  /** How v outside [0, 1] is read: 'clamp' (studio) or 'wrap' (Ref-Gaussian's EnvLight). */
  readonly vBoundary?: 'clamp' | 'wrap';
  /** 'hybrid' (default): quadrature over the lobe's core, pixel sum over the rest; or either alone. */
  readonly method?: 'hybrid' | 'quadrature' | 'sum';
}

/** Bilinear read of the equirect at direction d (texel centres at (i + 0.5)/size). */
export function sampleEquirectBilinear(
  image: HdrImage,
  d: Vec3,
  vBoundary: 'clamp' | 'wrap' = 'clamp',
): [number, number, number] {
  const { width: w, height: h, data } = image;
  const [u, v] = equirectUv(d);
  const x = u * w - 0.5,
    y = v * h - 0.5;
  const x0 = Math.floor(x),
    y0 = Math.floor(y);
  const fx = x - x0,
    fy = y - y0;
  const col = (c: number) => ((c % w) + w) % w;
  const row = (r: number) => (vBoundary === 'wrap' ? ((r % h) + h) % h : Math.min(h - 1, Math.max(0, r)));
  const out: [number, number, number] = [0, 0, 0];
  const taps: [number, number, number][] = [
    [x0, y0, (1 - fx) * (1 - fy)],
    [x0 + 1, y0, fx * (1 - fy)],
    [x0, y0 + 1, (1 - fx) * fy],
    [x0 + 1, y0 + 1, fx * fy],
  ];
  for (const [c, r, wt] of taps) {
    const o = (row(r) * w + col(c)) * 3;
    out[0] += wt * data[o];
    out[1] += wt * data[o + 1];
    out[2] += wt * data[o + 2];
  }
  return out;
}

const directionTables = new Map<string, Float64Array>();

/** equirectPixelDirection of every pixel, cached per size. */
function pixelDirections(w: number, h: number): Float64Array {
  let t = directionTables.get(`${w}x${h}`);
  if (!t) {
    t = new Float64Array(w * h * 3);
    for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) t.set(equirectPixelDirection(r, c, w, h), (r * w + c) * 3);
    directionTables.set(`${w}x${h}`, t);
  }
  return t;
}

/** Unnormalised parts of the integral: n = ∫ L·D·(n·l) dl per channel and z = ∫ D·(n·l) dl over some region. */
interface Part {
  n: [number, number, number];
  z: number;
}

/** Pixel sum over every pixel whose centre l has n·l > 0 and n·l < cosExcluded (1: none excluded). */
function pixelSum(image: HdrImage, n: Vec3, alphaSq: number, cosExcluded: number): Part {
  const { width: w, height: h, data } = image;
  const dirs = pixelDirections(w, h);
  const out: Part = { n: [0, 0, 0], z: 0 };
  for (let r = 0; r < h; r++) {
    const omega = ((2 * Math.PI) / w) * (Math.cos((Math.PI * r) / h) - Math.cos((Math.PI * (r + 1)) / h));
    for (let c = 0; c < w; c++) {
      const k = (r * w + c) * 3;
      const nl = n[0] * dirs[k] + n[1] * dirs[k + 1] + n[2] * dirs[k + 2];
      if (nl <= 0 || nl >= cosExcluded) continue;
      // h = normalize(n + l): (n·h)² = (1 + n·l)/2 and |n × h|² = (1 − n·l)/2, the cancellation-free D.
      const d = 0.5 * (1 - nl) + 0.5 * (1 + nl) * alphaSq;
      const wgt = (alphaSq / (Math.PI * d * d)) * nl * omega;
      out.n[0] += wgt * data[k];
      out.n[1] += wgt * data[k + 1];
      out.n[2] += wgt * data[k + 2];
      out.z += wgt;
    }
  }
  return out;
}

const coreNodeTables = new Map<string, Float64Array>();

/**
 * θh nodes of the core quadrature and their weights: midpoints of nt equal strata of G(θh) = ½ (P(θh)/P(θc) +
 * θh/θc), θc = the core's half-vector angle, P the GGX CDF of θh. Equal-probability strata alone (G = P/P(θc)) are
 * dense at the peak but leave the core's outer part with a node every degree or so, where a lone pixel-sized sun
 * can fall between nodes (bench/README.md, ibl: the float64 reference's correction; tests/ibl/prefilter-reference.test.ts
 * has the case); the angle term puts a node every θc/(nt/2) there too. Entry i: (cos θh, sin θh, w) with w = p(θh)·Δθh, the
 * probability the stratum stands for (p = dP/dθh), so Σ w·f is ∫ f over the core's share of the lobe.
 */
function coreNodes(alphaSq: number, xiMax: number, nt: number): Float64Array {
  const key = `${alphaSq}/${xiMax}/${nt}`;
  let t = coreNodeTables.get(key);
  if (t) return t;
  // P(θh) = tan²θh/(α² + tan²θh); θc from P(θc) = xiMax.
  const cdf = (th: number) => {
    const t2 = Math.tan(th) ** 2;
    return t2 / (alphaSq + t2);
  };
  const thetaC = Math.atan(Math.sqrt((alphaSq * xiMax) / (1 - xiMax)));
  const g = (th: number) => 0.5 * (cdf(th) / xiMax + th / thetaC);
  // dP/dθh = 2α² tanθh sec²θh / (α² + tan²θh)².
  const pdf = (th: number) => {
    const tn = Math.tan(th),
      c = Math.cos(th);
    return (2 * alphaSq * tn) / (c * c * (alphaSq + tn * tn) ** 2);
  };
  t = new Float64Array(nt * 3);
  for (let i = 0; i < nt; i++) {
    const target = (i + 0.5) / nt;
    let lo = 0,
      hi = thetaC;
    for (let k = 0; k < 64; k++) {
      const mid = 0.5 * (lo + hi);
      if (g(mid) < target) lo = mid;
      else hi = mid;
    }
    const th = 0.5 * (lo + hi);
    const dg = 0.5 * (pdf(th) / xiMax + 1 / thetaC);
    t.set([Math.cos(th), Math.sin(th), pdf(th) / (nt * dg)], 3 * i);
  }
  coreNodeTables.set(key, t);
  return t;
}

/** Quadrature over the half vectors with GGX CDF ξ < xiMax (θh nodes from coreNodes, φ uniform). */
function coreQuadrature(
  image: HdrImage,
  n: Vec3,
  alphaSq: number,
  xiMax: number,
  nt: number,
  np: number,
  vb: 'clamp' | 'wrap',
): Part {
  const up: Vec3 = Math.abs(n[1]) < 0.999 ? [0, 1, 0] : [1, 0, 0];
  const t0: Vec3 = [up[1] * n[2] - up[2] * n[1], up[2] * n[0] - up[0] * n[2], up[0] * n[1] - up[1] * n[0]];
  const tl = Math.hypot(...t0);
  const t: Vec3 = [t0[0] / tl, t0[1] / tl, t0[2] / tl];
  const b: Vec3 = [n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]];
  const nodes = coreNodes(alphaSq, xiMax, nt);
  let sr = 0,
    sg = 0,
    sb = 0,
    sw = 0;
  for (let i = 0; i < nt; i++) {
    const cosH = nodes[3 * i],
      sinH = nodes[3 * i + 1],
      wi = nodes[3 * i + 2];
    const nol = 2 * cosH * cosH - 1;
    if (nol <= 0) continue;
    for (let j = 0; j < np; j++) {
      const phi = ((j + 0.5) / np) * 2 * Math.PI;
      const hx = Math.cos(phi) * sinH,
        hy = Math.sin(phi) * sinH;
      const h: Vec3 = [
        t[0] * hx + b[0] * hy + n[0] * cosH,
        t[1] * hx + b[1] * hy + n[1] * cosH,
        t[2] * hx + b[2] * hy + n[2] * cosH,
      ];
      const l: Vec3 = [2 * cosH * h[0] - n[0], 2 * cosH * h[1] - n[1], 2 * cosH * h[2] - n[2]];
      const c = sampleEquirectBilinear(image, l, vb);
      const w = wi * nol;
      sr += w * c[0];
      sg += w * c[1];
      sb += w * c[2];
      sw += w;
    }
  }
  // Each node stands for probability w/np of l, whose pdf is D/4: ∫ f·D·(n·l) dl = 4·Σ f·(n·l)·w/np.
  const k = 4 / np;
  return { n: [sr * k, sg * k, sb * k], z: sw * k };
}

/**
 * Angle from R (of l) inside which the hybrid method uses the quadrature: 16α (D there is 1/65² of its peak, so a
 * bright pixel straddling the boundary, counted by both parts, moves the result by < 0.03 % of its share), at least
 * 8 pixel rows.
 */
export function prefilterCoreAngle(roughness: number, imageHeight: number): number {
  return Math.max(16 * roughness ** 2, (8 * Math.PI) / imageHeight);
}

/** Lobes at least this many pixel rows wide (α ≥ 4·π/H) are summed over pixels alone: the integrand is smooth per pixel. */
export const PIXEL_SUM_MIN_LOBE_ROWS = 4;

/** Whether the default 'hybrid' method sums over pixels alone at this roughness (no core quadrature). */
export function prefilterUsesPixelSum(roughness: number, imageHeight: number): boolean {
  return (
    prefilterCoreAngle(roughness, imageHeight) >= Math.PI / 2 ||
    roughness ** 2 >= (PIXEL_SUM_MIN_LOBE_ROWS * Math.PI) / imageHeight
  );
}

/**
 * Float64 reference of the split-sum prefiltered radiance: what every specular mip approximates.
 *
 *   L̃(R, r) = ∫ L(l) · D(h) · max(n·l, 0) dl  /  ∫ D(h) · max(n·l, 0) dl,    n = v = R, h = normalize(n + l)
 *
 * with D = GGX, α = r² (so α² = r⁴). This is the kernel of Karis' NdotL-weighted importance sampling and of
 * Ref-Gaussian's brute-force cone filter in expectation. No random sampling: a deterministic product quadrature
 * in the half vector, θh at the midpoints of equal-probability strata of the GGX distribution of h (pdf D·n·h)
 * and φ uniform, so the narrow core of a glossy lobe and its long tail both get their share of the points.
 * With that pdf, l = reflect(−n, h) has pdf D/4, so the estimator is Σ L(l)·(n·l) / Σ (n·l). The source is read
 * with bilinear reconstruction (u wraps; v clamps at the poles, or wraps as nvdiffrast's 'wrap' does).
 *
 * GGX's tail is long (for α = 0.018, 1 % of the lobe lies beyond 20°), and real maps have isolated pixels thousands
 * of times brighter than their surroundings (suns, codec hot pixels): a quadrature over the whole lobe gives such a
 * pixel in the tail only the few points that land on it, so the result wanders with the point count where the
 * hybrid below does not (bench/README.md, ibl: the float64 reference). So by default a lobe wider than 4 pixel rows is summed over pixels alone, and a
 * narrower one has its core (l within prefilterCoreAngle of R) integrated by the quadrature, restricted to the core, and
 * everything outside it by a sum over every source pixel (centre direction, exact solid angle), which counts each
 * pixel's energy exactly once. The core's absolute weight is known in closed form: with h drawn from D·(n·h), l has
 * pdf D/4, so ∫_core D·(n·l) dl = 4·P_core·E[n·l | core], P_core = the GGX CDF at the core's half-vector angle.
 *
 * L̃(R, roughness) in float64. Roughness 0 is the mirror: the bilinear source value along R.
 */
export function prefilteredRadiance(
  image: HdrImage,
  direction: Vec3,
  roughness: number,
  options: PrefilterReferenceOptions = {},
): [number, number, number] {
  const vb = options.vBoundary ?? 'clamp';
  const len = Math.hypot(direction[0], direction[1], direction[2]);
  const n: Vec3 = [direction[0] / len, direction[1] / len, direction[2] / len];
  if (roughness <= 0) return sampleEquirectBilinear(image, n, vb);
  const alphaSq = roughness ** 4;
  const method = options.method ?? 'hybrid';
  const parts: Part[] = [];
  if (method === 'sum') {
    parts.push(pixelSum(image, n, alphaSq, 1));
  } else if (method === 'quadrature') {
    parts.push(coreQuadrature(image, n, alphaSq, 1, options.thetaSteps ?? 256, options.phiSteps ?? 512, vb));
  } else {
    const core = prefilterCoreAngle(roughness, image.height);
    if (prefilterUsesPixelSum(roughness, image.height)) {
      parts.push(pixelSum(image, n, alphaSq, 1));
    } else {
      // GGX CDF of the half-vector angle θh = core/2: tan²θh / (α² + tan²θh).
      const tan2 = Math.tan(core / 2) ** 2;
      parts.push(
        coreQuadrature(
          image,
          n,
          alphaSq,
          tan2 / (alphaSq + tan2),
          options.thetaSteps ?? 128,
          options.phiSteps ?? 256,
          vb,
        ),
      );
      parts.push(pixelSum(image, n, alphaSq, Math.cos(core)));
    }
  }
  const z = parts.reduce((s, p) => s + p.z, 0);
  return [0, 1, 2].map((c) => parts.reduce((s, p) => s + p.n[c], 0) / z) as [number, number, number];
}
