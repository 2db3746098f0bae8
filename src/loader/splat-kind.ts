import { RelightError } from '../errors.ts';
import type { SplatKind } from '../format/splat-kind.ts';
import type { PlyElement } from './ply-header.ts';

/**
 * The fields the loader reads, by role. Indices into a record's scalar properties, or -1 when absent.
 * Everything else in the file (normals, indirect SH, ASG, metalness, diffuse colour…) is never read.
 */
export interface SplatFieldMap {
  readonly kind: SplatKind;
  readonly shDegree: number;
  /** Number of higher-order SH coefficients per colour channel ((degree+1)² − 1). */
  readonly shRestPerChannel: number;
  readonly position: readonly [number, number, number];
  readonly dc: readonly [number, number, number];
  /** Channel-major: shRest[c * shRestPerChannel + k]. */
  readonly shRest: readonly number[];
  readonly opacity: number;
  /** Two entries for surfels, three for 3D Gaussians. */
  readonly scale: readonly number[];
  /** rot_0 (w, real part), rot_1..3 (x, y, z). */
  readonly rotation: readonly [number, number, number, number];
  readonly material: null | {
    readonly reflectance: number;
    readonly roughness: number;
    readonly albedo: readonly [number, number, number];
  };
}

const SH_REST_COUNTS: Readonly<Record<number, number>> = { 0: 0, 9: 1, 24: 2, 45: 3 };

/** Detects the layout from the vertex element's property names and maps every needed field by name. */
export function mapSplatFields(vertex: PlyElement): SplatFieldMap {
  const index = new Map<string, number>();
  vertex.properties.forEach((p, i) => index.set(p.name, i));
  const need = (name: string, why: string): number => {
    const i = index.get(name);
    if (i === undefined) {
      throw new RelightError('ply-missing-property', `PLY vertex element lacks "${name}" (needed for ${why})`);
    }
    return i;
  };
  if (index.has('packed_position')) {
    throw new RelightError(
      'format-unsupported',
      'this PLY is a PlayCanvas compressed PLY (packed_position); read it through readSplatSource, which detects it',
    );
  }
  const hasScale2 = index.has('scale_2');
  const isRef = index.has('refl_strength');
  const kind: SplatKind = isRef ? 'ref-gaussian' : hasScale2 ? '3dgs' : '2dgs';

  let restCount = 0;
  while (index.has(`f_rest_${restCount}`)) restCount++;
  const extra = vertex.properties.filter((p) => /^f_rest_\d+$/.test(p.name)).length;
  const shDegree = SH_REST_COUNTS[restCount];
  if (shDegree === undefined || extra !== restCount) {
    throw new RelightError(
      'ply-bad-sh-count',
      `PLY has ${extra} f_rest_* properties${extra !== restCount ? ' with gaps in their numbering' : ''}; expected 0, 9, 24 or 45`,
    );
  }
  const perChannel = restCount / 3;

  const scale =
    kind === '3dgs'
      ? [need('scale_0', 'shape'), need('scale_1', 'shape'), need('scale_2', 'shape')]
      : [need('scale_0', 'shape'), need('scale_1', 'shape')];
  if (kind === 'ref-gaussian' && hasScale2) {
    throw new RelightError('ply-missing-property', 'Ref-Gaussian PLY has scale_2; its surfels have exactly two scales');
  }

  return {
    kind,
    shDegree,
    shRestPerChannel: perChannel,
    position: [need('x', 'position'), need('y', 'position'), need('z', 'position')],
    dc: [need('f_dc_0', 'colour'), need('f_dc_1', 'colour'), need('f_dc_2', 'colour')],
    shRest: Array.from({ length: restCount }, (_, i) => need(`f_rest_${i}`, 'view-dependent colour')),
    opacity: need('opacity', 'opacity'),
    scale,
    rotation: [
      need('rot_0', 'rotation'),
      need('rot_1', 'rotation'),
      need('rot_2', 'rotation'),
      need('rot_3', 'rotation'),
    ],
    material: isRef
      ? {
          reflectance: need('refl_strength', 'material'),
          roughness: need('roughness', 'material'),
          albedo: [need('ori_color_0', 'material'), need('ori_color_1', 'material'), need('ori_color_2', 'material')],
        }
      : null,
  };
}
