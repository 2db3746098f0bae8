import { RelightError } from '../errors.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';
import { environmentRotation, type Mat3 } from '../ibl/environment-rotation.ts';
import { cameraMatrices, type CameraMatrices } from './camera.ts';
import type { GBufferPass } from './gbuffer-pass.ts';
import { FrameChange, GBUFFER_CHANGES, LastFrame } from './frame-changes.ts';
import type { FrameInputs, RenderInputs, RenderPlan, RenderPass } from './splat-renderer.ts';
import type { PinholeCamera } from './camera.ts';

/**
 * Records the fullscreen pass of a frame into `output`: `gbuffer` holds the G-buffer pass's targets, in its
 * `targets` order, drawn this frame or kept from an earlier one.
 */
export type ShadeStage = (
  encoder: GPUCommandEncoder,
  output: GPUTextureView,
  gbuffer: readonly GPUTextureView[],
  frame: FrameInputs,
) => void;

/** Clip planes for the G-buffer's projection: only x and y of clip space are used (the passes ignore clip depth). */
const NEAR = 0.01,
  FAR = 1e4;

const ORDER: readonly RenderPass[] = ['gbuffer', 'shade'];
const SHADE_ONLY: readonly RenderPass[] = ['shade'];
const KEPT_GBUFFER: readonly RenderPass[] = ['gbuffer'];
const NONE: readonly RenderPass[] = [];

/** The G-buffer's textures, at the output's size. */
interface GBufferTargets {
  readonly textures: readonly GPUTexture[];
  readonly views: readonly GPUTextureView[];
  readonly width: number;
  readonly height: number;
}

/**
 * The one pipeline both scene renderers run, gbuffer → shade, recorded on demand: nothing when no input changed,
 * the shade pass alone when only shading inputs changed (the G-buffer depends on the camera, the size, the
 * uploaded order and the depth scale only). The G-buffer targets follow the output's size; everything else a
 * frame needs (matrices, environment rotation, the output's view) is derived again only when its input changed.
 */
export class SplatPipeline {
  private readonly device: GPUDevice;
  private readonly gbuffer: GBufferPass;
  private readonly label: string;
  private readonly shade: ShadeStage;
  private readonly last = new LastFrame();
  private targets: GBufferTargets | null = null;
  /** The targets hold the G-buffer of the last recorded frame's camera, order and depth scale. */
  private gbufferDrawn = false;
  private shadeStale = false;
  private matrices: CameraMatrices | null = null;
  private rotation: Mat3 | null = null;
  private output: { readonly texture: GPUTexture; readonly view: GPUTextureView } | null = null;
  private lastPlan: RenderPlan = { order: ORDER, passes: NONE, kept: NONE, transients: new Set() };
  /** The camera and depth scale the targets were last drawn with (for reading them back: gbuffer-probe.ts). */
  private drawnWith: { readonly camera: PinholeCamera; readonly depthFar: number } | null = null;

  /** `label` names the command encoder, the frame's debug group and the G-buffer textures (`<label>.gbuffer.<target>`). */
  constructor(device: GPUDevice, gbuffer: GBufferPass, label: string, shade: ShadeStage) {
    this.device = device;
    this.gbuffer = gbuffer;
    this.label = label;
    this.shade = shade;
  }

  /** What the last recorded frame recorded and kept, and which G-buffer targets exist. */
  get plan(): RenderPlan {
    return this.lastPlan;
  }

  /** Something the shade stage reads besides the frame's inputs changed (new environment maps, a new sky): the next frame records it. */
  shadingChanged(): void {
    this.shadeStale = true;
  }

  /** Records and submits the frame unless nothing changed since the last recorded one; returns whether it submitted. */
  record(inputs: RenderInputs): boolean {
    const { camera, output } = inputs;
    if (output.width !== camera.width || output.height !== camera.height) {
      throw new RelightError(
        'internal',
        `output is ${output.width}×${output.height}, camera ${camera.width}×${camera.height}`,
      );
    }
    const changes = this.last.changes(inputs);
    if (changes === 0 && !this.shadeStale) return false;

    // Derived values are kept only once the frame is submitted: a frame that throws leaves the last one intact.
    const matrices = changes & FrameChange.camera || !this.matrices ? cameraMatrices(camera, NEAR, FAR) : this.matrices;
    const rotation =
      changes & FrameChange.orientation || !this.rotation ? environmentRotation(inputs.orientation) : this.rotation;
    const targets = this.targetsOf(camera.width, camera.height);
    const drawGBuffer = !this.gbufferDrawn || (changes & GBUFFER_CHANGES) !== 0;
    const frame: FrameInputs = { ...inputs, matrices, environmentRotation: rotation };

    const encoder = this.device.createCommandEncoder({ label: this.label });
    encoder.pushDebugGroup(this.label);
    if (drawGBuffer) {
      this.gbuffer.encode(encoder, targets.views, {
        viewProjection: matrices.viewProjection,
        view: matrices.view,
        depthFar: inputs.settings.depthFar,
        cameraPosition: camera.eye,
        width: camera.width,
        height: camera.height,
        focal: matrices.focal,
      });
    }
    this.shade(encoder, this.outputView(output), targets.views, frame);
    encoder.popDebugGroup();
    this.device.queue.submit([encoder.finish()]);

    this.last.remember(inputs);
    this.matrices = matrices;
    this.rotation = rotation;
    this.gbufferDrawn = true;
    if (drawGBuffer) this.drawnWith = { camera, depthFar: inputs.settings.depthFar };
    this.shadeStale = false;
    this.lastPlan = {
      order: ORDER,
      passes: drawGBuffer ? ORDER : SHADE_ONLY,
      kept: drawGBuffer ? NONE : KEPT_GBUFFER,
      transients: this.lastPlan.transients,
    };
    return true;
  }

  /** The G-buffer targets as the last recorded frame left them, with the camera and depth scale they were drawn with. */
  get drawnGBuffer(): {
    readonly views: readonly GPUTextureView[];
    readonly camera: PinholeCamera;
    readonly depthFar: number;
  } | null {
    return this.targets && this.gbufferDrawn && this.drawnWith
      ? { views: this.targets.views, ...this.drawnWith }
      : null;
  }

  /** Frees the G-buffer targets once the submitted work is done. */
  destroy(): void {
    if (this.targets) releaseAfterSubmittedWork(this.device, this.targets.textures);
    this.targets = null;
    this.drawnWith = null;
    this.output = null;
    this.last.reset();
  }

  /** The G-buffer targets at this size: made on the first frame and again when the size changes. */
  private targetsOf(width: number, height: number): GBufferTargets {
    const old = this.targets;
    if (old && old.width === width && old.height === height) return old;
    // Earlier frames may still read the old ones: let go once the submitted work is done.
    if (old) releaseAfterSubmittedWork(this.device, old.textures);
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING;
    const names = this.gbuffer.targets.map((t) => `gbuffer.${t}`);
    const textures = this.gbuffer.formats.map((format, i) =>
      this.device.createTexture({ label: `${this.label}.${names[i]}`, size: [width, height], format, usage }),
    );
    const views = textures.map((t) => t.createView({ label: t.label }));
    this.targets = { textures, views, width, height };
    this.gbufferDrawn = false;
    this.lastPlan = { ...this.lastPlan, transients: new Set(names) };
    return this.targets;
  }

  /** The output's view, made again only for another output texture (a canvas gives a new one every frame). */
  private outputView(texture: GPUTexture): GPUTextureView {
    if (this.output?.texture !== texture)
      this.output = { texture, view: texture.createView({ label: `${this.label}.output` }) };
    return this.output.view;
  }
}
