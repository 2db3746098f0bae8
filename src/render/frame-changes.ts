import type { UpAxis } from '../format/up-axis.ts';
import type { RenderInputs } from './splat-renderer.ts';

/** What differs between a frame's inputs and the last recorded frame's (bits of a FrameChange mask). */
export const FrameChange = {
  /** eye, target, up, fovy or the size: the G-buffer and every matrix. */
  camera: 1,
  /** A new order was uploaded (orderVersion) or the depth scale changed: the G-buffer. */
  geometry: 2,
  /** The environment's up axis or yaw: the environment rotation. */
  orientation: 4,
  /** View, background, exposure, intensity, tone map, material override, or another output texture. */
  shading: 8,
} as const;

/** The G-buffer is drawn again when one of these changed. */
export const GBUFFER_CHANGES = FrameChange.camera | FrameChange.geometry;

/** Numbers equal as the frame keys saw them: NaN equals NaN, and an absent optional equals null. */
function same(a: number | string | null | undefined, b: number | string | null | undefined): boolean {
  return a === b || (a == null && b == null) || (a !== a && b !== b);
}

/**
 * The last recorded frame's inputs, copied by value into fields: a frame is compared field by field, so callers may
 * build their inputs afresh every animation frame (a new but equal camera is no change), and nothing is allocated
 * or stringified to decide that nothing changed.
 */
export class LastFrame {
  private recorded = false;
  /** eye, target, up, fovyDeg, width, height. */
  private readonly camera = new Float64Array(12);
  private orderVersion = 0;
  private depthFar = 0;
  private up: UpAxis = 'y';
  private yaw = 0;
  private view = '';
  /** -1: transparent, 0: the environment, 1: a solid colour (background[0..2]). */
  private backgroundKind = -1;
  private readonly background = new Float64Array(3);
  private exposureEv: number | undefined;
  private intensity: number | undefined;
  private toneMap: string | undefined;
  private override = false;
  private reflectance = 0;
  private roughness = 0;
  private output: GPUTexture | null = null;

  /** The FrameChange bits in which `inputs` differs from the last remembered frame (all of them before the first). */
  changes(inputs: RenderInputs): number {
    if (!this.recorded)
      return FrameChange.camera | FrameChange.geometry | FrameChange.orientation | FrameChange.shading;
    let mask = 0;
    if (!this.sameCamera(inputs)) mask |= FrameChange.camera;
    const s = inputs.settings;
    if (!same(this.orderVersion, inputs.orderVersion) || !same(this.depthFar, s.depthFar)) mask |= FrameChange.geometry;
    if (this.up !== inputs.orientation.up || !same(this.yaw, inputs.orientation.yaw)) mask |= FrameChange.orientation;
    if (!this.sameShading(inputs)) mask |= FrameChange.shading;
    return mask;
  }

  /** Copies `inputs` (after a frame was recorded with them). */
  remember(inputs: RenderInputs): void {
    const { camera: c, settings: s, orientation: o } = inputs;
    const k = this.camera;
    for (let i = 0; i < 3; i++) {
      k[i] = c.eye[i];
      k[3 + i] = c.target[i];
      k[6 + i] = c.up[i];
    }
    k[9] = c.fovyDeg;
    k[10] = c.width;
    k[11] = c.height;
    this.orderVersion = inputs.orderVersion;
    this.depthFar = s.depthFar;
    this.up = o.up;
    this.yaw = o.yaw;
    this.view = s.view;
    const bg = s.background;
    this.backgroundKind = bg === null ? -1 : bg === 'environment' ? 0 : 1;
    if (bg !== null && bg !== 'environment') for (let i = 0; i < 3; i++) this.background[i] = bg[i];
    this.exposureEv = s.exposureEv;
    this.intensity = s.intensity;
    this.toneMap = s.toneMap;
    this.override = s.materialOverride != null;
    this.reflectance = s.materialOverride?.reflectance ?? 0;
    this.roughness = s.materialOverride?.roughness ?? 0;
    this.output = inputs.output;
    this.recorded = true;
  }

  /** Forget the last frame: the next one differs in everything. */
  reset(): void {
    this.recorded = false;
    this.output = null;
  }

  private sameCamera({ camera: c }: RenderInputs): boolean {
    const k = this.camera;
    for (let i = 0; i < 3; i++)
      if (!same(k[i], c.eye[i]) || !same(k[3 + i], c.target[i]) || !same(k[6 + i], c.up[i])) return false;
    return same(k[9], c.fovyDeg) && k[10] === c.width && k[11] === c.height;
  }

  private sameShading({ settings: s, output }: RenderInputs): boolean {
    if (output !== this.output || s.view !== this.view) return false;
    if (!same(this.exposureEv, s.exposureEv) || !same(this.intensity, s.intensity) || !same(this.toneMap, s.toneMap))
      return false;
    const bg = s.background;
    const kind = bg === null ? -1 : bg === 'environment' ? 0 : 1;
    if (kind !== this.backgroundKind) return false;
    if (kind === 1)
      for (let i = 0; i < 3; i++) if (!same(this.background[i], (bg as readonly number[])[i])) return false;
    const m = s.materialOverride;
    if ((m != null) !== this.override) return false;
    return m == null || (same(this.reflectance, m.reflectance) && same(this.roughness, m.roughness));
  }
}
