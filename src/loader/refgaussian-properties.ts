/**
 * The 281 float32 vertex properties of a trained Ref-Gaussian PLY, in the order its `save_ply` writes them
 * (shared/reference/refgaussian.md §1.1). Values in the file are stored before activation.
 * The loader maps properties by name and never relies on this order; the scene generator writes it.
 */
function range(prefix: string, n: number): string[] {
  return Array.from({ length: n }, (_, i) => `${prefix}${i}`);
}

export const REF_GAUSSIAN_PROPERTIES: readonly string[] = [
  'x',
  'y',
  'z',
  'nx',
  'ny',
  'nz',
  'nx2',
  'ny2',
  'nz2',
  ...range('f_dc_', 3),
  ...range('f_rest_', 45),
  ...range('ind_dc_', 3),
  ...range('ind_rest_', 45),
  ...range('ind_asg_', 160),
  'opacity',
  'refl_strength',
  'metalness',
  'roughness',
  ...range('ori_color_', 3),
  ...range('diffuse_color_', 3),
  ...range('scale_', 2),
  ...range('rot_', 4),
];

if (REF_GAUSSIAN_PROPERTIES.length !== 281) {
  throw new Error(`Ref-Gaussian property table has ${REF_GAUSSIAN_PROPERTIES.length} entries, expected 281`);
}
