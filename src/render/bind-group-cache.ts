/**
 * One bind group per pipeline, made again only when a resource it binds is another object than last time (a
 * resized G-buffer, new environment maps, a new sky). Keyed by pipeline because 'auto' layouts are not shared
 * between pipelines: https://www.w3.org/TR/webgpu/#default-pipeline-layout
 */
export class BindGroupCache {
  private readonly groups = new Map<
    GPURenderPipeline,
    { readonly resources: readonly unknown[]; readonly group: GPUBindGroup }
  >();

  /** The cached group of `pipeline` if it was made from the same `resources` (compared one by one, by identity), else `create()`'s. */
  get(pipeline: GPURenderPipeline, resources: readonly unknown[], create: () => GPUBindGroup): GPUBindGroup {
    const cached = this.groups.get(pipeline);
    if (cached && sameItems(cached.resources, resources)) return cached.group;
    const group = create();
    this.groups.set(pipeline, { resources, group });
    return group;
  }
}

function sameItems(a: readonly unknown[], b: readonly unknown[]): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}
