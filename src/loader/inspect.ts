import type { PlyHeader } from './ply-header.ts';
import type { SplatCloud, DroppedCounts } from './splat-cloud.ts';
import type { SplatKind } from './splat-kind.ts';
import { guessUpAxis, type UpAxis } from './up-axis.ts';
import { bytesPerSplat } from './splat-layout.ts';
import { usedShDegree } from './splat-packing.ts';

/** What `relight inspect --json` prints. */
export interface SceneSummary {
  kind: SplatKind;
  /** Splats kept. */
  count: number;
  /** SH degree declared by the file. */
  shDegree: number;
  hasMaterial: boolean;
  bounds: { min: [number, number, number]; max: [number, number, number] };
  upAxis: UpAxis;
  dropped: DroppedCounts;
  /** Vertices in the file, kept or not. */
  vertices: number;
  /** Kept splats whose opacity or material logit was ±Inf (exactly 0 or 1). */
  saturatedLogits: number;
  /** Highest SH band with non-zero coefficients (what gets uploaded). */
  shDegreeUsed: number;
  /** GPU bytes per splat in the packed layout. */
  gpuBytesPerSplat: number;
}

export function summarizeScene(header: PlyHeader, cloud: SplatCloud): SceneSummary {
  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < cloud.count; i++) {
    for (let a = 0; a < 3; a++) {
      const v = cloud.positions[i * 3 + a];
      if (v < min[a]) min[a] = v;
      if (v > max[a]) max[a] = v;
    }
  }
  const shDegreeUsed = usedShDegree(cloud);
  return {
    kind: cloud.kind,
    count: cloud.count,
    shDegree: cloud.shDegree,
    hasMaterial: cloud.material !== null,
    bounds: { min, max },
    upAxis: guessUpAxis(cloud).axis,
    dropped: { ...cloud.dropped },
    vertices: header.elements.find((e) => e.name === 'vertex')?.count ?? 0,
    saturatedLogits: cloud.saturatedLogits,
    shDegreeUsed,
    gpuBytesPerSplat: bytesPerSplat(cloud.kind, shDegreeUsed),
  };
}

export function formatSceneSummary(file: string, s: SceneSummary): string {
  const v = (p: number[]): string => `(${p.map((x) => x.toFixed(3)).join(', ')})`;
  return [
    `file:        ${file}`,
    `kind:        ${s.kind}`,
    `splats:      ${s.count} kept of ${s.vertices}`,
    `dropped:     ${s.dropped.nan} non-finite, ${s.dropped.zeroQuaternion} zero quaternion`,
    `saturated:   ${s.saturatedLogits} with an infinite opacity/material logit (kept, exactly 0 or 1)`,
    `SH degree:   ${s.shDegree} in the file, ${s.shDegreeUsed} non-zero`,
    `material:    ${s.hasMaterial ? 'yes (reflectance, roughness, albedo)' : 'no'}`,
    `bounds:      ${v(s.bounds.min)} – ${v(s.bounds.max)}`,
    `up axis:     ${s.upAxis} (guess)`,
    `GPU memory:  ${s.gpuBytesPerSplat} B/splat, ${(s.gpuBytesPerSplat * s.count / 1048576).toFixed(2)} MiB`,
  ].join('\n');
}
