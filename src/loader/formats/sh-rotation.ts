/**
 * Rotating real SH coefficients (3DGS's basis and PLY's f_rest order, bands 1–3) with the scene: what the glTF
 * reader applies for a node's rotation and the compact writer for its turn into glTF's +Y frame.
 */
const SH_C1 = 0.4886025119029199;
const SH_C2 = [1.092548430592079, 0.31539156525252, 0.5462742152960395];
const SH_C3 = [0.5900435899266435, 2.890611442640554, 0.4570457994644657, 0.3731763325901154, 1.445305721320277];

/** Band ℓ's real SH basis at unit direction (x, y, z), m = −ℓ…ℓ, as the extension's Lighting section has it. */
function shBand(l: number, x: number, y: number, z: number, out: Float64Array): void {
  const xx = x * x,
    yy = y * y,
    zz = z * z;
  if (l === 1) {
    out[0] = -SH_C1 * y;
    out[1] = SH_C1 * z;
    out[2] = -SH_C1 * x;
  } else if (l === 2) {
    out[0] = SH_C2[0] * x * y;
    out[1] = -SH_C2[0] * y * z;
    out[2] = SH_C2[1] * (2 * zz - xx - yy);
    out[3] = -SH_C2[0] * x * z;
    out[4] = SH_C2[2] * (xx - yy);
  } else {
    out[0] = -SH_C3[0] * y * (3 * xx - yy);
    out[1] = SH_C3[1] * x * y * z;
    out[2] = -SH_C3[2] * y * (4 * zz - xx - yy);
    out[3] = SH_C3[3] * z * (2 * zz - 3 * xx - 3 * yy);
    out[4] = -SH_C3[2] * x * (4 * zz - xx - yy);
    out[5] = SH_C3[4] * z * (xx - yy);
    out[6] = -SH_C3[0] * x * (xx - 3 * yy);
  }
}

/** Well-spread unit directions (a Fibonacci sphere), more than any band's 7 functions need. */
const SAMPLE_DIRECTIONS: readonly (readonly [number, number, number])[] = Array.from({ length: 32 }, (_, i) => {
  const y = 1 - (2 * i + 1) / 32;
  const r = Math.sqrt(1 - y * y);
  const phi = i * Math.PI * (3 - Math.sqrt(5));
  return [r * Math.cos(phi), y, r * Math.sin(phi)] as const;
});

/**
 * The (2ℓ+1)² matrix D (row-major) with c′ = D·c for band ℓ under rotation R (column-major 3 × 3): the rotated
 * field must satisfy f′(d) = f(Rᵀd). Band ℓ is closed under rotation, so the least-squares fit over the sample
 * directions, (AᵀA)⁻¹AᵀB with A = Y(dᵢ) and B = Y(Rᵀdᵢ), is exact (a numerical Wigner D matrix).
 */
export function shBandRotation(l: number, r: Float64Array): Float64Array {
  const n = 2 * l + 1;
  const ata = new Float64Array(n * n),
    atb = new Float64Array(n * n);
  const a = new Float64Array(n),
    b = new Float64Array(n);
  for (const [x, y, z] of SAMPLE_DIRECTIONS) {
    shBand(l, x, y, z, a);
    // (Rᵀd)ᵢ is column i of R dotted with d.
    shBand(l, r[0] * x + r[1] * y + r[2] * z, r[3] * x + r[4] * y + r[5] * z, r[6] * x + r[7] * y + r[8] * z, b);
    for (let i = 0; i < n; i++) {
      for (let j = 0; j < n; j++) {
        ata[i * n + j] += a[i] * a[j];
        atb[i * n + j] += a[i] * b[j];
      }
    }
  }
  // Gauss–Jordan elimination with partial pivoting on [AᵀA | AᵀB]; AᵀA is symmetric positive definite.
  for (let col = 0; col < n; col++) {
    let pivot = col;
    for (let row = col + 1; row < n; row++) {
      if (Math.abs(ata[row * n + col]) > Math.abs(ata[pivot * n + col])) pivot = row;
    }
    for (let k = 0; k < n; k++) {
      [ata[col * n + k], ata[pivot * n + k]] = [ata[pivot * n + k], ata[col * n + k]];
      [atb[col * n + k], atb[pivot * n + k]] = [atb[pivot * n + k], atb[col * n + k]];
    }
    const inv = 1 / ata[col * n + col];
    for (let k = 0; k < n; k++) {
      ata[col * n + k] *= inv;
      atb[col * n + k] *= inv;
    }
    for (let row = 0; row < n; row++) {
      if (row === col) continue;
      const f = ata[row * n + col];
      if (f === 0) continue;
      for (let k = 0; k < n; k++) {
        ata[row * n + k] -= f * ata[col * n + k];
        atb[row * n + k] -= f * atb[col * n + k];
      }
    }
  }
  return atb;
}
