// Public types of the render graph (src/render/render-graph.ts re-exports all of them).

/** A size in texels. */
export interface GraphSize {
  readonly width: number;
  readonly height: number;
}

/** How big a transient texture is: 'target' = the frame's output size, or a fixed [width, height]. */
export type TransientSize = 'target' | readonly [width: number, height: number];

/** A texture the graph owns: created on first need, reused across frames, recreated when its size or descriptor changes. */
export interface TransientTextureDescriptor {
  readonly format: GPUTextureFormat;
  /** Every usage any pass needs (the declaring pass states them all). */
  readonly usage: GPUTextureUsageFlags;
  /** Default 'target'. */
  readonly size?: TransientSize;
}

/** What a pass sees of the frame. */
export interface FrameContext<S> {
  /** The frame's settings object, as given to `frame()`. */
  readonly settings: S;
  /** The output ("target") size of this frame. */
  readonly size: GraphSize;
  /** 0 for the first executed frame, then +1 per executed frame. */
  readonly frameIndex: number;
}

/**
 * One node of the graph. `reads` and `writes` name resources: transients (declared by exactly one pass in
 * `transients`, which the declaring pass writes implicitly) or imports. A reader runs after every writer of what
 * it reads; two writers of one resource need an order, from `after` or any other dependency path.
 */
export interface RenderGraphPass<S> {
  readonly name: string;
  readonly reads?: readonly string[];
  readonly writes?: readonly string[];
  /** Transient textures this pass creates (and writes). A function is evaluated per executed frame. */
  readonly transients?: Readonly<Record<string, TransientTextureDescriptor | ((ctx: FrameContext<S>) => TransientTextureDescriptor)>>;
  /** Passes this one must run after, beyond what reads/writes imply (e.g. the earlier of two writers). */
  readonly after?: readonly string[];
  /**
   * The version keys (RenderGraphFrame.version) this pass's result depends on. Given, an executed frame re-records
   * the pass only when one of these keys differs from the frame the pass last ran in, the size changed, one of its
   * transients was (re)created, a pass writing what it reads ran in this frame, or after invalidate(); otherwise
   * its transients keep last run's contents (reported in `plan.kept`). Omitted: the pass runs in every executed
   * frame. A pass writing a graph output always runs (the output may be a new swap-chain texture each frame).
   */
  readonly dependsOn?: readonly string[];
  /** Default: always enabled. Evaluated once per executed frame, before anything is encoded. */
  enabled?(ctx: FrameContext<S>): boolean;
  /** Records the pass. `resources` gives only what the pass declared. */
  execute(encoder: GPUCommandEncoder, resources: PassResources, ctx: FrameContext<S>): void;
}

/** A resource given to the graph from outside, per frame. */
export type ImportedResource = GPUTexture | GPUTextureView | GPUBuffer;

export type GraphImports = Readonly<Record<string, ImportedResource>>;

/** A pass's view of the frame's resources; asking for one it did not declare (read, write or transient) throws. */
export interface PassResources {
  /** A transient texture, or an imported GPUTexture. */
  texture(name: string): GPUTexture;
  /** The default view of a transient or imported texture, or an imported view. */
  view(name: string): GPUTextureView;
  /** An imported GPUBuffer. */
  buffer(name: string): GPUBuffer;
}

export interface RenderGraphOptions<S> {
  readonly passes: readonly RenderGraphPass<S>[];
  /** External resources passes read (and may write): splat buffers, environment views, ... */
  readonly imports?: readonly string[];
  /** External resources that are the point of the frame (the swap-chain texture); passes writing them are never culled. */
  readonly outputs?: readonly string[];
  /** Label of the command encoder (default 'RenderGraph'). */
  readonly label?: string;
}

export interface RenderGraphFrame<S> {
  readonly settings: S;
  /** Output size; 'target'-sized transients follow it. A zero width or height renders nothing. */
  readonly size: GraphSize;
  /**
   * What the frame depends on besides its size (camera, environment, settings versions, ...): compared key by key
   * with Object.is against the last executed frame; equal keys and size → nothing is recorded.
   */
  readonly version: Readonly<Record<string, unknown>>;
  /** Per-frame external resources; a function is called only when the frame is executed (acquire the swap-chain texture there). */
  readonly imports?: GraphImports | (() => GraphImports);
}

/** The graph's compiled state: static order, plus what the last executed frame ran and allocated. */
export interface RenderGraphPlan {
  /** Every pass, in dependency order. */
  readonly order: readonly string[];
  /** Passes the last executed frame ran (recorded), in order. */
  readonly passes: readonly string[];
  /** Needed passes the last executed frame did not re-record: their results were still up to date (dependsOn). */
  readonly kept: readonly string[];
  /** Passes whose enabled() returned false. */
  readonly disabled: readonly string[];
  /** Enabled passes that nothing needed. */
  readonly culled: readonly string[];
  /** Transient textures that exist now. */
  readonly transients: ReadonlySet<string>;
  /** Executed frames so far. */
  readonly frames: number;
}
