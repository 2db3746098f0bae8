/** The three splat layouts the loader recognises and the renderer draws. */
export type SplatKind = '3dgs' | '2dgs' | 'ref-gaussian';
