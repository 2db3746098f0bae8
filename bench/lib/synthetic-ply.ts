import { REF_GAUSSIAN_PROPERTIES } from '../../src/loader/refgaussian-properties.ts';
import type { SplatKind } from '../../src/format/splat-kind.ts';
import { mulberry32 } from '../../scripts/scenes/prng.ts';

/** Property lists of the three kinds as real files store them (INRIA order for 3DGS/2DGS). */
export function propertyNames(kind: SplatKind): readonly string[] {
  if (kind === 'ref-gaussian') return REF_GAUSSIAN_PROPERTIES;
  const rest = Array.from({ length: 45 }, (_, i) => `f_rest_${i}`);
  const scales = kind === '3dgs' ? ['scale_0', 'scale_1', 'scale_2'] : ['scale_0', 'scale_1'];
  return [
    'x',
    'y',
    'z',
    'nx',
    'ny',
    'nz',
    'f_dc_0',
    'f_dc_1',
    'f_dc_2',
    ...rest,
    'opacity',
    ...scales,
    'rot_0',
    'rot_1',
    'rot_2',
    'rot_3',
  ];
}

/**
 * A binary little-endian PLY of `n` splats with plausible values: centres on a noisy sphere shell (like an
 * object capture), log-scales around −5, random rotations, logits in ±3, small SH.
 */
export function syntheticPly(kind: SplatKind, n: number, seed = 1): Uint8Array {
  const names = propertyNames(kind);
  const header = new TextEncoder().encode(
    `ply\nformat binary_little_endian 1.0\ncomment synthetic ${kind} benchmark scene\nelement vertex ${n}\n` +
      names.map((p) => `property float ${p}\n`).join('') +
      'end_header\n',
  );
  const stride = names.length;
  const out = new Uint8Array(header.length + n * stride * 4);
  out.set(header);
  const body = new Float32Array(n * stride);
  const random = mulberry32(seed);
  const role = names.map((p) =>
    p === 'x'
      ? 1
      : p === 'y'
        ? 2
        : p === 'z'
          ? 3
          : p.startsWith('scale_')
            ? 4
            : p.startsWith('rot_')
              ? 5
              : p.startsWith('f_rest')
                ? 6
                : /^n[xyz]/.test(p) || p.startsWith('ind_')
                  ? 0
                  : 7,
  );
  for (let i = 0; i < n; i++) {
    const o = i * stride;
    const u = random() * 2 - 1,
      phi = random() * Math.PI * 2,
      r = 1 + 0.05 * (random() - 0.5);
    const s = Math.sqrt(1 - u * u);
    for (let k = 0; k < stride; k++) {
      switch (role[k]) {
        case 1:
          body[o + k] = r * s * Math.cos(phi);
          break;
        case 2:
          body[o + k] = r * u;
          break;
        case 3:
          body[o + k] = r * s * Math.sin(phi);
          break;
        case 4:
          body[o + k] = -5 + random();
          break;
        case 5:
          body[o + k] = random() * 2 - 1;
          break;
        case 6:
          body[o + k] = (random() - 0.5) * 0.1;
          break;
        case 7:
          body[o + k] = (random() - 0.5) * 6;
          break;
        default:
          body[o + k] = 0;
      }
    }
  }
  out.set(new Uint8Array(body.buffer), header.length);
  return out;
}
