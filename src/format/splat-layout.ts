import type { SplatKind } from './splat-kind.ts';

/**
 * GPU record layout of one splat: the single source of truth for the packer (TS), the WGSL decoder
 * (constants are generated from this file by `splatLayoutWgsl`) and the tests.
 *
 * All words are little-endian u32. f16 = IEEE binary16 as WGSL `unpack2x16float` reads it (low half first);
 * unorm16/unorm8 as `unpack2x16unorm` / `unpack4x8unorm` read them.
 *
 * | word | bits   | content                                                   | kinds        |
 * |------|--------|-----------------------------------------------------------|--------------|
 * | 0    | 0–20   | position x, 21-bit fixed point in the quantisation box      | all          |
 * | 0    | 21–31  | position y, low 11 of 21 bits                              | all          |
 * | 1    | 0–9    | position y, high 10 bits                                   | all          |
 * | 1    | 10–31  | position z, 22-bit fixed point                             | all          |
 * | 2    | 0–1    | rotation: index (w,x,y,z) of the dropped largest component | all          |
 * | 2    | 2–31   | rotation: the other three, 10 bits each, in order, ×√2 mapped to [0, 1] | all |
 * | 3    | f16×2  | scale 0, scale 1 (linear σ, after exp)                     | all          |
 * | 4    | f16×2  | colour r, g (degree-0 SH colour 0.5 + C0·f_dc, unclamped)  | all          |
 * | 5    | f16    | colour b                                                   | all          |
 * | 5    | unorm16| opacity (after sigmoid)                                    | all          |
 * | 6    | f16    | scale 2 (low half; high half zero)                         | 3dgs         |
 * | 6    | unorm16×2 | reflectance, roughness                                  | ref-gaussian |
 * | 7    | unorm8×3 | albedo (ori_color) r, g, b; byte 3 zero                  | ref-gaussian |
 *
 * Higher-order SH (degree ≥ 1) go in a separate stream: per splat ceil(3K/2) words of f16 pairs holding the
 * K = (degree+1)² − 1 coefficients as RGB triplets, coefficient-major ([k][c]), low half first.
 */
export const POSITION_BITS = [21, 21, 22] as const;

export const WORD = {
  positionLo: 0,
  positionHi: 1,
  rotation: 2,
  scale01: 3,
  colorRg: 4,
  colorBOpacity: 5,
  scale2: 6,
  material: 6,
  albedo: 7,
} as const;

export const RECORD_WORDS: Readonly<Record<SplatKind, number>> = {
  '2dgs': 6,
  '3dgs': 7,
  'ref-gaussian': 8,
};

/** Higher-order SH coefficients per channel for a degree. */
export function shRestPerChannel(degree: number): number {
  return (degree + 1) * (degree + 1) - 1;
}

/** Words per splat of the SH stream (0 at degree 0). */
export function shWords(degree: number): number {
  return Math.ceil((3 * shRestPerChannel(degree)) / 2);
}

/** Bytes per splat on the GPU for a scene of this kind and SH degree. */
export function bytesPerSplat(kind: SplatKind, degree: number): number {
  return 4 * (RECORD_WORDS[kind] + shWords(degree));
}

/** WGSL constants mirroring this layout, prepended to shaders that decode splats. */
export function splatLayoutWgsl(kind: SplatKind, degree: number): string {
  return [
    `// Generated from src/format/splat-layout.ts for kind ${kind}, SH degree ${degree}.`,
    `const RECORD_WORDS: u32 = ${RECORD_WORDS[kind]}u;`,
    // Decoders take records as array<u32, MAX_RECORD_WORDS> so that word indices of other kinds, in branches
    // a constant switches off, still pass WGSL's constant bounds check.
    `const MAX_RECORD_WORDS: u32 = ${Math.max(...Object.values(RECORD_WORDS))}u;`,
    `const SH_WORDS: u32 = ${shWords(degree)}u;`,
    `const SH_REST_PER_CHANNEL: u32 = ${shRestPerChannel(degree)}u;`,
    `const HAS_SCALE2: bool = ${kind === '3dgs'};`,
    `const HAS_MATERIAL: bool = ${kind === 'ref-gaussian'};`,
    `const POSITION_BITS = vec3u(${POSITION_BITS.join('u, ')}u);`,
    ...Object.entries(WORD).map(
      ([name, w]) => `const WORD_${name.replace(/[A-Z]/g, (c) => '_' + c).toUpperCase()}: u32 = ${w}u;`,
    ),
    '',
  ].join('\n');
}
