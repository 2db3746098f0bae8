import type { UpAxis } from '../format/up-axis.ts';
import { displayedAxes } from './camera-orbit.ts';

/** A point or a size in the displayed axes: x to the right, y up, z towards the default camera (model-viewer's). */
export type DisplayedVec3 = readonly [number, number, number];

/**
 * The scene's box as a page sees it (model-viewer's getDimensions() and getBoundingBoxCenter()): its size and
 * centre in scene units, along the displayed axes after the up axis. The box is LoadedScene.bounds, the one the
 * framing fits (strays left out: src/loader/robust-bounds.ts).
 */
export interface SceneExtent {
  readonly size: DisplayedVec3;
  readonly center: DisplayedVec3;
  /** The up axis the scene is drawn with ('auto' resolved), which these axes follow. */
  readonly up: UpAxis;
}

export function sceneExtent(
  bounds: { readonly min: ArrayLike<number>; readonly max: ArrayLike<number> },
  up: UpAxis,
): SceneExtent {
  const axes = displayedAxes(up);
  const dot = (v: ArrayLike<number>, w: ArrayLike<number>) => v[0] * w[0] + v[1] * w[1] + v[2] * w[2];
  const size = [0, 1, 2].map((a) => bounds.max[a] - bounds.min[a]);
  const center = [0, 1, 2].map((a) => (bounds.min[a] + bounds.max[a]) / 2);
  // Each displayed axis is a signed scene axis, so the box stays a box: its size along it is |axis|·size.
  const along = (axis: ArrayLike<number>): number =>
    dot(
      [0, 1, 2].map((a) => Math.abs(axis[a])),
      size,
    );
  return {
    size: [along(axes.right), along(axes.up), along(axes.front)],
    center: [dot(axes.right, center), dot(axes.up, center), dot(axes.front, center)],
    up,
  };
}
