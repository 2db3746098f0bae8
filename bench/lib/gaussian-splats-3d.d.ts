// The one entry point of @mkkellogg/gaussian-splats-3d (which ships no types) that the loader bench calls.
declare module '@mkkellogg/gaussian-splats-3d' {
  export const PlyParser: {
    parseToUncompressedSplatBuffer(
      plyBuffer: ArrayBuffer,
      outSphericalHarmonicsDegree: number,
    ): { getSplatCount(): number };
  };
}
