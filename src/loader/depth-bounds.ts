/**
 * Where a scene's centres can lie, for quantising depths: their bounding box (centre and half extents) and the
 * bounding sphere about the box's centre, both padded so that float rounding cannot put a centre outside.
 */
export class DepthBounds {
  /** Centre of the box (and of the sphere). */
  readonly center: readonly [number, number, number];
  readonly halfBox: readonly [number, number, number];
  readonly radius: number;

  constructor(centers: Float32Array) {
    const n = Math.floor(centers.length / 3);
    // Non-finite centres (the loader drops them; DepthSorter is public) have no finite depth and are culled by
    // every sort, so they are left out here rather than stretching the bounds to infinity.
    const finite = (i: number) =>
      Number.isFinite(centers[i * 3]) && Number.isFinite(centers[i * 3 + 1]) && Number.isFinite(centers[i * 3 + 2]);
    const min = [Infinity, Infinity, Infinity],
      max = [-Infinity, -Infinity, -Infinity];
    let kept = 0;
    for (let i = 0; i < n; i++) {
      if (!finite(i)) continue;
      kept++;
      for (let a = 0; a < 3; a++) {
        const v = centers[i * 3 + a];
        if (v < min[a]) min[a] = v;
        if (v > max[a]) max[a] = v;
      }
    }
    const c = [0, 1, 2].map((a) => (kept > 0 ? (min[a] + max[a]) / 2 : 0));
    let r2 = 0;
    for (let i = 0; i < n; i++) {
      if (!finite(i)) continue;
      const dx = centers[i * 3] - c[0],
        dy = centers[i * 3 + 1] - c[1],
        dz = centers[i * 3 + 2] - c[2];
      r2 = Math.max(r2, dx * dx + dy * dy + dz * dz);
    }
    this.center = [c[0], c[1], c[2]];
    this.radius = Math.sqrt(r2) * (1 + 1e-6) + 1e-12;
    const half = [0, 1, 2].map((a) => (kept > 0 ? ((max[a] - min[a]) / 2) * (1 + 1e-6) + 1e-12 : 0));
    this.halfBox = [half[0], half[1], half[2]];
  }

  /**
   * The centres' depth range along a view (column-major, camera looking down −Z): the narrower of the sphere's (the
   * view matrix is rigid, so its radius is preserved) and the box's, whose half depth is Σ |view axis_a|·half
   * extent_a. For a long or flat object seen across its short side the box's is many times narrower. `min` is
   * clipped at the near plane; `center` is the depth of the box's centre.
   */
  range(view: ArrayLike<number>, near: number): { center: number; min: number; max: number } {
    const v2 = view[2],
      v6 = view[6],
      v10 = view[10],
      v14 = view[14];
    const [cx, cy, cz] = this.center;
    const [hx, hy, hz] = this.halfBox;
    const center = -(v2 * cx + v6 * cy + v10 * cz + v14);
    const half = Math.min(this.radius, Math.abs(v2) * hx + Math.abs(v6) * hy + Math.abs(v10) * hz);
    return { center, min: Math.max(near, center - half), max: center + half };
  }
}
