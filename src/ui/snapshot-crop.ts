/**
 * toBlob's `idealAspect` (as model-viewer's): crop the frame to the scene's own aspect, the width of its bounds
 * across the up axis over their height along it, so a thumbnail holds the object with no empty bands. A frame
 * already narrower (or wider) than that keeps its full width (or height) and loses the rest, centred.
 */
export interface Crop {
  readonly x: number;
  readonly y: number;
  readonly width: number;
  readonly height: number;
}

/** The scene's ideal aspect: its widest horizontal extent over its vertical one; null for a flat or empty scene. */
export function idealAspect(
  bounds: { readonly min: ArrayLike<number>; readonly max: ArrayLike<number> },
  up: 'y' | '-y' | 'z',
): number | null {
  const vertical = up === 'z' ? 2 : 1;
  const extent = (axis: number) => bounds.max[axis] - bounds.min[axis];
  const height = extent(vertical);
  const width = Math.max(...[0, 1, 2].filter((a) => a !== vertical).map(extent));
  if (!(height > 0) || !(width > 0) || !Number.isFinite(width / height)) return null;
  return width / height;
}

/** The centred crop of a `width` × `height` frame to `aspect` (width / height); the whole frame for null. */
export function cropToAspect(width: number, height: number, aspect: number | null): Crop {
  if (aspect === null || width <= 0 || height <= 0) return { x: 0, y: 0, width, height };
  if (aspect > width / height) {
    const h = Math.max(1, Math.min(height, Math.round(width / aspect)));
    return { x: 0, y: Math.floor((height - h) / 2), width, height: h };
  }
  const w = Math.max(1, Math.min(width, Math.round(height * aspect)));
  return { x: Math.floor((width - w) / 2), y: 0, width: w, height };
}
