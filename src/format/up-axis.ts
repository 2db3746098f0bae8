/**
 * The scene's up direction: +Y (OpenGL, glTF, SPZ, the reference), −Y (COLMAP's y-down camera frame, which raw
 * 3DGS captures keep: guitar.ply is one) or +Z (Blender, the Ref-Gaussian synthetic sets).
 * The loader guesses it (src/loader/up-axis.ts); the environment rotation and the camera turn about it.
 */
export type UpAxis = 'y' | '-y' | 'z';
