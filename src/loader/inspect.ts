import { SPLAT_FORMAT_NAMES, type SplatFormat } from './formats/splat-format.ts';
import type { SplatCloud, DroppedCounts } from './splat-cloud.ts';
import type { SplatKind } from '../format/splat-kind.ts';
import { guessUpAxis, type UpAxisGuess } from './up-axis.ts';
import type { UpAxis } from '../format/up-axis.ts';
import { bytesPerSplat } from '../format/splat-layout.ts';
import { usedShDegree } from './splat-packing.ts';

/** What `relight inspect --json` prints. */
export interface SceneSummary {
  /** The container, detected from the file's bytes. */
  format: SplatFormat;
  kind: SplatKind;
  /** Splats kept. */
  count: number;
  /** SH degree declared by the file. */
  shDegree: number;
  hasMaterial: boolean;
  bounds: { min: [number, number, number]; max: [number, number, number] };
  upAxis: UpAxis;
  /** 'format' where the container defines its axes (glTF, SPZ); 'guess' where the guess below chose. */
  upAxisSource: 'format' | 'guess';
  /** The guess and its cues, also where the format's axes were used (for comparison). */
  upAxisGuess: UpAxisGuess;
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

/** What the reader says of the file beside the splats themselves. */
export interface SourceFacts {
  readonly format: SplatFormat;
  /** Splats the file declares, kept or not. */
  readonly declaredCount: number;
  /** The format's own up axis, or null. */
  readonly upAxis: UpAxis | null;
  /** The axis the guess leans to, where the format names one its writers do not always follow. */
  readonly upAxisLean?: 'y' | '-y' | null;
}

export function summarizeScene(source: SourceFacts, cloud: SplatCloud): SceneSummary {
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
  const guess = guessUpAxis(cloud, { lean: source.upAxisLean ?? null });
  return {
    format: source.format,
    kind: cloud.kind,
    count: cloud.count,
    shDegree: cloud.shDegree,
    hasMaterial: cloud.material !== null,
    bounds: { min, max },
    upAxis: source.upAxis ?? guess.axis,
    upAxisSource: source.upAxis ? 'format' : 'guess',
    upAxisGuess: guess,
    dropped: { ...cloud.dropped },
    vertices: source.declaredCount,
    saturatedLogits: cloud.saturatedLogits,
    shDegreeUsed,
    gpuBytesPerSplat: bytesPerSplat(cloud.kind, shDegreeUsed),
  };
}

export function formatSceneSummary(file: string, s: SceneSummary): string {
  const v = (p: number[]): string => `(${p.map((x) => x.toFixed(3)).join(', ')})`;
  return [
    `file:        ${file}`,
    `format:      ${SPLAT_FORMAT_NAMES[s.format]}`,
    `kind:        ${s.kind}`,
    `splats:      ${s.count} kept of ${s.vertices}`,
    `dropped:     ${s.dropped.nan} non-finite, ${s.dropped.zeroQuaternion} zero quaternion`,
    `saturated:   ${s.saturatedLogits} with an infinite opacity/material logit (kept, exactly 0 or 1)`,
    `SH degree:   ${s.shDegree} in the file, ${s.shDegreeUsed} non-zero`,
    `material:    ${s.hasMaterial ? 'yes (reflectance, roughness, albedo)' : 'no'}`,
    `bounds:      ${v(s.bounds.min)} – ${v(s.bounds.max)}`,
    `up axis:     ${s.upAxis} (${s.upAxisSource === 'format' ? 'as the format defines' : `guess: ${formatEvidence(s.upAxisGuess)}`})`,
    `GPU memory:  ${s.gpuBytesPerSplat} B/splat, ${((s.gpuBytesPerSplat * s.count) / 1048576).toFixed(2)} MiB`,
  ].join('\n');
}

function formatEvidence(guess: UpAxisGuess): string {
  const e = guess.evidence;
  return `Y score ${e.y.score.toFixed(2)}, Z score ${e.z.score.toFixed(2)}; sign ${e.sign.score.toFixed(2)} (> 0: +Y)`;
}
